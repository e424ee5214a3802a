"""The compiled flight core against the Python flight controller and commander it twins.

``fc.jit_cascade.control_step`` (numba) must give what ``fc.cascade.control_step`` gives for
any gains, state, setpoint kind, estimate, constraints and land flag; the commander's compiled
per-tick pieces likewise against ``land_detector``, ``takeoff`` and ``auto_reference``. Both run
from the same inputs; outputs and new states are compared to 1e-9 (the two differ at most in the
last bits of ``math.hypot``)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from companion.airframe import load_airframe
from sitl_models.vehicle.commander import Commander, Sensed
from sitl_models.vehicle.commander_row import Auto
from sitl_models.vehicle.fc import jit_cascade as cascade
from sitl_models.vehicle.fc import jit_commander
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.auto_reference import Reference
from sitl_models.vehicle.fc.cascade import (
    AttitudeSetpoint,
    ControlOutput,
    ControlState,
    Idle,
    RateSetpoint,
    Stop,
    control_step,
)
from sitl_models.vehicle.fc.land_detector import LandState
from sitl_models.vehicle.fc.position_control import FREE, Constraints, PositionState, TrajectorySetpoint
from sitl_models.vehicle.fc.quat import q_normalized
from sitl_models.vehicle.fc.rate_control import RateState
from sitl_models.vehicle.fc.rows import (
    decode_setpoint,
    encode_setpoint,
    new_rows,
    pack_gains,
    pack_params,
    read_output,
    read_state,
    write_constraints,
    write_sensed,
    write_setpoint,
    write_state,
)
from sitl_models.vehicle.fc.takeoff import TakeoffPhase, TakeoffState
from sitl_models.vehicle.px4_modes import FlightMode
from sitl_models.vehicle.vehicle_params import build_gains, make_store

CFG = load_airframe("titan")
NAN = math.nan
SETTINGS = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])

fin = st.floats(-20.0, 20.0, allow_nan=False)
small = st.floats(-3.0, 3.0, allow_nan=False)
vec3 = st.tuples(fin, fin, fin)
svec3 = st.tuples(small, small, small)
maybe = st.one_of(st.just(NAN), fin)
quat = st.tuples(small, small, small, small).filter(lambda q: sum(x * x for x in q) > 1e-3).map(q_normalized)


@st.composite
def gains(draw: st.DrawFn):  # type: ignore[no-untyped-def]
    store = make_store(CFG, 1)
    store.set("MC_AIRMODE", draw(st.sampled_from([0, 1])))
    store.set("MPC_XY_VEL_D_ACC", draw(st.sampled_from([0.0, 0.2])))
    store.set("SIM_DRAG_FF", draw(st.sampled_from([0.0, 1.0])))
    store.set("MC_YAW_P", draw(st.sampled_from([1.5, 4.0])))
    store.set("MPC_THR_MAX", draw(st.sampled_from([1.0, 0.05])))
    return build_gains(store, CFG, reversed_spin=draw(st.booleans()))


@st.composite
def states(draw: st.DrawFn) -> ControlState:
    opt3 = st.one_of(st.none(), svec3)
    return ControlState(
        PositionState(draw(svec3), draw(opt3), draw(svec3)),
        RateState(draw(svec3), draw(opt3)),
        draw(opt3),
        draw(st.one_of(st.just(NAN), small)),
        draw(st.booleans()),
        draw(st.booleans()),
    )


setpoints = st.one_of(
    st.builds(
        TrajectorySetpoint,
        st.tuples(maybe, maybe, maybe),
        st.tuples(maybe, maybe, maybe),
        st.tuples(maybe, maybe, maybe),
        maybe,
        maybe,
    ),
    st.builds(AttitudeSetpoint, quat, st.floats(0.0, 40.0), st.one_of(st.just(0.0), small)),
    st.builds(RateSetpoint, svec3, st.floats(0.0, 40.0)),
    st.just(Idle()),
    st.just(Stop()),
)
constraints = st.one_of(
    st.just(FREE),
    st.builds(
        Constraints,
        st.floats(-0.5, 3.0),
        st.one_of(st.just(NAN), st.floats(0.0, 1.0)),
        st.one_of(st.just(NAN), st.floats(0.1, 0.8)),
    ),
)


def _close(a: object, b: object) -> bool:
    if a is None or b is None:
        return a is b
    if isinstance(a, tuple):
        assert isinstance(b, tuple)
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return bool(a == pytest.approx(b, rel=1e-9, abs=1e-9))


def _assert_output(got: ControlOutput, want: ControlOutput) -> None:
    names = ("rotor_speed_rad_s", "thrust_N", "torque_B_Nm", "rate_sp_B_rad_s", "q_sp_ned_frd", "thrust_sp_N")
    for name in names:
        assert _close(getattr(got, name), getattr(want, name)), name


def _assert_state(got: ControlState, want: ControlState) -> None:
    assert _close(got.position.vel_int_m_s2, want.position.vel_int_m_s2)
    assert _close(got.position.v_prev_ned_m_s, want.position.v_prev_ned_m_s)
    assert _close(got.position.v_dot_ned_m_s2, want.position.v_dot_ned_m_s2)
    assert _close(got.rate.integral_rad_s2, want.rate.integral_rad_s2)
    assert _close(got.rate.omega_prev_rad_s, want.rate.omega_prev_rad_s)
    assert _close(got.gyro_lp_rad_s, want.gyro_lp_rad_s)
    assert _close(got.yaw_hold_rad, want.yaw_hold_rad)
    assert (got.saturated_rp, got.saturated_yaw) == (want.saturated_rp, want.saturated_yaw)


@SETTINGS
@given(gains(), states(), setpoints, vec3, svec3, quat, svec3, constraints, st.booleans(),
       st.sampled_from([0.004, 0.001, 0.0]))  # fmt: skip
def test_compiled_cascade_equals_python(g, state, sp, p, v, q, gyro, limits, landed, dt) -> None:  # type: ignore[no-untyped-def]
    want_state, want_out = control_step(g, state, sp, p, v, q, gyro, dt, limits, landed)
    rows, k = new_rows(1)
    r = rows[0]
    pack_gains(k[0], g)
    write_state(r, state)
    write_setpoint(r, sp)
    write_constraints(r, limits)
    write_sensed(r, p, v, q, gyro)
    r[L.C_LANDED] = 1.0 if landed else 0.0
    cascade.control_step(r, k[0], dt)
    _assert_output(read_output(r), want_out)
    _assert_state(read_state(r), want_state)


def test_compiled_cascade_holds_a_hover_over_many_ticks() -> None:
    """Closed on itself (state fed back) for 10 s of ticks: the two stay together."""
    g = build_gains(make_store(CFG, 1), CFG, reversed_spin=False)
    rng = np.random.default_rng(3)
    state = ControlState()
    rows, k = new_rows(1)
    r = rows[0]
    pack_gains(k[0], g)
    write_state(r, state)
    sp = TrajectorySetpoint(p_ned_m=(0.0, 0.0, -2.0))
    write_setpoint(r, sp)
    write_constraints(r, FREE)
    r[L.C_LANDED] = 0.0
    for _ in range(2500):
        n = rng.normal(0.0, 0.05, 3)
        p = (float(n[0]), float(n[1]), float(n[2]) - 2.0)
        v = tuple(float(x) for x in rng.normal(0.0, 0.05, 3))
        e = rng.normal(0.0, 0.01, 3)
        q = q_normalized((1.0, float(e[0]), float(e[1]), float(e[2])))
        w = tuple(float(x) for x in rng.normal(0.0, 0.02, 3))
        state, out = control_step(g, state, sp, p, v, q, w, 0.004, FREE, False)  # type: ignore[arg-type]
        write_sensed(r, p, v, q, w)  # type: ignore[arg-type]
        cascade.control_step(r, k[0], 0.004)
        _assert_output(read_output(r), out)
    _assert_state(read_state(r), state)


# ---- the commander's tick ---------------------------------------------------------------------------
def _commander(row: np.ndarray, store: object) -> Commander:
    hover = CFG.cobot.mass_kg * CFG.world.gravity_m_s2
    return Commander(store, hover, CFG.world.gravity_m_s2, row=row)  # type: ignore[arg-type]


offboard = st.one_of(
    st.none(),
    st.builds(TrajectorySetpoint, st.tuples(maybe, maybe, maybe), st.tuples(maybe, maybe, maybe),
              st.tuples(maybe, maybe, maybe), maybe, maybe),
    st.builds(AttitudeSetpoint, quat, st.floats(0.0, 3.0), st.just(0.0)),
    st.builds(RateSetpoint, svec3, st.floats(0.0, 3.0)),
)  # fmt: skip
times = st.floats(0.0, 30.0)
COMMANDER_COLUMNS = list(range(L.C_ARMED, L.C_RTL_PHASE + 1))


@st.composite
def commander_rows(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, object]:
    store = make_store(CFG, 1)
    store.set("COM_DISARM_LAND", draw(st.sampled_from([2.0, -1.0, 0.0])))
    store.set("COM_SPOOLUP_TIME", draw(st.sampled_from([1.0, 0.0])))
    store.set("MPC_TKO_RAMP_T", draw(st.sampled_from([3.0, 0.0])))
    rows, k = new_rows(1)
    r = rows[0]
    pack_gains(k[0], build_gains(store, CFG, reversed_spin=False))
    pack_params(k[0], store, CFG)
    c = _commander(r, store)
    often = st.sampled_from([True, True, True, True, False])
    rarely = often.map(lambda b: not b)
    c.armed = draw(often)
    c.mode = draw(st.sampled_from(list(FlightMode)))
    c.engaged = draw(st.booleans())
    c.land = LandState(draw(st.booleans()), draw(st.one_of(st.just(NAN), times)))
    c.flown_since_arming = draw(st.booleans())
    c.armed_t_s, c.landed_t_s = draw(times), draw(times)
    c.offboard_sp = draw(offboard)
    t_s = draw(times)
    c.offboard_t_s = draw(st.one_of(st.just(-math.inf), st.floats(0.0, 1.5).map(lambda d: t_s - d)))
    c.battery_level = draw(st.sampled_from([0, 0, 0, 1, 2, 3]))
    c.last_thrust_cmd_N = draw(st.floats(0.0, 3.0))
    phase = draw(st.sampled_from(list(TakeoffPhase)))
    c.takeoff_state = TakeoffState(phase, draw(times), draw(st.floats(0.0, 1.0)))
    if draw(often):
        target = draw(st.tuples(small, small, small))
        ref = Reference(draw(svec3), draw(svec3), draw(svec3))
        c._auto = Auto(target, ref, draw(st.sampled_from(["", "climb", "return", "land"])))
    write_sensed(r, draw(svec3), draw(svec3), draw(quat), draw(svec3))
    r[L.S_T] = t_s
    r[L.S_ON_GROUND] = float(draw(st.booleans()))
    r[L.S_DOCKED], r[L.S_DOCK_POSE] = float(draw(rarely)), float(draw(rarely))
    r[L.S_BATTERY] = draw(st.sampled_from([1.0, 1.0, 1.0, 0.5, 0.1, 0.06, 0.04]))
    return rows, k, store


def _sensed(r: np.ndarray) -> Sensed:
    def v3(c: int) -> tuple[float, float, float]:
        return (float(r[c]), float(r[c + 1]), float(r[c + 2]))

    q = (float(r[L.S_Q]), float(r[L.S_Q + 1]), float(r[L.S_Q + 2]), float(r[L.S_Q + 3]))
    return Sensed(float(r[L.S_T]), v3(L.S_P), v3(L.S_V), q, bool(r[L.S_ON_GROUND]), bool(r[L.S_DOCKED]),
                  bool(r[L.S_DOCK_POSE]), float(r[L.S_BATTERY]))  # fmt: skip


@settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(commander_rows(), st.sampled_from([0.004, 0.001]))
def test_compiled_commander_tick_equals_python(case, dt) -> None:  # type: ignore[no-untyped-def]
    rows, k, store = case
    before = rows[0].copy()
    fast = rows[0].copy()
    c = _commander(rows[0], store)
    mode, armed = c.mode, c.armed
    sp = c.update(_sensed(rows[0]), dt)
    if not jit_commander.commander_tick(fast, k[0], dt):
        assert np.array_equal(fast, before, equal_nan=True)  # nothing written: Python runs this tick
        return
    assert not c.outbox
    assert (c.mode, c.armed, c.failsafe) == (mode, armed, "")
    got, want = fast[COMMANDER_COLUMNS], rows[0][COMMANDER_COLUMNS]
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12, equal_nan=True), np.flatnonzero(
        ~np.isclose(got, want, rtol=1e-12, atol=1e-12, equal_nan=True)
    )
    fast_sp = decode_setpoint(fast[L.SP_KIND], fast[L.SP : L.SP + L.NSP])
    assert type(fast_sp) is type(sp)
    if isinstance(sp, TrajectorySetpoint | AttitudeSetpoint | RateSetpoint):
        assert _close(tuple(encode_setpoint(fast_sp)[1]), tuple(encode_setpoint(sp)[1]))
