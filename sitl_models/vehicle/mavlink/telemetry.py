"""Telemetry messages of one Cobot, built as PX4 fills them, from one snapshot of the vehicle.

Each builder takes a ``Snapshot`` and returns the message's field values in the order of the
pymavlink constructor (``mavlink_map[id](*values)`` is the message; ``frames.packer(id)`` packs the
same bytes without the object); ``BUILDERS`` maps the message id to its builder (what
SET_MESSAGE_INTERVAL and MAV_CMD_REQUEST_MESSAGE may name). A snapshot reads the flight-core row and
asks the vehicle for the rest (physics state, dock, link counters, energy ranges) only when a
message due needs it.
Times are vehicle (simulation) time since boot. Estimates (PX4's EKF output) feed attitude and
position; HIGHRES_IMU is the noisy IMU; battery and dock state come from the physics.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Generic, Protocol, TypeVar

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.quat import Quat, Vec3, to_euler
from sitl_models.vehicle.geodesy import GeoOrigin, ned_to_geo
from sitl_models.vehicle.px4_modes import FlightMode, base_mode
from sitl_models.world_api import BatteryState, CobotState, DockStatus, Estimate, ImuSample

NAN = float("nan")
Values = tuple[Any, ...]  # a message's field values in its pymavlink constructor's order
UINT16_MAX = 65535

# SYS_STATUS sensor bits PX4 reports for a healthy multicopter with GPS (MAVSDK derives its
# health flags -- gyro, accel, mag calibrated, local/global position ok, armable -- from them).
_SENSORS = (
    mavlink.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | mavlink.MAV_SYS_STATUS_SENSOR_3D_MAG
    | mavlink.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | mavlink.MAV_SYS_STATUS_SENSOR_GPS
    | mavlink.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | mavlink.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | mavlink.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | mavlink.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | mavlink.MAV_SYS_STATUS_AHRS
    | mavlink.MAV_SYS_STATUS_SENSOR_BATTERY
    | mavlink.MAV_SYS_STATUS_PREARM_CHECK
)


T = TypeVar("T")


class cached_property(Generic[T]):  # noqa: N801 - functools' has a lock per access (3.11)
    """Computed on first access, then an instance attribute."""

    def __init__(self, fn: Callable[[Any], T]) -> None:
        self.fn = fn
        self.name = fn.__name__

    def __get__(self, obj: Any, owner: Any = None) -> T:
        value = self.fn(obj)
        obj.__dict__[self.name] = value
        return value


class SnapshotSource(Protocol):
    """What a ``Snapshot`` asks its vehicle for, only when a message due this tick needs it."""

    sysid: int
    geo: GeoOrigin
    cells: int

    @property
    def mode(self) -> FlightMode: ...
    @property
    def armed(self) -> bool: ...
    @property
    def home_ned_m(self) -> Vec3: ...

    def system_status(self) -> int: ...
    def landed_state(self) -> int: ...
    def cobot_state(self) -> CobotState: ...
    def dock_status(self) -> DockStatus: ...
    def partner_sysid(self, dock: DockStatus) -> int: ...
    def comm_errors(self) -> tuple[int, int]: ...
    def energy_ranges(self, state: CobotState) -> tuple[float, float]: ...
    def max_thrust(self) -> float: ...


class Snapshot:
    """Everything the telemetry of one Cobot reads this tick: the flight-core row ``r`` (a list:
    estimate, IMU, cascade outputs) and, on first use, what the vehicle and the physics know."""

    def __init__(self, src: SnapshotSource, r: list[float], with_ranges: bool = False) -> None:
        self.src = src
        self.r = r
        self.t_s: float = r[L.S_T]
        self.sysid = src.sysid
        self.geo = src.geo
        self.cells = src.cells
        self.with_ranges = with_ranges

    @cached_property
    def est(self) -> Estimate:
        r = self.r
        return Estimate(self.t_s, _v3(r, L.S_P), _v3(r, L.S_V), _q(r, L.S_Q))

    @cached_property
    def imu(self) -> ImuSample:
        return ImuSample(self.t_s, _v3(self.r, L.S_GYRO), _v3(self.r, L.S_ACC))

    @cached_property
    def gyro_lp_B_rad_s(self) -> Vec3:
        return _v3(self.r, L.X_GYRO_LP) if self.r[L.X_GYRO_LP_OK] else (0.0, 0.0, 0.0)

    @cached_property
    def q_sp_ned_frd(self) -> Quat | None:
        return _q(self.r, L.O_Q_SP) if self.r[L.O_Q_SP_OK] else None

    @cached_property
    def rate_sp_B_rad_s(self) -> Vec3:
        return _v3(self.r, L.O_RATE_SP)

    @cached_property
    def thrust_sp_frac(self) -> float:
        return self.r[L.O_THRUST_SP] / self.src.max_thrust()

    @cached_property
    def state(self) -> CobotState:
        return self.src.cobot_state()

    @cached_property
    def dock(self) -> DockStatus:
        return self.src.dock_status()

    @cached_property
    def mode(self) -> FlightMode:
        return self.src.mode

    @cached_property
    def armed(self) -> bool:
        return self.src.armed

    @cached_property
    def system_status(self) -> int:
        return self.src.system_status()

    @cached_property
    def landed_state(self) -> int:
        return self.src.landed_state()

    @cached_property
    def home_ned_m(self) -> Vec3:
        return self.src.home_ned_m

    @cached_property
    def partner_sysid(self) -> int:
        return self.src.partner_sysid(self.dock)

    @cached_property
    def _comm(self) -> tuple[int, int]:
        return self.src.comm_errors()

    @property
    def drop_rate_comm(self) -> int:  # in 1/100 % (SYS_STATUS units)
        return self._comm[0]

    @property
    def errors_comm(self) -> int:
        return self._comm[1]

    @cached_property
    def _ranges(self) -> tuple[float, float]:
        return self.src.energy_ranges(self.state) if self.with_ranges else (NAN, NAN)

    @property
    def range_roll_m(self) -> float:
        return self._ranges[0]

    @property
    def range_fly_m(self) -> float:
        return self._ranges[1]


def _v3(r: list[float], c: int) -> Vec3:
    return (r[c], r[c + 1], r[c + 2])


def _q(r: list[float], c: int) -> Quat:
    return (r[c], r[c + 1], r[c + 2], r[c + 3])


def _ms(t_s: float) -> int:
    return int(t_s * 1000.0) & 0xFFFFFFFF


def _us(t_s: float) -> int:
    return int(t_s * 1e6)


def heartbeat(s: Snapshot) -> Values:
    return (
        mavlink.MAV_TYPE_QUADROTOR,
        mavlink.MAV_AUTOPILOT_PX4,
        base_mode(s.mode, s.armed),
        s.mode.custom_mode,
        s.system_status,
        3,
    )


def attitude(s: Snapshot) -> Values:
    r, p, y = to_euler(s.est.q_ned_frd)
    w = s.gyro_lp_B_rad_s
    return (_ms(s.t_s), r, p, y, w[0], w[1], w[2])


def attitude_quaternion(s: Snapshot) -> Values:
    q = s.est.q_ned_frd
    w = s.gyro_lp_B_rad_s
    return (_ms(s.t_s), q[0], q[1], q[2], q[3], w[0], w[1], w[2], [0.0, 0.0, 0.0, 0.0])


def highres_imu(s: Snapshot) -> Values:
    a = s.imu.accel_B_m_s2
    g = s.imu.gyro_B_rad_s
    updated = 0x3F  # xacc..zgyro
    return (_us(s.imu.t_s), a[0], a[1], a[2], g[0], g[1], g[2], 0.0, 0.0, 0.0, 0.0, 0.0, NAN, NAN, updated, 0)


def local_position_ned(s: Snapshot) -> Values:
    p, v = s.est.p_ned_m, s.est.v_ned_m_s
    return (_ms(s.t_s), p[0], p[1], p[2], v[0], v[1], v[2])


def global_position_int(s: Snapshot) -> Values:
    p, v = s.est.p_ned_m, s.est.v_ned_m_s
    lat, lon, alt = ned_to_geo(s.geo, p[0], p[1], p[2])
    rel = s.home_ned_m[2] - p[2]
    hdg = round(math.degrees(to_euler(s.est.q_ned_frd)[2]) % 360.0 * 100.0) % 36000
    return (
        _ms(s.t_s),
        round(lat * 1e7),
        round(lon * 1e7),
        round(alt * 1000.0),
        round(rel * 1000.0),
        _clamp16(v[0] * 100.0),
        _clamp16(v[1] * 100.0),
        _clamp16(v[2] * 100.0),
        hdg,
    )


def _clamp16(x: float) -> int:
    return max(-32768, min(32767, round(x)))


def _battery_pct(b: BatteryState) -> int:
    return max(0, min(100, round(b.remaining_fraction * 100.0)))


def sys_status(s: Snapshot) -> Values:
    b = s.state.battery
    return (
        _SENSORS,
        _SENSORS,
        _SENSORS,
        0,
        round(b.voltage_V * 1000.0),
        _clamp16(b.current_A * 100.0),
        _battery_pct(b),
        s.drop_rate_comm,
        s.errors_comm & 0xFFFF,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
    )


def battery_status(s: Snapshot) -> Values:
    b = s.state.battery
    cells = max(1, min(10, s.cells))
    cell_mv = min(UINT16_MAX - 1, round(b.voltage_V / cells * 1000.0))
    voltages = [cell_mv] * cells + [UINT16_MAX] * (10 - cells)
    used_mah = round(b.energy_used_J / max(b.voltage_V, 1e-3) / 3.6)
    return (
        0,
        mavlink.MAV_BATTERY_FUNCTION_ALL,
        mavlink.MAV_BATTERY_TYPE_LIPO,
        32767,  # temperature unknown (INT16_MAX)
        voltages,
        _clamp16(b.current_A * 100.0),
        used_mah,
        round(b.energy_used_J / 100.0),  # hJ
        _battery_pct(b),
        0,
        mavlink.MAV_BATTERY_CHARGE_STATE_OK,
        [0, 0, 0, 0],
        0,
        0,
    )


def extended_sys_state(s: Snapshot) -> Values:
    return (mavlink.MAV_VTOL_STATE_UNDEFINED, s.landed_state)


def home_position(s: Snapshot) -> Values:
    h = s.home_ned_m
    lat, lon, alt = ned_to_geo(s.geo, h[0], h[1], h[2])
    return (
        round(lat * 1e7),
        round(lon * 1e7),
        round(alt * 1000.0),
        h[0],
        h[1],
        h[2],
        [1.0, 0.0, 0.0, 0.0],
        NAN,
        NAN,
        NAN,
        _us(s.t_s),
    )


def vfr_hud(s: Snapshot) -> Values:
    v = s.est.v_ned_m_s
    p = s.est.p_ned_m
    hdg = round(math.degrees(to_euler(s.est.q_ned_frd)[2]) % 360.0) % 360
    return (
        math.hypot(v[0], v[1]),
        math.hypot(v[0], v[1]),
        hdg,
        round(100.0 * s.thrust_sp_frac),
        s.geo.alt_m - p[2],
        -v[2],
    )


def attitude_target(s: Snapshot) -> Values:
    q = s.q_sp_ned_frd if s.q_sp_ned_frd is not None else s.est.q_ned_frd
    w = s.rate_sp_B_rad_s
    return (_ms(s.t_s), 0, list(q), w[0], w[1], w[2], s.thrust_sp_frac)


def actuator_output_status(s: Snapshot) -> Values:
    """The four rotors' actual speeds [rad/s] in actuator[0..3] (PX4 motor order), bits 0-3 active."""
    n = s.state.rotor_speed_rad_s
    return (_us(s.t_s), 0xF, [*n, *([0.0] * 28)])


