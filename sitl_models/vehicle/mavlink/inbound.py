"""Incoming messages of one vehicle: commands, parameters and mission messages (handed to their
modules), offboard setpoints, direct motor commands, SET_MODE, PING and TIMESYNC (``dispatch`` is
called by ``Vehicle.handle``)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.position_control import TrajectorySetpoint
from sitl_models.vehicle.fc.quat import yaw_of
from sitl_models.vehicle.geodesy import geo_to_ned
from sitl_models.vehicle.px4_modes import FlightMode

from . import commands, param_protocol
from .mission_link import MESSAGES as MISSION_MESSAGES
from .motor_direct import MotorRefusal
from .offboard import Refused, attitude_target, position_target

if TYPE_CHECKING:
    from sitl_models.vehicle.vehicle import Vehicle

    from .link import UdpMavLink


def dispatch(v: Vehicle, t: str, msg: Any, link: UdpMavLink) -> None:
    c = v.commander
    now = v.world.t_s
    if t == "COMMAND_LONG":
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
        commands.handle(v, link, msg, msg.command, p, None)
    elif t == "COMMAND_INT":
        p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.x, msg.y, msg.z)
        commands.handle(v, link, msg, msg.command, p, msg.frame)
    elif t in ("PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET"):
        param_protocol.handle(v, link, msg)
    elif t in MISSION_MESSAGES:
        v.mission.handle(v, t, msg, link)
    elif t == "SET_POSITION_TARGET_LOCAL_NED":
        s = v.sensed
        _offboard(v, position_target(msg, s.p_ned_m, yaw_of(s.q_ned_frd)), now)
    elif t == "SET_POSITION_TARGET_GLOBAL_INT":
        _offboard(v, _global_target(v, msg), now)
    elif t == "SET_ATTITUDE_TARGET":
        _offboard(v, attitude_target(msg, v.max_thrust_N), now)
    elif t == "SHAPESHIFTER_MOTOR_COMMAND":
        _motor(v, v.motors.command(tuple(msg.rotor_speed), now, c.armed, _direct_ok(v), msg.seq))
    elif t == "SET_ACTUATOR_CONTROL_TARGET":
        _motor(v, v.motors.legacy(msg, now, c.armed, _direct_ok(v)))
    elif t == "SET_MODE":
        commands.set_mode_message(v, link, msg)
    elif t == "PING":
        if msg.target_system == 0 and msg.target_component == 0:  # a request (PX4 answers these)
            link.send(
                mavlink.MAVLink_ping_message(
                    msg.time_usec, msg.seq, msg.get_srcSystem(), msg.get_srcComponent()
                )
            )
    elif t == "TIMESYNC":
        if msg.tc1 == 0:
            link.send(mavlink.MAVLink_timesync_message(int(now * 1e9), msg.ts1))
        elif v.on_timesync_reply is not None:
            v.on_timesync_reply(link, int(msg.ts1))
    else:
        v.counters[f"ignored_{t}"] += 1


def _direct_ok(v: Vehicle) -> bool:
    """Direct motor control is taken in OFFBOARD, docked or in docking pose (every motor command
    asks: the two flags read from the vehicle's row, not a whole ``sensed`` snapshot)."""
    if v.commander.mode is FlightMode.OFFBOARD:
        return True
    row = v.row
    return bool(row[L.S_DOCKED] != 0.0 or row[L.S_DOCK_POSE] != 0.0)


def _motor(v: Vehicle, refusal: MotorRefusal | None) -> None:
    if refusal is None or refusal.well_formed:
        v.commander.offboard_keepalive(v.world.t_s)
    if refusal is not None:
        v.counters["motor_command_refused"] += 1
        v.statustext(mavlink.MAV_SEVERITY_WARNING, refusal.reason, key="motor_refused", min_interval_s=1.0)
        return
    v.counters["motor_command_accepted"] += 1


def _offboard(v: Vehicle, sp: Any, now: float) -> None:
    if isinstance(sp, Refused):
        v.counters["setpoint_refused"] += 1
        v.statustext(
            mavlink.MAV_SEVERITY_WARNING,
            f"Offboard setpoint refused: {sp.reason}",
            key="sp_refused",
            min_interval_s=1.0,
        )
        return
    v.counters["setpoint_accepted"] += 1
    v.commander.offboard_setpoint(sp, now)


def _global_target(v: Vehicle, msg: Any) -> TrajectorySetpoint | Refused:
    frame = int(msg.coordinate_frame)
    rel = frame in (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
    if not rel and frame not in (mavlink.MAV_FRAME_GLOBAL, mavlink.MAV_FRAME_GLOBAL_INT):
        return Refused(f"coordinate frame {frame} not supported")
    if not all(math.isfinite(x) for x in (msg.alt,)):
        return Refused("altitude is not finite")
    alt = msg.alt + (v.geo.alt_m - v.commander.home_ned_m[2] if rel else 0.0)
    n, e, d = geo_to_ned(v.geo, msg.lat_int * 1e-7, msg.lon_int * 1e-7, alt)
    proxy = _LocalProxy(msg, n, e, d)
    s = v.sensed
    return position_target(proxy, s.p_ned_m, yaw_of(s.q_ned_frd))


class _LocalProxy:
    """A SET_POSITION_TARGET_GLOBAL_INT seen as a LOCAL_NED one (same type_mask semantics)."""

    def __init__(self, msg: Any, n: float, e: float, d: float) -> None:
        self.type_mask = msg.type_mask
        self.coordinate_frame = mavlink.MAV_FRAME_LOCAL_NED
        self.x, self.y, self.z = n, e, d
        self.vx, self.vy, self.vz = msg.vx, msg.vy, msg.vz
        self.afx, self.afy, self.afz = msg.afx, msg.afy, msg.afz
        self.yaw, self.yaw_rate = msg.yaw, msg.yaw_rate
