"""What one telemetry message says about a Cobot: pure updates of its ``CobotTrack`` (no events,
no clock), each returning the vehicle time the message carries (s since boot; None without one).

``Fleet`` dispatches through ``UPDATES`` and keeps the fleet's vehicle time; the messages that
also raise events (HEARTBEAT, EXTENDED_SYS_STATE, DOCK_STATUS, STATUSTEXT, COMMAND_ACK) are
handled in ``fleet.py``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink

from .tracks import CobotTrack, GeoOrigin

Update = Callable[[Any, CobotTrack, GeoOrigin | None], float | None]
_EPOCH_US = 1e15  # a time_usec above this is a Unix time, not a vehicle clock


def attitude_quaternion(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    t.q_ned_frd = (msg.q1, msg.q2, msg.q3, msg.q4)
    t.omega_B_rad_s = (msg.rollspeed, msg.pitchspeed, msg.yawspeed)
    return float(msg.time_boot_ms * 1e-3)


def attitude(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    t.omega_B_rad_s = (msg.rollspeed, msg.pitchspeed, msg.yawspeed)
    return float(msg.time_boot_ms * 1e-3)


def highres_imu(msg: Any, _t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    return float(msg.time_usec * 1e-6) if msg.time_usec < _EPOCH_US else None


def attitude_target(msg: Any, _t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    return float(msg.time_boot_ms * 1e-3)


def local_position(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    t.t_local_ms = msg.time_boot_ms
    p = (msg.x, msg.y, msg.z)
    t.p_local_ned_m = p
    t.v_local_ned_m_s = (msg.vx, msg.vy, msg.vz)
    o = t.offset_ned_m
    t.p_world_ned_m = (p[0] + o[0], p[1] + o[1], p[2] + o[2])
    return float(msg.time_boot_ms * 1e-3)


def global_position(msg: Any, t: CobotTrack, origin: GeoOrigin | None) -> float | None:
    t.global_lat_deg = msg.lat * 1e-7
    t.global_lon_deg = msg.lon * 1e-7
    t.global_alt_m = msg.alt * 1e-3
    t.relative_alt_m = msg.relative_alt * 1e-3
    t_s = float(msg.time_boot_ms * 1e-3)
    if origin is None:
        return t_s
    world = origin.to_ned(t.global_lat_deg, t.global_lon_deg, t.global_alt_m)
    p = t.p_local_ned_m
    # Learn where the vehicle's local frame sits in the world from a sample taken at the same
    # instant (or at rest, where timing does not matter).
    if not math.isnan(p[0]) and (msg.time_boot_ms == t.t_local_ms or t.speed_m_s < 0.3):
        t.offset_ned_m = (world[0] - p[0], world[1] - p[1], world[2] - p[2])
    if math.isnan(p[0]):
        t.p_world_ned_m = world
    return t_s


def sys_status(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    if msg.voltage_battery != 0xFFFF:
        t.battery_voltage_V = msg.voltage_battery * 1e-3
    if msg.current_battery >= 0:
        t.battery_current_A = msg.current_battery * 1e-2
    if msg.battery_remaining >= 0:
        t.battery_remaining_pct = float(msg.battery_remaining)
    return None


def battery_status(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    if msg.energy_consumed >= 0:
        t.battery_energy_J = msg.energy_consumed * 100.0  # hJ -> J
    if msg.battery_remaining >= 0:
        t.battery_remaining_pct = float(msg.battery_remaining)
    if msg.current_battery >= 0:
        t.battery_current_A = msg.current_battery * 1e-2
    return None


def energy_status(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    t.power_W = msg.electrical_power
    t.energy_used_J = msg.energy_used * 100.0
    t.energy_remaining_J = msg.energy_remaining * 100.0
    t.range_roll_m = msg.range_roll
    t.range_fly_m = msg.range_fly
    return float(msg.time_usec * 1e-6)


def actuator_output_status(msg: Any, t: CobotTrack, _origin: GeoOrigin | None) -> float | None:
    """Measured rotor speeds, rad/s, in PX4 motor order (the SITL's convention, see docs)."""
    a = msg.actuator
    t.rotor_speed_rad_s = (a[0], a[1], a[2], a[3])
    return float(msg.time_usec * 1e-6) if msg.time_usec < _EPOCH_US else None


UPDATES: dict[int, Update] = {
    mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: attitude_quaternion,
    mavlink.MAVLINK_MSG_ID_ATTITUDE: attitude,
    mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED: local_position,
    mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: global_position,
    mavlink.MAVLINK_MSG_ID_HIGHRES_IMU: highres_imu,
    mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET: attitude_target,
    mavlink.MAVLINK_MSG_ID_SYS_STATUS: sys_status,
    mavlink.MAVLINK_MSG_ID_BATTERY_STATUS: battery_status,
    mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: energy_status,
    mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS: actuator_output_status,
}