def dock_status(s: Snapshot) -> Values:
    d = s.dock
    return (
        _us(s.t_s),
        [int(d.sides[0].engaged), int(d.sides[1].engaged)],
        [int(d.sides[0].contact), int(d.sides[1].contact)],
        [d.sides[0].holding_force_N, d.sides[1].holding_force_N],
        s.partner_sysid,
        int(d.docked),
        int(d.dock_pose),
    )


def energy_status(s: Snapshot) -> Values:
    b = s.state.battery
    return (
        _us(s.t_s),
        b.power_W,
        b.energy_used_J / 100.0,
        b.energy_remaining_J / 100.0,
        s.range_roll_m,
        s.range_fly_m,
    )


BUILDERS: dict[int, Callable[[Snapshot], Values]] = {
    mavlink.MAVLINK_MSG_ID_HEARTBEAT: heartbeat,
    mavlink.MAVLINK_MSG_ID_SYS_STATUS: sys_status,
    mavlink.MAVLINK_MSG_ID_ATTITUDE: attitude,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: attitude_quaternion,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED: local_position_ned,
    mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: global_position_int,
    mavlink.MAVLINK_MSG_ID_HIGHRES_IMU: highres_imu,
    mavlink.MAVLINK_MSG_ID_BATTERY_STATUS: battery_status,
    mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: extended_sys_state,
    mavlink.MAVLINK_MSG_ID_HOME_POSITION: home_position,
    mavlink.MAVLINK_MSG_ID_VFR_HUD: vfr_hud,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET: attitude_target,
    mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS: actuator_output_status,
    mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: dock_status,
    mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: energy_status,
}

