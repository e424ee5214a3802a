"""End to end, 10 % loss and 50 +- 20 ms latency on both Cobot links, in real time, loaded.

The real SITL in real time (``--speed 1``, no lockstep) and the companion on wall time, as
subprocesses; ``NetemProxy`` on both Cobot links, each direction losing 10 % of the datagrams
and delaying the rest by N(50 ms, 20 ms) (order kept); the machine loaded by another process
(a busy loop) on top of whatever else runs. Each proxy is a ``shapeshifter netem`` process of its
own, as a network element would be (in the test's own process, contending with its GCS for one
interpreter, they delayed one link against the other by up to 0.8 s). Promised, and checked
(issue 11, item 3):

* a docking either completes or aborts with its reason (a STATUSTEXT ``docking failed: ...`` and
  SINGLE_FLIGHT), never hangs: each attempt ends within its steps' timeouts; up to three tries;
* a 10 m roll at 1.5 rad/s completes (DOCKED, ``roll done: 10.00 m goal``) and the pair's axis
  moves within 5 % of 10 m (truth: both Cobots' LOCAL_POSITION_NED, averaged over 0.5 s).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(1500)]

EXTRA = os.environ.get("LOSSY_COMPANION_ARGS", "").split()  # e.g. other watchdog limits, to try
BUSY = "import time\nwhile True:\n    time.perf_counter()\n"
DOCKING_BOUND_S = 120.0  # vehicle time: the docking steps' own timeouts add up to less


def _axis_mean(rig: PairRig, seconds: float = 0.5) -> tuple[float, float]:
    xs, ys = [], []
    end = time.monotonic() + 30.0
    t0 = rig.t_vehicle_s
    while rig.t_vehicle_s < t0 + seconds and time.monotonic() < end:
        rig.pump(0.05)
        x, y = rig.axis_xy()
        xs.append(x)
        ys.append(y)
    return (sum(xs) / len(xs), sum(ys) / len(ys))


def _until(rig: PairRig, send: Callable[[], None], cond: Callable[[], bool], what: str) -> None:
    """``send`` every 1 s of vehicle time until ``cond`` (at most 10 tries)."""
    for _ in range(10):
        send()
        t0 = rig.t_vehicle_s
        while rig.t_vehicle_s < t0 + 1.0 and not cond():
            rig.pump(0.05)
        if cond():
            return
    raise AssertionError(f"not {what} after 10 tries: {rig.texts[-5:]}")


def _dock_or_abort(rig: PairRig) -> str | None:
    """One docking attempt: None if DOCKED, else the reason it aborted with (said to the operator
    in a STATUSTEXT and in the configuration change to SINGLE_FLIGHT); never hangs."""
    n = len(rig.texts)
    result = rig.command_acked(COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 2, 1, 1, sim_s=10)
    assert result == d.MAV_RESULT_ACCEPTED, rig.texts[-5:]
    rig.wait(lambda: rig.config() == PairConfig.DOCKING, 10, "DOCKING")
    rig.wait(
        lambda: rig.config() in (PairConfig.DOCKED, PairConfig.SINGLE_FLIGHT),
        DOCKING_BOUND_S,
        "the docking's end (done or aborted)",
        wall_s=600,
    )
    if rig.config() == PairConfig.DOCKED:
        return None
    reasons = [t for s, t, _ in rig.texts[n:] if s == COMPANION and t.startswith("docking failed: ")]
    assert reasons, rig.texts[n:]  # aborted, with its reason
    rig.wait(lambda: rig.said(COMPANION, f"configuration DOCKING -> SINGLE_FLIGHT: {reasons[0]}", n), 5,
             "the configuration change with the same reason")  # fmt: skip
    return reasons[0]


def test_a_roll_over_lossy_late_links_in_real_time_on_a_loaded_machine(tmp_path: Path) -> None:
    impaired = ["--drop", "10", "--delay-ms", "50", "--jitter-ms", "20"]
    busy = subprocess.Popen([sys.executable, "-c", BUSY])
    rig = PairRig(tmp_path, netem_processes={0: [*impaired, "--seed", "11"], 1: [*impaired, "--seed", "12"]},
                  realtime=True, companion_args=EXTRA)  # fmt: skip
    try:
        rig.wait_ready()
        # The GCS's commands cross the lossy link too: sent again until they took (as a GCS does).
        _until(
            rig, lambda: rig.command(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1), lambda: rig.armed(1), "armed"
        )
        nan = math.nan
        takeoff = (0, 0, 0, nan, nan, nan, nan)
        _until(
            rig,
            lambda: rig.command(1, 1, d.MAV_CMD_NAV_TAKEOFF, *takeoff),
            lambda: rig.alt_m(1) > 0.5,
            "lift-off",
        )
        rig.wait(lambda: rig.alt_m(1) > 2.0, 60, "top airborne")
        attempts: list[str | None] = []  # None: docked; else the reason the attempt aborted with
        for _ in range(3):
            attempts.append(_dock_or_abort(rig))
            if attempts[-1] is None:
                break
            rig.pump(2.0)
        assert attempts[-1] is None, f"three docking attempts aborted: {attempts}"
        rig.pump(1.0)
        start = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance
        x0, y0 = _axis_mean(rig)
        n = len(rig.texts)
        rig.roll(10.0, 1.5)
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 60, "the 10 m roll done", wall_s=600)
        said = [t for s, t, _ in rig.texts[n:] if s == COMPANION]
        x1, y1 = _axis_mean(rig)
        truth = math.hypot(x1 - x0, y1 - y0)
        rolled = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance - start
    finally:
        busy.kill()
        busy.wait(5)
        rig.close()
    counters = {
        i: {
            way: {k: (out or {}).get(way, {}).get(k) for k in ("received", "dropped")}
            for way in ("up", "down")
        }
        for i, out in rig.netem_stopped.items()
    }
    stats = json.loads((tmp_path / "companion_stats_1.json").read_text())
    lost = [link["lost"] for link in stats["controller"]["links"]]
    print(
        f"lossy: docking attempts {attempts}; rolled {truth:.3f} m (companion {rolled:.3f} m) of 10; "
        f"safety stops {stats['controller']['safety_stops']}; sequence gaps seen {lost}; proxies {counters}"
    )
    assert not any("safety stop" in t for t in said), said
    assert any("roll done: 10.00 m goal" in t for t in said), said
    assert truth == pytest.approx(10.0, rel=0.05)
