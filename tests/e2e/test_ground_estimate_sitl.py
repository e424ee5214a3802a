"""End to end: the companion learns the ground's C_rr while the pair rolls (issue 15, item 2).

The real SITL (lockstep, free ports) on each terrain and the real companion; the test is the GCS.
The pair docks and rolls 7 m at 1.5 rad/s (0.3 m/s); the companion's SHAPESHIFTER_GROUND_ESTIMATE
after 5 m of steady rolling must be within 15 % (or 0.005) of the true C_rr under the pair, which
only the SITL's terrain knows (``GroundedTerrain.crr_at``; elsewhere ``pair.rolling_resistance``).
Over that estimate's window the energy the planner predicts with the learnt C_rr and slope (the
energy model's rolling power at the rate flown) is compared with the energy both Cobots measured
(SHAPESHIFTER_ENERGY_STATUS), the goal of issue 15 item 4: within 15 %.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pair_rig import COMPANION, PairRig

from companion.airframe import load_airframe
from companion.pair.state import PairConfig
from sitl_models.api import build_model, roll_power_W, static_resistance_N
from sitl_models.terrain import GroundedTerrain, terrain_by_name

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]

RATE_RAD_S = 1.5
STEADY_M = 5.0

CASES = {
    "flat": ["--terrain", "flat"],
    "flat-sand": ["--terrain", "flat", "--set", "pair.rolling_resistance=0.12"],
    "slope": ["--terrain", "slope", "--slope-deg", "3"],
    "sotra-mixed": ["--terrain", "sotra-mixed"],
}


def true_crr(args: list[str], north_m: float, east_m: float) -> float:
    slope_deg = float(args[args.index("--slope-deg") + 1]) if "--slope-deg" in args else 5.0
    terrain = terrain_by_name(args[1], slope_deg)
    if isinstance(terrain, GroundedTerrain):
        return terrain.crr_at(north_m, east_m)
    sets = [a.split("=", 1)[1] for a in args if a.startswith("pair.rolling_resistance=")]
    return float(sets[0]) if sets else load_airframe("titan").pair.rolling_resistance


@pytest.mark.parametrize("case", list(CASES))
def test_the_learnt_crr_converges_to_the_ground_under_the_pair(tmp_path: Path, case: str) -> None:
    args = CASES[case]
    rig = PairRig(tmp_path, sitl_args=args)
    estimates: list[tuple[float, Any]] = []  # (rolled distance since the roll started, message)
    start = [math.nan]
    energy: dict[int, list[tuple[float, float]]] = {1: [], 2: []}  # sysid: (vehicle s, J used)

    def record(m: Any) -> None:
        if m.get_type() == "SHAPESHIFTER_ENERGY_STATUS" and m.get_srcSystem() in energy:
            energy[m.get_srcSystem()].append((m.time_usec * 1e-6, m.energy_used * 100.0))
        if m.get_type() == "SHAPESHIFTER_GROUND_ESTIMATE" and m.get_srcSystem() == COMPANION:
            conf = rig.last.get((COMPANION, "SHAPESHIFTER_CONFIGURATION"))
            rolled = abs(conf.rolled_distance - start[0]) if conf is not None else math.nan
            estimates.append((rolled, m))

    rig.hooks.append(record)
    try:
        rig.wait_ready()
        rig.dock()
        start[0] = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance
        rig.roll(7.0, RATE_RAD_S)
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 60, "the 7 m roll done")
        rig.pump(0.3)
    finally:
        rig.close()
    assert estimates, f"{case}: no SHAPESHIFTER_GROUND_ESTIMATE in a 7 m roll"
    # Steady from about 0.3 m on (the 0.5 s ramp and the 1 s settling at 0.3 m/s): the estimate
    # sent once 5 m of steady rolling lie behind it.
    after = [m for rolled, m in estimates if rolled >= STEADY_M + 0.5]
    assert after, f"{case}: no estimate after {STEADY_M} m steady: {[r for r, _ in estimates]}"
    m = after[0]
    truth = true_crr(args, m.north, m.east)
    err = m.crr - truth
    print(
        f"{case}: C_rr {m.crr:.4f} +- {m.crr_sigma:.4f} vs true {truth:.4f} ({100 * err / truth:+.1f} %), "
        f"slope {math.degrees(m.slope):+.2f} deg over {m.distance:.2f} m, {m.samples} samples, "
        f"at ({m.north:.1f}, {m.east:.1f}); {len(estimates)} estimates in the roll"
    )
    # planned (the energy model on the learnt ground, at the speed flown) against measured energy
    cfg = load_airframe("titan", [a for a in args if "=" in a])
    v = RATE_RAD_S * cfg.pair.cylinder_radius_m
    t1 = m.time_usec * 1e-6
    t0 = t1 - m.distance / v
    measured = 0.0
    for rows in energy.values():
        t, e = np.array(rows).T
        measured += float(np.interp(t1, t, e) - np.interp(t0, t, e))
    model = build_model(cfg)
    power = float(roll_power_W(model, v, static_resistance_N(model, m.slope, m.crr)))
    planned = power * (t1 - t0)
    print(f"{case}: over the window planned {planned:.1f} J, measured {measured:.1f} J "
          f"({100 * (planned - measured) / measured:+.1f} %)")  # fmt: skip
    assert abs(err) <= max(0.15 * truth, 0.005), f"{case}: {m.crr} vs {truth}"
    assert planned == pytest.approx(measured, rel=0.15)
    assert 0.0 < m.crr_sigma < 0.05
    if case == "slope":  # rolled along the slope: up or down 3 deg
        assert abs(abs(math.degrees(m.slope)) - 3.0) < 0.3
    if case.startswith("flat"):
        assert abs(math.degrees(m.slope)) < 0.3
