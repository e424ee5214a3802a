"""``shapeshifter gcs --serve-web`` and its rerun viewer child under stop signals and SIGKILL.

The real GCS as a subprocess with the real rerun web viewer (it runs headless: a gRPC proxy and an
HTTP server on 127.0.0.1). Stop signals, also a second one 0.1 s after the first and two at once,
end the GCS cleanly (the tlog closed and readable, exit 0 for a recording session, 143 for an
interrupted mission) and stop the viewer; a SIGKILL of the GCS leaves the viewer to the kernel's
death signal (Linux), polled until gone with a wall cap. Processes are found by a tag in their
environment (/proc), so an orphan reparented to init counts too. No duration is asserted.
"""

from __future__ import annotations

import contextlib
import os
import signal
import socket
import subprocess
import sys
import threading
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from shapeshifter.children import HAS_PDEATHSIG

ROOT = Path(__file__).resolve().parents[2]
TAG = "SHAPESHIFTER_TEST_RUN"
pytestmark = [pytest.mark.slow, pytest.mark.timeout(180)]


def tagged(tag: str) -> list[int]:
    needle = f"{TAG}={tag}".encode()
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            if needle not in (d / "environ").read_bytes().split(b"\0"):
                continue
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            found.append(int(d.name))
    return found


def wait_gone(tag: str, cap_s: float) -> list[int]:
    deadline = time.monotonic() + cap_s
    left = tagged(tag)
    while left and time.monotonic() < deadline:
        time.sleep(0.02)
        left = tagged(tag)
    return left


@dataclass
class Gcs:
    proc: subprocess.Popen[str]
    tag: str
    lines: list[str] = field(default_factory=list)

    def wait_line(self, prefix: str, cap_s: float = 60.0) -> str:
        deadline = time.monotonic() + cap_s
        while time.monotonic() < deadline:
            for line in list(self.lines):
                if line.startswith(prefix):
                    return line
            if self.proc.poll() is not None:
                break
            time.sleep(0.02)
        pytest.fail(f"no line {prefix!r} within {cap_s} s:\n{''.join(self.lines)[-3000:]}")

    def viewer_pids(self) -> set[int]:
        return set(tagged(self.tag)) - {self.proc.pid}

    def kill_all(self) -> None:
        for pid in [self.proc.pid, *tagged(self.tag)]:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        self.proc.wait(10)


def start_gcs(tmp_path: Path, *extra: str) -> Gcs:
    tag = uuid.uuid4().hex
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "shapeshifter.cli", "gcs", "--connect", "udpin:127.0.0.1:0",
            "--serve-web", "--web-port", "0", "--tlog", str(tmp_path / "run.tlog"), *extra,
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONUNBUFFERED": "1", TAG: tag},
    )  # fmt: skip
    gcs = Gcs(proc, tag)

    def pump() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            gcs.lines.append(line)

    threading.Thread(target=pump, daemon=True).start()
    return gcs


def _port_closed(url_line: str) -> bool:
    port = int(url_line.split("http://127.0.0.1:")[1].split("/", maxsplit=1)[0])
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) != 0


@pytest.mark.parametrize(
    "signals",
    [[(signal.SIGTERM, 0.0), (signal.SIGTERM, 0.1)], [(signal.SIGHUP, 0.0), (signal.SIGINT, 0.0)]],
    ids=["term-term-0.1", "hup-int-at-once"],
)
def test_stop_signals_close_the_recording_and_stop_the_viewer(
    tmp_path: Path, signals: list[tuple[int, float]]
) -> None:
    gcs = start_gcs(tmp_path, "--duration", "600")
    try:
        url = gcs.wait_line("gcs: web viewer ")
        assert gcs.viewer_pids(), "no viewer process"
        for sig, gap_s in signals:
            time.sleep(gap_s)
            os.kill(gcs.proc.pid, sig)
        rc = gcs.proc.wait(60)
        left = wait_gone(gcs.tag, cap_s=10.0)
    finally:
        if gcs.proc.poll() is None or tagged(gcs.tag):
            gcs.kill_all()
    out = "".join(gcs.lines)
    assert rc == 0, out  # stopping is how a recording session ends
    assert left == [], out
    assert "Traceback" not in out
    assert "gcs: stopping (" in out
    assert "messages received" in out  # it got to the end of its clean-up
    assert _port_closed(url)
    assert (tmp_path / "run.tlog").exists()


def test_a_stop_signal_during_a_mission_exits_128_plus_the_signal(tmp_path: Path) -> None:
    mission = tmp_path / "wait.toml"
    mission.write_text('name = "wait"\n[[step]]\nname = "wait"\nuntil = "elapsed() > 500"\ntimeout_s = 600\n')
    gcs = start_gcs(tmp_path, "--mission", str(mission), "--wait-cobots", "0")
    try:
        gcs.wait_line("gcs: web viewer ")
        time.sleep(0.5)
        os.kill(gcs.proc.pid, signal.SIGTERM)
        os.kill(gcs.proc.pid, signal.SIGINT)
        rc = gcs.proc.wait(60)
        left = wait_gone(gcs.tag, cap_s=10.0)
    finally:
        if gcs.proc.poll() is None or tagged(gcs.tag):
            gcs.kill_all()
    out = "".join(gcs.lines)
    first = out.split("gcs: stopping (")[1].split(",")[0].split(")")[0]
    assert rc == 128 + signal.Signals[first], out
    assert left == [], out


@pytest.mark.skipif(not HAS_PDEATHSIG, reason="the viewer cannot watch a pipe: Linux death signal only")
def test_sigkill_of_the_gcs_ends_its_viewer(tmp_path: Path) -> None:
    gcs = start_gcs(tmp_path, "--duration", "600")
    try:
        gcs.wait_line("gcs: web viewer ")
        viewers = gcs.viewer_pids()
        assert viewers
        t0 = time.monotonic()
        gcs.proc.send_signal(signal.SIGKILL)
        gcs.proc.wait(10)
        left = wait_gone(gcs.tag, cap_s=20.0)
        print(f"\nSIGKILL of the GCS: its viewer gone {time.monotonic() - t0:.2f} s after the kill")
        assert left == [], f"viewer still running 20 s after the GCS was SIGKILLed: {left}"
    finally:
        if tagged(gcs.tag):
            gcs.kill_all()