_ID = mavlink
# Default rates [Hz] per link, after PX4's "onboard" (API, 14540) and "normal" (GCS, 14550) modes
# (mavlink_main.cpp configure_streams_to_default): HIGHRES_IMU 50 Hz on the API link, as PX4; a
# client that needs more asks (the companion sets 250 Hz with SET_MESSAGE_INTERVAL). The
# SHAPESHIFTER_* streams and ACTUATOR_OUTPUT_STATUS are this vehicle's own.
API_RATES_HZ: dict[int, float] = {
    _ID.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    _ID.MAVLINK_MSG_ID_HIGHRES_IMU: 50.0,
    _ID.MAVLINK_MSG_ID_ATTITUDE: 100.0,
    _ID.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 50.0,
    _ID.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 30.0,
    _ID.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 50.0,
    _ID.MAVLINK_MSG_ID_SYS_STATUS: 5.0,
    _ID.MAVLINK_MSG_ID_BATTERY_STATUS: 0.5,
    _ID.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 5.0,
    _ID.MAVLINK_MSG_ID_HOME_POSITION: 0.5,
    _ID.MAVLINK_MSG_ID_VFR_HUD: 10.0,
    _ID.MAVLINK_MSG_ID_ATTITUDE_TARGET: 10.0,
    _ID.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS: 10.0,
    _ID.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: 10.0,
    _ID.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: 10.0,
}
GCS_RATES_HZ: dict[int, float] = {
    _ID.MAVLINK_MSG_ID_HEARTBEAT: 1.0,
    _ID.MAVLINK_MSG_ID_ATTITUDE: 20.0,
    _ID.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: 10.0,
    _ID.MAVLINK_MSG_ID_LOCAL_POSITION_NED: 5.0,
    _ID.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: 5.0,
    _ID.MAVLINK_MSG_ID_SYS_STATUS: 1.0,
    _ID.MAVLINK_MSG_ID_BATTERY_STATUS: 0.5,
    _ID.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: 1.0,
    _ID.MAVLINK_MSG_ID_HOME_POSITION: 0.5,
    _ID.MAVLINK_MSG_ID_VFR_HUD: 4.0,
    _ID.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS: 2.0,
    _ID.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: 2.0,
    _ID.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: 2.0,
}
