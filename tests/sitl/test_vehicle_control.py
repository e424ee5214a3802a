"""Flight controller of the vehicle face: mixer, rate, attitude and position loops (pure), then the
cascade with the commander flying the real physics (``sitl_models.world.World``) on Titan."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from companion.airframe import load_airframe
from companion.airframe.geometry import cobot_rotors_B
from sitl_models.vehicle.commander import Commander, Sensed
from sitl_models.vehicle.fc import quat
from sitl_models.vehicle.fc.attitude_control import AttitudeGains, attitude_rate_sp
from sitl_models.vehicle.fc.auto_reference import Limits, Reference, advance, reached
from sitl_models.vehicle.fc.cascade import ControlState, Idle, Stop, control_step
from sitl_models.vehicle.fc.mixer import allocate, build_mixer
from sitl_models.vehicle.fc.position_control import (
    PositionGains,
    PositionState,
    TrajectorySetpoint,
    limit_tilt,
    position_step,
)
from sitl_models.vehicle.fc.rate_control import RateGains, RateState, rate_step
from sitl_models.vehicle.px4_modes import FlightMode
from sitl_models.vehicle.vehicle_params import build_gains, make_store
from sitl_models.world import World

CFG = load_airframe("titan")
HOVER_N = CFG.cobot.mass_kg * CFG.world.gravity_m_s2


def _mixer(reversed_spin: bool, airmode: bool = False):  # type: ignore[no-untyped-def]
    c = CFG.cobot
    return build_mixer(
        cobot_rotors_B(c, reversed_spin),
        c.k_t(CFG.world),
        c.torque_to_thrust_m,
        c.max_thrust_rotor_N,
        c.min_rotor_speed_rad_s,
        airmode=airmode,
    )


# ---- mixer ------------------------------------------------------------------------------------
@pytest.mark.parametrize("reversed_spin", [False, True])
def test_mixer_hover_gives_equal_speeds_and_weight(reversed_spin: bool) -> None:
    out = allocate(_mixer(reversed_spin), HOVER_N, (0.0, 0.0, 0.0))
    n_hover = CFG.cobot.hover_rotor_speed_rad_s(CFG.world)
    assert out.rotor_speed_rad_s == pytest.approx((n_hover,) * 4, rel=1e-12)
    assert out.thrust_N == pytest.approx(HOVER_N, rel=1e-12)


@pytest.mark.parametrize("reversed_spin", [False, True])
@pytest.mark.parametrize(
    "tau", [(0.01, 0.0, 0.0), (0.0, -0.02, 0.0), (0.0, 0.0, 0.003), (0.01, 0.01, -0.002)]
)
def test_mixer_reproduces_small_torques_at_constant_thrust(reversed_spin: bool, tau: quat.Vec3) -> None:
    m = _mixer(reversed_spin)
    out = allocate(m, HOVER_N, tau)
    assert out.torque_B_Nm == pytest.approx(tau, abs=1e-12)
    assert out.thrust_N == pytest.approx(HOVER_N, rel=1e-12)
    assert not out.saturated_rp
    assert not out.saturated_yaw
    # the forces, put back through the rotor geometry, give the same wrench
    f = np.array(out.rotor_force_N)
    k = m.k_t
    assert np.allclose(np.array(out.rotor_speed_rad_s) ** 2 * k, f, rtol=1e-12)


def test_reversed_spin_flips_only_the_yaw_row() -> None:
    a = np.array(_mixer(False).a_rows)
    b = np.array(_mixer(True).a_rows)
    assert np.allclose(a[:3], b[:3])
    assert np.allclose(a[3], -b[3])
    # a positive yaw torque speeds up the CCW rotors (1, 2) of the PX4 Cobot, the CW ones of the base
    pos = allocate(_mixer(False), HOVER_N, (0.0, 0.0, 0.004)).rotor_speed_rad_s
    base = allocate(_mixer(True), HOVER_N, (0.0, 0.0, 0.004)).rotor_speed_rad_s
    assert pos[0] > pos[2]
    assert pos[1] > pos[3]
    assert base[0] < base[2]
    assert base[1] < base[3]


def test_mixer_without_airmode_keeps_thrust_and_shrinks_torque() -> None:
    m = _mixer(False, airmode=False)
    out = allocate(m, HOVER_N, (0.5, 0.0, 0.0))  # far beyond the authority at hover thrust
    assert out.saturated_rp
    assert out.thrust_N == pytest.approx(HOVER_N, rel=1e-9)
    assert 0.0 < out.torque_B_Nm[0] < 0.5
    assert min(out.rotor_force_N) >= m.f_min_N - 1e-12
    assert max(out.rotor_force_N) <= m.f_max_N + 1e-12


def test_mixer_with_airmode_raises_thrust_for_the_torque() -> None:
    m = _mixer(False, airmode=True)
    out = allocate(m, HOVER_N, (0.2, 0.0, 0.0))
    assert out.torque_B_Nm[0] == pytest.approx(0.2, rel=1e-9)
    assert out.thrust_N > HOVER_N


def test_mixer_yaw_yields_to_roll_pitch_and_nan_is_zero() -> None:
    m = _mixer(False)
    out = allocate(m, HOVER_N, (0.05, 0.0, 0.05))
    assert out.saturated_yaw
    assert out.torque_B_Nm[2] < 0.05
    nan = allocate(m, math.nan, (math.nan, 0.0, math.inf))
    assert all(math.isfinite(x) for x in nan.rotor_speed_rad_s)
    assert nan.torque_B_Nm == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


# ---- rate and attitude loops --------------------------------------------------------------------
def test_rate_loop_torque_sign_and_antiwindup() -> None:
    g = RateGains()
    j = CFG.cobot.inertia_flying_kg_m2
    st, tau = rate_step(g, RateState(), j, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.004)
    assert tau[0] == pytest.approx(j[0] * g.p[0] * 1.0 + st.integral_rad_s2[0] * j[0], rel=1e-9)
    assert tau[1] == 0.0
    assert tau[2] == 0.0
    sat = RateState()
    for _ in range(1000):
        sat, _ = rate_step(g, sat, j, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.004, saturated_rp=True)
    assert sat.integral_rad_s2 == (0.0, 0.0, 0.0)
    free = RateState()
    for _ in range(10000):
        free, _ = rate_step(g, free, j, (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), 0.004)
    assert free.integral_rad_s2[2] == pytest.approx(g.int_lim_rad_s2[2])


def test_attitude_loop_turns_toward_the_setpoint() -> None:
    g = AttitudeGains()
    rate = attitude_rate_sp(g, quat.IDENTITY, quat.from_euler(0.1, 0.0, 0.0))
    assert rate[0] == pytest.approx(2.0 * math.sin(0.05) * g.p[0], rel=1e-6)
    assert abs(rate[1]) < 1e-9
    assert abs(rate[2]) < 1e-9
    # yaw is weighted (P_yaw / P_roll) and clamped to its rate limit
    yaw = attitude_rate_sp(g, quat.IDENTITY, quat.from_euler(0.0, 0.0, 1.0))
    assert 0.0 < yaw[2] <= g.rate_max_rad_s[2] + 1e-12
    big = attitude_rate_sp(g, quat.IDENTITY, quat.from_euler(0.0, 1.2, 0.0))
    assert big[1] == pytest.approx(g.rate_max_rad_s[1])


# ---- position loop ------------------------------------------------------------------------------
def test_position_hold_asks_for_the_weight_from_config_gravity() -> None:
    for world in ("titan", "earth"):
        cfg = load_airframe(world)
        m, gr = cfg.cobot.mass_kg, cfg.world.gravity_m_s2
        _, out = position_step(
            PositionGains(), PositionState(), TrajectorySetpoint(p_ned_m=(0.0, 0.0, -2.0)),
            (0.0, 0.0, -2.0), (0.0, 0.0, 0.0), 0.0, m, gr, 0.004,
        )  # fmt: skip
        assert out.thrust_N == pytest.approx(m * gr, rel=1e-12)
        assert out.q_sp_ned_frd == pytest.approx(quat.IDENTITY, abs=1e-12)


def test_position_tilt_is_limited_and_points_the_right_way() -> None:
    g = PositionGains()
    _, out = position_step(
        g, PositionState(), TrajectorySetpoint(p_ned_m=(100.0, 0.0, -2.0)),
        (0.0, 0.0, -2.0), (0.0, 0.0, 0.0), 0.0, 0.8, 1.352, 0.004,
    )  # fmt: skip
    roll, pitch, _ = quat.to_euler(out.q_sp_ned_frd)
    assert pitch == pytest.approx(-g.tilt_max_rad, abs=1e-9)  # nose down to go north
    assert abs(roll) < 1e-9
    # vertical priority: the vertical thrust still carries the weight
    assert -out.f_sp_ned_N[2] == pytest.approx(0.8 * 1.352, rel=1e-9)
    assert limit_tilt((1.0, 0.0, 0.0), 0.3) == pytest.approx((math.sin(0.3), 0.0, math.cos(0.3)))


def test_nan_components_are_uncontrolled() -> None:
    # velocity only: a position far away does not matter
    sp = TrajectorySetpoint(v_ned_m_s=(0.0, 0.0, 0.0))
    _, out = position_step(
        PositionGains(), PositionState(), sp, (50.0, -20.0, -2.0), (0.0, 0.0, 0.0), 0.0, 0.8, 1.352, 0.004
    )
    assert out.thrust_N == pytest.approx(0.8 * 1.352, rel=1e-12)


def test_auto_reference_respects_speed_and_reaches_the_target() -> None:
    lim = Limits(v_xy_m_s=1.0, v_up_m_s=1.5, v_dn_m_s=0.7, a_xy_m_s2=1.0, a_z_m_s2=1.0)
    ref = Reference((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    target = (10.0, 5.0, -3.0)
    vmax_xy = vmax_up = 0.0
    for _ in range(int(30 / 0.004)):
        ref = advance(ref, target, lim, 0.004)
        vmax_xy = max(vmax_xy, math.hypot(ref.v_ned_m_s[0], ref.v_ned_m_s[1]))
        vmax_up = max(vmax_up, -ref.v_ned_m_s[2])
    assert reached(ref, target)
    assert vmax_xy <= 1.0 + 1e-9
    assert vmax_up <= 1.5 + 1e-9


# ---- the cascade on the real physics -------------------------------------------------------------
Event = Callable[[Commander, Sensed], object]


def fly(
    index: int, seconds: float, events: dict[float, Event], seed: int = 3
) -> tuple[World, Commander, list[tuple[float, quat.Vec3, quat.Vec3, quat.Quat]]]:
    """Commander + controller + World in-process, as the vehicle runs them (4 ms ticks)."""
    w = World(CFG, cobot_count=2, seed=seed)
    store = make_store(CFG, index + 1)
    gains = build_gains(store, CFG, reversed_spin=index == w.base_index)
    cm = Commander(store, HOVER_N, CFG.world.gravity_m_s2, home_ned_m=w.estimate(index).p_ned_m)
    cs = ControlState()
    dt = 0.004
    trace = []
    pending = sorted(events.items())
    for _ in range(round(seconds / dt)):
        st, est, imu = w.cobot_state(index), w.estimate(index), w.imu(index)
        s = Sensed(
            w.t_s, est.p_ned_m, est.v_ned_m_s, est.q_ned_frd, st.on_ground, st.docked, st.dock_pose,
            st.battery.remaining_fraction,
        )  # fmt: skip
        while pending and w.t_s >= pending[0][0] - 1e-9:
            pending.pop(0)[1](cm, s)
        sp = cm.update(s, dt)
        cs, out = control_step(
            gains, cs, sp, s.p_ned_m, s.v_ned_m_s, s.q_ned_frd, imu.gyro_B_rad_s, dt,
            cm.constraints, cm.landed,
        )  # fmt: skip
        cm.last_thrust_cmd_N = out.thrust_sp_N
        w.set_rotor_speed_cmd(index, out.rotor_speed_rad_s)
        w.step(dt)
        trace.append((w.t_s, st.p_ned_m, st.v_ned_m_s, st.q_ned_frd))
    return w, cm, trace


def _at(trace: list[tuple[float, quat.Vec3, quat.Vec3, quat.Quat]], t: float) -> tuple[quat.Vec3, quat.Vec3]:
    for tt, p, v, _ in trace:
        if tt >= t:
            return p, v
    raise AssertionError(f"no sample at {t}")


@pytest.mark.parametrize("index", [0, 1], ids=["top", "base-reversed-spin"])
def test_takeoff_hold_land_and_auto_disarm_on_titan(index: int) -> None:
    events: dict[float, Event] = {
        0.0: lambda c, s: (c.arm(s), c.takeoff(s, None)),
        14.0: lambda c, s: c.set_mode(FlightMode.LAND, s),
    }
    w, cm, trace = fly(index, 24.0, events)
    home_z = trace[0][1][2]
    alt = make_store(CFG, 1).get("MIS_TAKEOFF_ALT")
    p, v = _at(trace, 12.0)
    assert -(p[2] - home_z) == pytest.approx(alt, abs=0.15)  # at MIS_TAKEOFF_ALT, holding
    assert math.hypot(p[0] - trace[0][1][0], p[1] - trace[0][1][1]) < 0.1
    assert max(abs(x) for x in v) < 0.1
    tilt = max(
        math.degrees(math.acos(max(-1.0, min(1.0, quat.rotate(q, (0.0, 0.0, 1.0))[2]))))
        for t, _, _, q in trace
        if 6.0 < t < 14.0
    )
    assert tilt < 3.0
    # landed and auto-disarmed (COM_DISARM_LAND), and the physics agrees it rests on the ground
    assert cm.landed
    assert not cm.armed
    assert w.cobot_state(index).on_ground
    assert w.counters["hard_landings"] == 0


def test_offboard_velocity_tracks_and_holds_altitude() -> None:
    from sitl_models.vehicle.fc.position_control import TrajectorySetpoint as T

    def start(c: Commander, s: Sensed) -> None:
        c.offboard_setpoint(T(v_ned_m_s=(0.0, 0.0, 0.0), yaw_rad=0.0), s.t_s)
        assert c.set_mode(FlightMode.OFFBOARD, s).result == 0

    def stream(v: quat.Vec3) -> Event:
        return lambda c, s: c.offboard_setpoint(T(v_ned_m_s=v, yaw_rad=0.0), s.t_s)

    events: dict[float, Event] = {0.0: lambda c, s: (c.arm(s), c.takeoff(s, None)), 6.0: start}
    for k in range(int(6.0 / 0.05), int(16.0 / 0.05)):  # a 20 Hz setpoint stream, as MAVSDK sends
        t = k * 0.05
        events[t + 1e-6] = stream((0.8, 0.0, 0.0) if t < 12.0 else (0.0, 0.0, 0.0))
    _, cm, trace = fly(0, 16.0, events)
    p_start, _ = _at(trace, 6.0)
    p, v = _at(trace, 11.5)
    assert v[0] == pytest.approx(0.8, abs=0.08)
    assert abs(v[1]) < 0.05
    assert p[2] == pytest.approx(p_start[2], abs=0.15)
    assert cm.mode is FlightMode.OFFBOARD
    _, v_end = _at(trace, 15.9)
    assert max(abs(x) for x in v_end) < 0.1


def test_idle_and_stop_setpoints() -> None:
    gains = build_gains(make_store(CFG, 1), CFG, False)
    _, out = control_step(
        gains, ControlState(), Idle(), (0, 0, 0), (0, 0, 0), quat.IDENTITY, (0, 0, 0), 0.004
    )
    assert out.rotor_speed_rad_s == pytest.approx((gains.idle_speed_rad_s,) * 4)
    assert 0.0 < gains.idle_speed_rad_s < CFG.cobot.hover_rotor_speed_rad_s(CFG.world)
    _, out = control_step(
        gains, ControlState(), Stop(), (0, 0, 0), (0, 0, 0), quat.IDENTITY, (0, 0, 0), 0.004
    )
    assert out.rotor_speed_rad_s == (0.0, 0.0, 0.0, 0.0)


def _stream(events: dict[float, Event], t0: float, t1: float, sp: object) -> None:
    """A 20 Hz offboard stream of ``sp`` from t0 to t1 (as MAVSDK or the companion sends it)."""
    for k in range(round(t0 / 0.05), round(t1 / 0.05)):
        events[k * 0.05 + 1e-6] = lambda c, s, sp=sp: c.offboard_setpoint(sp, s.t_s)  # type: ignore[misc]


def _offboard(c: Commander, s: Sensed) -> None:
    assert c.set_mode(FlightMode.OFFBOARD, s).result == 0


def test_offboard_attitude_setpoint_tilts_and_accelerates() -> None:
    from sitl_models.vehicle.fc.cascade import AttitudeSetpoint

    roll = math.radians(10.0)
    sp = AttitudeSetpoint(quat.from_euler(roll, 0.0, 0.0), HOVER_N / math.cos(roll))
    events: dict[float, Event] = {0.0: lambda c, s: (c.arm(s), c.takeoff(s, None))}
    _stream(events, 6.0, 9.0, sp)
    events[6.1] = _offboard
    _, cm, trace = fly(0, 9.0, events)
    r = [math.degrees(quat.to_euler(q)[0]) for t, _, _, q in trace if 7.0 < t < 9.0]
    assert min(r) > 8.5
    assert max(r) < 11.5
    p0, _ = _at(trace, 6.1)
    p1, v1 = _at(trace, 8.9)
    assert v1[1] > 0.3  # a positive roll (right wing down) pushes east
    assert abs(p1[2] - p0[2]) < 0.3  # thrust / cos(roll) keeps the height
    assert cm.mode is FlightMode.OFFBOARD


def test_offboard_position_then_return_lands_at_home() -> None:
    target = (3.0, 2.0, -3.0)
    events: dict[float, Event] = {0.0: lambda c, s: (c.arm(s), c.takeoff(s, None))}
    _stream(events, 6.0, 20.0, TrajectorySetpoint(p_ned_m=target, yaw_rad=0.0))
    events[6.1] = _offboard
    events[20.0] = lambda c, s: c.set_mode(FlightMode.RTL, s)
    w, cm, trace = fly(0, 50.0, events)
    p, _ = _at(trace, 19.9)
    assert p == pytest.approx(target, abs=0.15)
    home = trace[0][1]
    end = w.cobot_state(0).p_ned_m
    assert math.hypot(end[0] - home[0], end[1] - home[1]) < 0.3
    assert cm.landed
    assert not cm.armed
    climb = min(pp[2] for t, pp, _, _ in trace if t > 20.0)
    assert climb < home[2] - make_store(CFG, 1).get("RTL_RETURN_ALT") + 0.3  # climbed to RTL_RETURN_ALT first


@pytest.mark.parametrize(("yaw_deg", "slope_deg"), [(0.0, 5.0), (180.0, -5.0), (90.0, 0.0)])
def test_energy_range_uses_the_slope_along_the_heading(yaw_deg: float, slope_deg: float) -> None:
    from sitl_models.terrain import SlopeTerrain
    from sitl_models.vehicle.energy_range import ranges_m, slope_along_heading_deg

    w = World(CFG, terrain=SlopeTerrain(5.0), cobot_count=1, initial_yaw_rad=[math.radians(yaw_deg)])
    st = w.cobot_state(0)
    assert slope_along_heading_deg(w, st) == pytest.approx(slope_deg, abs=1e-6)
    roll, fly = ranges_m(CFG, w, st, None)
    flat = World(CFG, cobot_count=1)
    roll0, fly0 = ranges_m(CFG, flat, flat.cobot_state(0), None)
    if slope_deg > 0:
        assert roll < roll0
        assert fly < fly0
    elif slope_deg == 0:
        assert roll == pytest.approx(roll0)


def test_reposition_flies_to_the_target_at_cruise_speed() -> None:
    target = (4.0, 2.0, -3.0)
    events: dict[float, Event] = {
        0.0: lambda c, s: (c.arm(s), c.takeoff(s, None)),
        6.0: lambda c, s: c.reposition(s, target),
    }
    _, cm, trace = fly(0, 20.0, events)
    p, v = _at(trace, 19.9)
    assert p == pytest.approx(target, abs=0.2)
    assert max(abs(x) for x in v) < 0.1
    cruise = make_store(CFG, 1).get("MPC_XY_CRUISE")
    speed = max(math.hypot(vv[0], vv[1]) for t, _, vv, _ in trace if t > 6.0)
    assert cruise * 0.8 < speed < cruise * 1.3
    assert cm.mode is FlightMode.HOLD
