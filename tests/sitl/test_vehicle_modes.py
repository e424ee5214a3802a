"""PX4 rules of the vehicle face, pure: mode encoding, parameters, commander (arming, offboard,
failsafes), offboard setpoint parsing, direct motor commands and stream intervals."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle import px4_modes
from sitl_models.vehicle.commander import ACCEPTED, DENIED, TEMP_REJECTED, Commander, Sensed
from sitl_models.vehicle.fc.cascade import AttitudeSetpoint, Idle, RateSetpoint, Stop
from sitl_models.vehicle.fc.position_control import TrajectorySetpoint
from sitl_models.vehicle.mavlink.motor_direct import MotorDirect
from sitl_models.vehicle.mavlink.offboard import Refused, attitude_target, position_target
from sitl_models.vehicle.mavlink.streams import StreamTable
from sitl_models.vehicle.mavlink.telemetry import API_RATES_HZ, BUILDERS
from sitl_models.vehicle.params import INT32, REAL32, ParamError, decode_bytewise, encode_bytewise
from sitl_models.vehicle.px4_modes import FlightMode
from sitl_models.vehicle.vehicle_params import make_store

CFG = load_airframe("titan")
HOVER_N = CFG.cobot.mass_kg * CFG.world.gravity_m_s2
NAN = math.nan


def sensed(
    t: float = 0.0, z: float = -0.04, on_ground: bool = True, battery: float = 1.0, **kw: bool
) -> Sensed:
    return Sensed(
        t_s=t, p_ned_m=(0.0, 0.0, z), v_ned_m_s=(0.0, 0.0, 0.0), q_ned_frd=(1.0, 0.0, 0.0, 0.0),
        on_ground=on_ground, docked=kw.get("docked", False), dock_pose=kw.get("dock_pose", False),
        battery_fraction=battery,
    )  # fmt: skip


def commander() -> Commander:
    return Commander(make_store(CFG, 1), HOVER_N, CFG.world.gravity_m_s2)


def mode_of(c: Commander) -> FlightMode:
    """The current mode (a call, so that type checkers do not carry narrowing across updates)."""
    return c.mode


def failsafe_of(c: Commander) -> str:
    return c.failsafe


# ---- modes ----------------------------------------------------------------------------------------
def test_custom_mode_encoding_matches_px4() -> None:
    assert FlightMode.OFFBOARD.custom_mode == 6 << 16
    assert FlightMode.HOLD.custom_mode == (4 << 16) | (3 << 24)
    assert FlightMode.LAND.custom_mode == (4 << 16) | (6 << 24)
    assert FlightMode.RTL.custom_mode == (4 << 16) | (5 << 24)
    assert FlightMode.TAKEOFF.custom_mode == (4 << 16) | (2 << 24)
    for m in FlightMode:
        assert px4_modes.lookup(*px4_modes.decode_custom_mode(m.custom_mode)) is m
    assert px4_modes.lookup(3, 0) is None
    assert px4_modes.known(3, 0)
    assert not px4_modes.known(9, 0)
    bm = px4_modes.base_mode(FlightMode.HOLD, armed=True)
    assert bm & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert bm & mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    assert not px4_modes.base_mode(FlightMode.HOLD, armed=False) & mavlink.MAV_MODE_FLAG_SAFETY_ARMED


# ---- parameters -----------------------------------------------------------------------------------
def test_param_store_types_ranges_and_bytewise_encoding() -> None:
    st = make_store(CFG, 2)
    for name in ("MIS_TAKEOFF_ALT", "COM_OF_LOSS_T", "COM_OBL_RC_ACT", "MAV_SYS_ID", "SIM_MOTOR_TO"):
        assert name in st
    assert st.get_int("MAV_SYS_ID") == 2
    assert st.spec("COM_OBL_RC_ACT").param_type == INT32
    assert st.spec("MIS_TAKEOFF_ALT").param_type == REAL32
    wire = st.wire_value("MAV_SYS_ID")
    assert decode_bytewise(wire, INT32) == 2.0  # bytewise, as PX4
    assert wire != 2.0
    assert decode_bytewise(encode_bytewise(-7, INT32), INT32) == -7
    v0 = st.version
    st.set("MIS_TAKEOFF_ALT", 4.0)
    assert st.get("MIS_TAKEOFF_ALT") == 4.0
    assert st.version == v0 + 1
    for bad in (NAN, math.inf, 1000.0):
        with pytest.raises(ParamError):
            st.set("MIS_TAKEOFF_ALT", bad)
    assert st.get("MIS_TAKEOFF_ALT") == 4.0
    with pytest.raises(ParamError):
        st.set("COM_OBL_RC_ACT", 2.5)
    with pytest.raises(ParamError, match="read-only"):
        st.set("MPC_THR_HOVER", 0.5)
    with pytest.raises(ParamError, match="unknown"):
        st.set("NOPE", 1.0)
    assert st.get("MPC_THR_HOVER") == pytest.approx(HOVER_N / CFG.cobot.max_thrust_total_N)


# ---- commander ------------------------------------------------------------------------------------
def test_arming_refusals() -> None:
    c = commander()
    assert c.arm(sensed(battery=0.02)).result == TEMP_REJECTED
    assert "battery" in c.arm(sensed(battery=0.02)).reason
    c.mode = FlightMode.OFFBOARD
    assert c.arm(sensed()).result == TEMP_REJECTED  # no offboard stream
    c.mode = FlightMode.HOLD
    assert c.arm(sensed()).result == ACCEPTED
    assert c.armed
    assert c.arm(sensed()).result == ACCEPTED  # already armed


def test_no_disarm_in_the_air_unless_forced() -> None:
    c = commander()
    c.arm(sensed())
    c.takeoff(sensed(), None)
    for k in range(400):  # spool-up (COM_SPOOLUP_TIME 1 s), then lift-off: 0.1 s without contact
        c.update(sensed(t=k * 0.004, z=-1.0, on_ground=False), 0.004)
    assert not c.landed
    out = c.disarm(sensed(t=1.6, z=-1.0, on_ground=False), force=False)
    assert out.result == TEMP_REJECTED
    assert "not landed" in out.reason
    assert c.armed
    assert c.disarm(sensed(t=1.6, z=-1.0, on_ground=False), force=True).result == ACCEPTED
    assert not c.armed


def test_takeoff_needs_arming_and_no_dock() -> None:
    c = commander()
    assert c.takeoff(sensed(), None).result == TEMP_REJECTED
    c.arm(sensed())
    assert c.takeoff(sensed(dock_pose=True), None).result == TEMP_REJECTED
    assert c.takeoff(sensed(), None).result == ACCEPTED
    assert c.mode is FlightMode.TAKEOFF
    # PX4's spool-up: the rotors idle COM_SPOOLUP_TIME after arming, then the climb starts
    spool = c.params.get("COM_SPOOLUP_TIME")
    assert isinstance(c.update(sensed(), 0.004), Idle)
    assert isinstance(c.update(sensed(t=spool - 0.01), 0.004), Idle)
    assert isinstance(c.update(sensed(t=spool), 0.004), TrajectorySetpoint)


def test_offboard_needs_a_fresh_stream() -> None:
    c = commander()
    s = sensed(t=10.0)
    assert c.set_mode(FlightMode.OFFBOARD, s).result == TEMP_REJECTED
    c.offboard_setpoint(TrajectorySetpoint(v_ned_m_s=(0.0, 0.0, 0.0)), 9.0)  # 1 s old: stale
    assert c.set_mode(FlightMode.OFFBOARD, s).result == TEMP_REJECTED
    c.offboard_setpoint(TrajectorySetpoint(v_ned_m_s=(0.0, 0.0, 0.0)), 9.8)
    assert c.set_mode(FlightMode.OFFBOARD, s).result == ACCEPTED


@pytest.mark.parametrize(
    ("action", "mode", "armed", "terminated"),
    [
        (0, FlightMode.HOLD, True, False),
        (2, FlightMode.HOLD, True, False),
        (3, FlightMode.RTL, True, False),
        (4, FlightMode.LAND, True, False),
        (5, FlightMode.HOLD, True, False),
        (6, FlightMode.OFFBOARD, False, True),
        (7, FlightMode.HOLD, False, False),
    ],
)
def test_offboard_loss_failsafe_follows_com_obl_rc_act(
    action: int, mode: FlightMode, armed: bool, terminated: bool
) -> None:
    c = commander()
    c.params.set("COM_OBL_RC_ACT", action)
    loss_t = c.params.get("COM_OF_LOSS_T")
    c.arm(sensed())
    c.offboard_setpoint(TrajectorySetpoint(v_ned_m_s=(0.0, 0.0, -1.0)), 0.0)
    assert c.set_mode(FlightMode.OFFBOARD, sensed()).result == ACCEPTED
    t = 0.0
    while t < loss_t - 0.01:  # setpoints stop at t = 0: still offboard until COM_OF_LOSS_T
        c.update(sensed(t=t, z=-2.0, on_ground=False), 0.004)
        t += 0.004
    assert c.mode is FlightMode.OFFBOARD
    assert not c.failsafe
    for _ in range(10):
        c.update(sensed(t=t, z=-2.0, on_ground=False), 0.004)
        t += 0.004
    assert mode_of(c) is mode
    assert c.armed is armed
    assert c.terminated is terminated
    assert failsafe_of(c) == "offboard loss"
    assert any("Failsafe" in text for _, text in c.outbox)


def test_motor_commands_keep_offboard_alive() -> None:
    c = commander()
    c.arm(sensed())
    c.offboard_keepalive(0.0)
    assert c.set_mode(FlightMode.OFFBOARD, sensed(t=0.1)).result == ACCEPTED
    for k in range(500):
        c.offboard_keepalive(k * 0.004)
        c.update(sensed(t=k * 0.004), 0.004)
    assert c.mode is FlightMode.OFFBOARD


def test_docked_or_disarmed_means_stop_idle_on_the_ground() -> None:
    c = commander()
    assert isinstance(c.update(sensed(), 0.004), Stop)
    c.arm(sensed())
    assert isinstance(c.update(sensed(t=0.004), 0.004), Idle)
    assert isinstance(c.update(sensed(t=0.008, docked=True), 0.004), Stop)


def test_preflight_auto_disarm() -> None:
    c = commander()
    c.arm(sensed())
    limit = c.params.get("COM_DISARM_PRFLT")
    t = 0.0
    while t < limit - 0.1:
        c.update(sensed(t=t), 0.004)
        t += 0.004
    assert c.armed
    c.update(sensed(t=limit + 0.01), 0.004)
    assert not c.armed


def test_battery_warnings_and_low_battery_action() -> None:
    c = commander()
    c.params.set("COM_LOW_BAT_ACT", 3)
    c.arm(sensed())
    c.takeoff(sensed(), None)
    for k in range(400):  # spool-up 1 s, then in the air
        c.update(sensed(t=k * 0.004, z=-2.0, on_ground=False), 0.004)
    assert not c.landed
    c.update(sensed(t=2.0, z=-2.0, on_ground=False, battery=0.1), 0.004)
    assert c.battery_level == 1
    assert any("low" in t for _, t in c.outbox)
    c.update(sensed(t=2.1, z=-2.0, on_ground=False, battery=0.06), 0.004)
    assert c.mode is FlightMode.RTL
    c.update(sensed(t=2.2, z=-2.0, on_ground=False, battery=0.04), 0.004)
    assert mode_of(c) is FlightMode.LAND


# ---- offboard parsing -----------------------------------------------------------------------------
def _pos_msg(mask: int, frame: int = mavlink.MAV_FRAME_LOCAL_NED, **kw: float) -> SimpleNamespace:
    d = {
        "x": 1.0,
        "y": 2.0,
        "z": -3.0,
        "vx": 0.5,
        "vy": 0.0,
        "vz": 0.0,
        "afx": 0.0,
        "afy": 0.0,
        "afz": 0.0,
        "yaw": 0.3,
        "yaw_rate": 0.0,
    }
    d.update(kw)
    return SimpleNamespace(type_mask=mask, coordinate_frame=frame, **d)


VEL_ONLY = 1 | 2 | 4 | 64 | 128 | 256 | 2048


def test_position_target_type_mask_is_honoured() -> None:
    sp = position_target(_pos_msg(VEL_ONLY), (0.0, 0.0, 0.0), 0.0)
    assert isinstance(sp, TrajectorySetpoint)
    assert all(math.isnan(x) for x in sp.p_ned_m)
    assert sp.v_ned_m_s == (0.5, 0.0, 0.0)
    assert sp.yaw_rad == 0.3
    assert math.isnan(sp.yawspeed_rad_s)
    pos = position_target(_pos_msg(8 | 16 | 32 | 64 | 128 | 256 | 1024 | 2048), (0.0, 0.0, 0.0), 0.0)
    assert isinstance(pos, TrajectorySetpoint)
    assert pos.p_ned_m == (1.0, 2.0, -3.0)
    assert all(math.isnan(x) for x in pos.v_ned_m_s)
    assert math.isnan(pos.yaw_rad)
    # an ignored field may hold garbage (NaN) without harm
    ok = position_target(_pos_msg(VEL_ONLY, x=NAN, afz=math.inf), (0.0, 0.0, 0.0), 0.0)
    assert isinstance(ok, TrajectorySetpoint)


def test_position_target_frames() -> None:
    body = position_target(_pos_msg(VEL_ONLY, frame=mavlink.MAV_FRAME_BODY_NED), (0.0, 0.0, 0.0), math.pi / 2)
    assert isinstance(body, TrajectorySetpoint)
    assert body.v_ned_m_s == pytest.approx((0.0, 0.5, 0.0), abs=1e-12)  # forward while facing east
    off = position_target(
        _pos_msg(8 | 16 | 32 | 64 | 128 | 256 | 1024 | 2048, frame=mavlink.MAV_FRAME_LOCAL_OFFSET_NED),
        (10.0, 0.0, -1.0), 0.0,
    )  # fmt: skip
    assert isinstance(off, TrajectorySetpoint)
    assert off.p_ned_m == (11.0, 2.0, -4.0)


@pytest.mark.parametrize(
    ("msg", "why"),
    [
        (_pos_msg(VEL_ONLY, vx=NAN), "not finite"),
        (_pos_msg(VEL_ONLY, vx=1e6), "out of range"),
        (_pos_msg(VEL_ONLY, yaw=math.inf), "yaw"),
        (_pos_msg(VEL_ONLY | 8 | 16 | 32), "ignores"),
        (_pos_msg(VEL_ONLY | 512), "force"),
        (_pos_msg(VEL_ONLY, frame=mavlink.MAV_FRAME_GLOBAL), "frame"),
    ],
)
def test_bad_position_targets_are_refused(msg: SimpleNamespace, why: str) -> None:
    out = position_target(msg, (0.0, 0.0, 0.0), 0.0)
    assert isinstance(out, Refused)
    assert why in out.reason


def _att_msg(mask: int, thrust: float = 0.05, q: tuple[float, ...] = (1.0, 0.0, 0.0, 0.0)) -> SimpleNamespace:
    return SimpleNamespace(
        type_mask=mask, q=list(q), body_roll_rate=0.1, body_pitch_rate=0.0, body_yaw_rate=0.2, thrust=thrust
    )


def test_attitude_target_attitude_or_rates() -> None:
    a = attitude_target(_att_msg(1 | 2), 32.0)
    assert isinstance(a, AttitudeSetpoint)
    assert a.thrust_N == pytest.approx(1.6)
    assert a.yawspeed_ff_rad_s == 0.2
    r = attitude_target(_att_msg(128), 32.0)
    assert isinstance(r, RateSetpoint)
    assert r.omega_sp_B_rad_s == (0.1, 0.0, 0.2)
    for bad in (
        _att_msg(0, thrust=1.5),
        _att_msg(0, thrust=NAN),
        _att_msg(0, q=(2.0, 0, 0, 0)),
        _att_msg(64),
    ):
        assert isinstance(attitude_target(bad, 32.0), Refused)
    assert isinstance(attitude_target(_att_msg(128 | 7), 32.0), Refused)


# ---- direct motor commands ------------------------------------------------------------------------
def test_motor_direct_rules_and_timeout() -> None:
    n_max = CFG.cobot.max_rotor_speed_rad_s(CFG.world)
    m = MotorDirect(n_max)
    assert m.command((100.0,) * 4, 0.0, armed=False, allowed_mode=True) is not None
    assert m.command((100.0,) * 4, 0.0, armed=True, allowed_mode=False) is not None
    assert m.command((NAN, 1.0, 1.0, 1.0), 0.0, armed=True, allowed_mode=True) is not None
    assert m.command((-1.0, 1.0, 1.0, 1.0), 0.0, armed=True, allowed_mode=True) is not None
    assert m.command((2 * n_max, 1.0, 1.0, 1.0), 0.0, armed=True, allowed_mode=True) is not None
    assert not m.active
    assert m.command((100.0, 200.0, 300.0, 400.0), 1.0, armed=True, allowed_mode=True, seq=5) is None
    assert m.active
    assert m.speeds_rad_s == (100.0, 200.0, 300.0, 400.0)
    assert m.command((100.0,) * 4, 1.004, armed=True, allowed_mode=True, seq=8) is None
    assert m.lost == 2
    assert m.tick(1.05, 0.1) is None
    msg = m.tick(1.2, 0.1)
    assert msg is not None
    assert "timeout" in msg
    assert m.stopped
    assert m.speeds_rad_s == (0.0,) * 4
    assert m.tick(1.3, 0.1) is None  # said once
    legacy = SimpleNamespace(group_mlx=0, controls=[0.5, 0.5, 0.5, 0.5, 0, 0, 0, 0])
    assert m.legacy(legacy, 2.0, armed=True, allowed_mode=True) is None
    assert m.speeds_rad_s == pytest.approx((0.5 * n_max,) * 4)
    assert not m.stopped
    assert m.legacy(SimpleNamespace(group_mlx=1, controls=[0.0] * 8), 2.0, True, True) is not None
    assert m.legacy(SimpleNamespace(group_mlx=0, controls=[1.5] + [0.0] * 7), 2.0, True, True) is not None


# ---- streams --------------------------------------------------------------------------------------
def test_stream_intervals() -> None:
    tab = StreamTable(API_RATES_HZ, BUILDERS, 0.004)
    imu = mavlink.MAVLINK_MSG_ID_HIGHRES_IMU
    hb = mavlink.MAVLINK_MSG_ID_HEARTBEAT
    counts = {imu: 0, hb: 0}
    for k in range(2500):  # 10 s of ticks
        for mid in tab.due(k * 0.004):
            if mid in counts:
                counts[mid] += 1
    assert counts[imu] == 500  # PX4's default on the onboard (API) link: 50 Hz
    assert counts[hb] == 10
    assert tab.set_interval(imu, 100_000)
    assert tab.interval_us(imu) == 100_000
    assert tab.set_interval(imu, 100)
    assert tab.interval_us(imu) == 4000
    assert tab.set_interval(imu, -1)
    assert tab.interval_us(imu) == -1
    assert tab.set_interval(imu, 0)
    assert tab.interval_us(imu) == 20_000  # back to the default
    assert not tab.set_interval(99999, 1000)
    assert tab.interval_us(99999) == 0
    assert not tab.set_interval(imu, NAN)
    assert DENIED != ACCEPTED


def test_every_parameter_and_streamed_message_is_documented() -> None:
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "px4_emulation.md").read_text()
    for name in make_store(CFG, 1).names:
        assert f"`{name}`" in doc, name
    for mid in BUILDERS:
        assert mavlink.mavlink_map[mid].msgname in doc, mid
