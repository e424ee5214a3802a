"""Several dock, roll, undock cycles with the real SITL and companion (lockstep, vehicle time) on
the demo's terrain (``sotra-flank``, 0.3 deg at the Home-base), as the soak (``bench/soak.py``)
runs them, but bounded: three cycles.

Promised, and checked: every docking latches (``docking done``, both Cobots docked), every
undocking ends in SINGLE_FLIGHT with the base back on its feet; and the base turns in place: its
position (LOCAL_POSITION_NED, 0.5 s averaged) when the next docking latched is within 3 cm of
where it stood, on its feet, after the undocking before. (The dock-pose turn once walked it
0.78 m a turn down the flank, and the top, sent after it, touched the face off the funnels.)
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(1200)]

CYCLES = 3
ROLL_M = 0.5
STAYS_M = 0.03


def _mean_xy(rig: PairRig, sysid: int, seconds: float = 0.5) -> tuple[float, float]:
    """Cobot ``sysid``'s estimated position averaged over ``seconds`` of vehicle time (1 cm noise)."""
    xs, ys = [], []
    t0, end = rig.t_vehicle_s, time.monotonic() + 60.0
    while rig.t_vehicle_s < t0 + seconds and time.monotonic() < end:
        rig.pump(0.02)
        x, y = rig.xy(sysid)
        xs.append(x)
        ys.append(y)
    return (sum(xs) / len(xs), sum(ys) / len(ys))


def _docked(rig: PairRig, since: int) -> None:
    rig.wait(lambda: rig.config() in (PairConfig.DOCKED, PairConfig.SINGLE_FLIGHT), 120, "the docking's end")
    assert rig.said(COMPANION, "docking done: both Cobots report docked", since), rig.texts[since:]
    assert rig.config() == PairConfig.DOCKED


def test_three_dock_roll_undock_cycles_latch_and_the_base_turns_in_place(tmp_path: Path) -> None:
    rig = PairRig(tmp_path, sitl_args=["--terrain", "sotra-flank"])
    moved: list[float] = []
    times: list[float] = []
    before = (math.nan, math.nan)
    try:
        rig.wait_ready()
        t0 = rig.t_vehicle_s
        rig.dock()
        times.append(rig.t_vehicle_s - t0)
        for k in range(CYCLES):
            if k:
                n = len(rig.texts)
                t0 = rig.t_vehicle_s
                result = rig.command_acked(
                    COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 2, 1, 1
                )
                assert result == d.MAV_RESULT_ACCEPTED, rig.texts[-5:]
                _docked(rig, n)
                times.append(rig.t_vehicle_s - t0)
                bx, by = _mean_xy(rig, 2)
                moved.append(math.hypot(bx - before[0], by - before[1]))
            rig.pump(2.0)  # the companion learns the gyro bias at rest
            rig.roll(ROLL_M if k % 2 == 0 else -ROLL_M, 1.5)
            rig.wait(lambda: rig.config() == PairConfig.DOCKED, 30, "the roll done")
            n = len(rig.texts)
            result = rig.command_acked(COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.SINGLE_FLIGHT)
            assert result == d.MAV_RESULT_ACCEPTED, rig.texts[-5:]
            rig.wait(lambda: rig.config() == PairConfig.SINGLE_FLIGHT, 90, "the undocking's end")
            assert rig.said(COMPANION, "undocking done: both Cobots free to fly", n), rig.texts[n:]
            rig.wait(lambda: (2, "SHAPESHIFTER_DOCK_STATUS") in rig.last
                     and not rig.last[(2, "SHAPESHIFTER_DOCK_STATUS")].dock_pose, 10,
                     "the base on its feet")  # fmt: skip
            before = _mean_xy(rig, 2)
            rig.pump(1.0)
    finally:
        rig.close()
    print(f"dock cycles: dockings took {[round(t, 1) for t in times]} s (vehicle); the base moved "
          f"{[round(100 * m, 1) for m in moved]} cm between an undocking and the next docking")  # fmt: skip
    assert len(times) == CYCLES
    assert max(moved) < STAYS_M, moved
