"""``--rt-priority N``: the companion's loop at SCHED_FIFO N, or a message saying what to do."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

from companion import cli

ROOT = Path(__file__).resolve().parents[2]


def test_not_permitted_says_what_is_needed(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: Any) -> None:
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "sched_setscheduler", refuse)
    said = cli.set_rt_priority(20)
    assert said is not None
    assert "not permitted to use SCHED_FIFO" in said
    assert "CAP_SYS_NICE" in said
    assert "ulimit -r 20" in said
    assert "LimitRTPRIO=20" in said


def test_a_priority_out_of_range_is_refused() -> None:
    said = cli.set_rt_priority(0)
    assert said is not None
    assert said.startswith("--rt-priority 0: SCHED_FIFO priorities are 1..99")


def test_the_companion_runs_at_the_priority_asked_or_says_why_not() -> None:
    """A real companion process (short ``--duration``); where this machine forbids SCHED_FIFO it
    must exit 2 with the reason instead of running without it."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "shapeshifter.cli", "companion", "--cobot0", "udpin:127.0.0.1:0",
         "--cobot1", "udpin:127.0.0.1:0", "--gcs", "udpout:127.0.0.1:9", "--rt-priority", "1",
         "--duration", "3"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    policy = None
    end = time.monotonic() + 60.0
    while proc.poll() is None and time.monotonic() < end:
        try:
            if os.sched_getscheduler(proc.pid) == os.SCHED_FIFO:
                policy = os.SCHED_FIFO
                param = os.sched_getparam(proc.pid)
                break
        except OSError:
            break
        time.sleep(0.02)
    _, err = proc.communicate(timeout=60)
    if policy is None:
        assert proc.returncode == 2, err
        assert "not permitted to use SCHED_FIFO" in err
    else:
        assert param.sched_priority == 1
        assert proc.returncode == 0, err
        assert ", SCHED_FIFO 1" in err
