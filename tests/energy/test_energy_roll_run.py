"""A whole roll run, priced by the planner, against the SITL physics driven by the companion.

``sitl_models.world.World`` (the SITL's physics and power model, 250 Hz IMU with its noise) and
the companion's own rolling task (``companion.pair.rate_loop.RateLoop``: supervisor ramp, PI,
allocation; the motor command one sample late, as over a link) roll the pair a distance from
rest to rest. The planner prices that run (``gcs.planner.plan``: steady rolling power over the
distance plus the start and stop ramps) from the energy model alone. Short runs are mostly ramp:
at 0.18 m/s on C_rr 0.02 the two ramps cost 8 J, the steady part 0.22 W.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import load_airframe
from companion.control.roll_control import RollGains
from companion.control.roll_supervisor import RollLimits
from companion.pair.rate_loop import Demand, ImuSample, LoopInput, LoopLimits, RateLoop, RollFinished
from companion.pair.state import PairConfig
from gcs.planner.plan import plan_route
from gcs.planner.route import split_route
from sitl_models.energy.model import build_model
from sitl_models.ground import uniform_field
from sitl_models.terrain import FlatTerrain, GroundedTerrain
from sitl_models.world import World

DT_S = 0.004


def _roll_run(distance_m: float, rate_rad_s: float, crr: float) -> tuple[float, float, float]:
    """(energy J of both Cobots, vehicle s, distance rolled m) from the command to 1 s at rest."""
    cfg = load_airframe("titan")
    w = World(cfg, terrain=GroundedTerrain(FlatTerrain(), uniform_field(crr)), start_docked=True)
    loop = RateLoop(cfg, RollGains(), RollLimits(), LoopLimits())
    top = w.top_index
    pending = None
    t, t_end = 0.0, math.inf
    rolling = False
    p0 = w.cobot_state(w.base_index).p_ned_m
    e0 = 0.0
    while t < t_end + 1.0:
        if not rolling and t >= 0.5 and t_end == math.inf:  # 0.5 s at rest: the gyro bias
            loop.roll.roll_distance(distance_m, rate_rad_s, t)
            rolling = True
            e0 = sum(w.cobot_state(i).battery.energy_used_J for i in (0, 1))
            t0 = t
        imu = w.imu(top)
        cfg_now = PairConfig.ROLLING if rolling else PairConfig.DOCKED
        demand = Demand.ROLL if rolling else Demand.HOLD
        learn_bias = not rolling and t_end == math.inf
        sample = ImuSample(round(imu.t_s * 1e6), imu.gyro_B_rad_s, t)
        inp = LoopInput(sample, demand, cfg_now, top, top, True, learn_bias)
        out = loop.step(inp)
        if pending is not None:
            w.set_rotor_speed_cmd(top, pending[top])
            w.set_rotor_speed_cmd(w.base_index, pending[w.base_index])
        pending = out.motors.speeds_rad_s if out.motors is not None else None
        if any(isinstance(e, RollFinished) for e in out.events):
            rolling, t_end = False, t
        w.step(DT_S)
        t += DT_S
    e1 = sum(w.cobot_state(i).battery.energy_used_J for i in (0, 1))
    p1 = w.cobot_state(w.base_index).p_ned_m
    return e1 - e0, t_end - t0, math.dist(p0[:2], p1[:2])


@pytest.mark.parametrize(("distance_m", "crr"), [(2.0, 0.02), (1.0, 0.2)])
def test_a_roll_run_costs_what_the_planner_prices_it(distance_m: float, crr: float) -> None:
    cfg = load_airframe("titan")
    model = build_model(cfg)
    segs = split_route(FlatTerrain(), uniform_field(crr), (0.0, 0.0), (distance_m, 0.0))
    plan = plan_route(model, segs, start_mode="roll")
    assert {s.mode for s in plan.segments} == {"roll"}
    assert [t.kind for _, t in plan.transitions] == ["start", "stop"]
    rate = plan.segments[0].speed_m_s / cfg.pair.cylinder_radius_m
    measured_J, measured_s, rolled_m = _roll_run(distance_m, rate, crr)
    ramps_J = sum(t.energy_J for _, t in plan.transitions)
    print(
        f"{distance_m} m at {rate:.2f} rad/s on C_rr {crr}: planned {plan.total_energy_J:.2f} J "
        f"(ramps {ramps_J:.2f} J) in {plan.total_time_s:.1f} s, measured {measured_J:.2f} J in "
        f"{measured_s:.1f} s, rolled {rolled_m:.3f} m"
    )
    assert rolled_m == pytest.approx(distance_m, abs=0.05)
    assert ramps_J > 0.3 * plan.total_energy_J  # the ramps are what this checks
    assert plan.total_energy_J == pytest.approx(measured_J, rel=0.15)
    assert plan.total_time_s == pytest.approx(measured_s, rel=0.15)
    assert np.isfinite(measured_J)
