"""COMMAND_LONG / COMMAND_INT handling: every command gets a COMMAND_ACK with PX4's result.

ACCEPTED; TEMPORARILY_REJECTED when the state forbids it now (with a STATUSTEXT reason, as PX4's
commander prints one); DENIED for invalid parameters; UNSUPPORTED for a command this vehicle does
not implement (including the companion's own dialect commands, which are not for an autopilot).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle import px4_modes
from sitl_models.vehicle.commander import FORCE_DISARM_MAGIC, Outcome
from sitl_models.vehicle.geodesy import geo_to_ned

if TYPE_CHECKING:
    from sitl_models.vehicle.vehicle import Vehicle

    from .link import UdpMavLink

A = mavlink.MAV_RESULT_ACCEPTED
TEMP = mavlink.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = mavlink.MAV_RESULT_DENIED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED
FAILED = mavlink.MAV_RESULT_FAILED
INT32_MAX = 2**31 - 1  # COMMAND_INT x/y "unset" (the MAVLink spec)

PX4_VERSION = (1 << 24) | (14 << 16) | (0 << 8) | 255  # 1.14.0, FIRMWARE_VERSION_TYPE_OFFICIAL
CAPABILITIES = (
    mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
    | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_ATTITUDE_TARGET
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_LOCAL_NED
    | mavlink.MAV_PROTOCOL_CAPABILITY_SET_POSITION_TARGET_GLOBAL_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
    | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
)
_FINITE_PARAMS = {
    mavlink.MAV_CMD_COMPONENT_ARM_DISARM: (0,),
    mavlink.MAV_CMD_DO_SET_MODE: (0, 1),
    mavlink.MAV_CMD_SET_MESSAGE_INTERVAL: (0, 1),
    mavlink.MAV_CMD_GET_MESSAGE_INTERVAL: (0,),
    mavlink.MAV_CMD_REQUEST_MESSAGE: (0,),
    mavlink.MAV_CMD_SHAPESHIFTER_PEM: (0,),
    mavlink.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE: (0,),
}
# Commands that change the flight mode: accepted, they hand the rotors back to the flight
# controller (end direct motor control), as a commanded mode change does in PX4.
_MODE_COMMANDS = frozenset(
    (
        mavlink.MAV_CMD_DO_SET_MODE,
        mavlink.MAV_CMD_MISSION_START,
        mavlink.MAV_CMD_DO_ORBIT,
        mavlink.MAV_CMD_NAV_TAKEOFF,
        mavlink.MAV_CMD_NAV_LAND,
        mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    )
)


def autopilot_version(v: Vehicle) -> Any:
    uid = 0x5353_0000_0000_0000 | v.sysid
    return mavlink.MAVLink_autopilot_version_message(
        CAPABILITIES, PX4_VERSION, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, uid, [0] * 18
    )


def handle(v: Vehicle, link: UdpMavLink, msg: Any, cmd: int, p: tuple[float, ...], frame: int | None) -> None:
    """Execute one command and acknowledge it on the link it came from."""
    for k in _FINITE_PARAMS.get(cmd, ()):
        if not math.isfinite(p[k]):
            v.counters["command_nan_param"] += 1
            v.ack(link, msg, cmd, DENIED, f"Command {cmd}: param{k + 1} is not a number")
            return
    out = _execute(v, link, cmd, p, frame)
    v.counters[f"command_{cmd}"] += 1
    if out.result == A and cmd in _MODE_COMMANDS:
        v.reclaim_rotors(f"command {cmd}")
    v.ack(link, msg, cmd, out.result, out.reason)


def _execute(v: Vehicle, link: UdpMavLink, cmd: int, p: tuple[float, ...], frame: int | None) -> Outcome:
    c = v.commander
    s = v.sensed
    if cmd == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
        if p[0] not in (0.0, 1.0):
            return Outcome(DENIED, f"Arm/disarm: param1 must be 0 or 1, got {p[0]:g}")
        force = p[1] == FORCE_DISARM_MAGIC
        if p[0] == 1.0 and not c.armed and v.params.get_int("GF_ACTION") != 0:
            why = v.fence_violation(s.p_ned_m)
            if why is not None:  # PX4's pre-arm geofence check
                return Outcome(TEMP, f"Arming denied: vehicle outside geofence ({why})")
        return c.arm(s) if p[0] == 1.0 else c.disarm(s, force=force)
    if cmd == mavlink.MAV_CMD_DO_SET_MODE:
        return _set_mode(v, int(p[0]), int(p[1]), int(p[2]) if math.isfinite(p[2]) else 0)
    if cmd == mavlink.MAV_CMD_NAV_TAKEOFF:
        z = None
        if math.isfinite(p[6]):
            z = v.geo.alt_m - p[6]  # param7 is AMSL
        return c.takeoff(s, z)
    if cmd == mavlink.MAV_CMD_NAV_LAND:
        return c.set_mode(px4_modes.FlightMode.LAND, s)
    if cmd == mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH:
        return c.set_mode(px4_modes.FlightMode.RTL, s)
    if cmd == mavlink.MAV_CMD_DO_ORBIT:
        return _orbit(v, p, frame)
    if cmd == mavlink.MAV_CMD_MISSION_START:
        return _mission_start(v, p)
    if cmd == mavlink.MAV_CMD_DO_SET_MISSION_CURRENT:
        return _set_mission_current(v, p)
    if cmd == mavlink.MAV_CMD_DO_REPOSITION:
        return _reposition(v, p, frame)
    if cmd == mavlink.MAV_CMD_DO_CHANGE_SPEED:
        if not math.isfinite(p[1]) or p[1] <= 0.0:
            return Outcome(A)  # -1: no change (PX4 accepts it)
        try:
            v.params.set("MPC_XY_CRUISE", min(p[1], v.params.get("MPC_XY_VEL_MAX")))
        except ValueError as exc:
            return Outcome(DENIED, str(exc))
        return Outcome(A)
    if cmd == mavlink.MAV_CMD_DO_FLIGHTTERMINATION:
        if p[0] > 0.5:
            return c.terminate(s)
        return Outcome(A)
    if cmd == mavlink.MAV_CMD_SET_MESSAGE_INTERVAL:
        table = v.streams[id(link)]
        if not table.set_interval(int(p[0]), p[1]):
            return Outcome(DENIED, f"Message {int(p[0])} cannot be streamed by this vehicle")
        return Outcome(A)
    if cmd == mavlink.MAV_CMD_GET_MESSAGE_INTERVAL:
        table = v.streams[id(link)]
        link.send(mavlink.MAVLink_message_interval_message(int(p[0]), table.interval_us(int(p[0]))))
        return Outcome(A)
    if cmd == mavlink.MAV_CMD_REQUEST_MESSAGE:
        return _request_message(v, link, int(p[0]), p[1])
    if cmd == mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES:
        link.send(autopilot_version(v))
        return Outcome(A)
    if cmd == mavlink.MAV_CMD_SHAPESHIFTER_PEM:
        return _pem(v, p)
    if cmd == mavlink.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE:
        return _dock_prepare(v, p)
    if cmd in (mavlink.MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION, mavlink.MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE):
        return Outcome(UNSUPPORTED, f"Command {cmd} is for the companion, not the autopilot")
    v.counters["command_unsupported"] += 1
    return Outcome(UNSUPPORTED)


def _set_mode(v: Vehicle, base: int, main: int, sub: int) -> Outcome:
    if not base & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
        return Outcome(DENIED, "Mode change: only custom (PX4) modes are supported")
    mode = px4_modes.lookup(main, sub)
    if mode is px4_modes.FlightMode.ORBIT:
        return Outcome(TEMP, "Mode POSCTL.ORBIT: start it with MAV_CMD_DO_ORBIT")
    if mode is None:
        name = px4_modes.mode_name(main, sub)
        if px4_modes.known(main, sub):
            return Outcome(TEMP, f"Mode {name} not available: needs manual control")
        return Outcome(DENIED, f"Mode change: unknown mode {name}")
    return v.commander.set_mode(mode, v.sensed)


def set_mode_message(v: Vehicle, link: UdpMavLink, msg: Any) -> None:
    """Legacy SET_MODE (no ack in MAVLink; PX4 answers it with a COMMAND_ACK for DO_SET_MODE)."""
    if msg.target_system not in (0, v.sysid):
        v.counters["wrong_target_system"] += 1
        return
    main, sub = px4_modes.decode_custom_mode(int(msg.custom_mode))
    out = _set_mode(v, int(msg.base_mode), main, sub)
    if out.result == A:
        v.reclaim_rotors("SET_MODE")
    v.ack(link, msg, mavlink.MAV_CMD_DO_SET_MODE, out.result, out.reason)


def _orbit(v: Vehicle, p: tuple[float, ...], frame: int | None) -> Outcome:
    """MAV_CMD_DO_ORBIT: radius, speed, yaw behaviour, centre lat/lon (x/y 1e7 in COMMAND_INT;
    INT32_MAX, the MAVLink spec's "unset", or 0/0 there: no centre), altitude (AMSL; above home in
    a GLOBAL_RELATIVE_ALT frame)."""
    lat, lon, alt = p[4], p[5], p[6]
    unset = frame is not None and ((p[4] == 0 and p[5] == 0) or INT32_MAX in (p[4], p[5]))
    if frame is not None:
        lat, lon = lat * 1e-7, lon * 1e-7
    center = None
    if math.isfinite(lat) and math.isfinite(lon) and not unset:
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            return Outcome(DENIED, "Orbit: latitude/longitude out of range")
        n, e, _ = geo_to_ned(v.geo, lat, lon, 0.0)
        center = (n, e)
    z = None
    if math.isfinite(alt):
        rel = frame in (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
        z = (v.commander.home_ned_m[2] - alt) if rel else (v.geo.alt_m - alt)
    return v.commander.orbit_command(v.sensed, p[0], p[1], p[2], center, z)


def _mission_start(v: Vehicle, p: tuple[float, ...]) -> Outcome:
    """MAV_CMD_MISSION_START: AUTO.MISSION from item param1 (if given and in the mission)."""
    n = v.plans.count(0)
    if math.isfinite(p[0]) and p[0] > 0.0:
        if int(p[0]) >= n:
            return Outcome(DENIED, f"Mission start: item {int(p[0])} is not in the mission of {n}")
        v.plans.set_current(int(p[0]))
    return v.commander.set_mode(px4_modes.FlightMode.MISSION, v.sensed)


def _set_mission_current(v: Vehicle, p: tuple[float, ...]) -> Outcome:
    """MAV_CMD_DO_SET_MISSION_CURRENT: the mission's current item (MISSION_SET_CURRENT's rules)."""
    n = v.plans.count(0)
    if not math.isfinite(p[0]) or not 0 <= int(p[0]) < n:
        return Outcome(DENIED, f"Set mission current: item {p[0]:g} is not in the mission of {n}")
    if v.mission.protocol.handle_set_current(v.world.t_s, int(p[0])):
        return Outcome(TEMP, "Set mission current: a mission transfer is running")
    v.mission.poke()
    return Outcome(A)


def _reposition(v: Vehicle, p: tuple[float, ...], frame: int | None) -> Outcome:
    lat, lon, alt = p[4], p[5], p[6]
    if frame is not None:
        lat, lon = lat * 1e-7, lon * 1e-7
    s = v.sensed
    n, e, d = s.p_ned_m
    if math.isfinite(lat) and math.isfinite(lon):
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            return Outcome(DENIED, "Reposition: latitude/longitude out of range")
        n, e, _ = geo_to_ned(v.geo, lat, lon, 0.0)
    if math.isfinite(alt):
        rel = frame in (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
        d = (v.commander.home_ned_m[2] - alt) if rel else (v.geo.alt_m - alt)
    if math.isfinite(p[0]) and p[0] > 0.0:
        v.params.set("MPC_XY_CRUISE", min(max(p[0], 0.5), v.params.get("MPC_XY_VEL_MAX")))
    return v.commander.reposition(s, (n, e, d))


def _request_message(v: Vehicle, link: UdpMavLink, msg_id: int, p2: float) -> Outcome:
    if msg_id == mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
        link.send(autopilot_version(v))
        return Outcome(A)
    if msg_id == mavlink.MAVLINK_MSG_ID_MESSAGE_INTERVAL:
        mid = int(p2) if math.isfinite(p2) else 0
        link.send(mavlink.MAVLink_message_interval_message(mid, v.streams[id(link)].interval_us(mid)))
        return Outcome(A)
    if v.send_message_now(link, msg_id):
        return Outcome(A)
    v.counters["request_message_denied"] += 1
    return Outcome(DENIED)


def _pem(v: Vehicle, p: tuple[float, ...]) -> Outcome:
    if p[0] not in (0.0, 1.0):
        return Outcome(DENIED, f"PEM: action must be 0 (release) or 1 (engage), got {p[0]:g}")
    side = p[1] if math.isfinite(p[1]) else 0.0
    if side != 0.0:
        return Outcome(DENIED, "PEM: only both sides together (param2 = 0) are supported")
    refusal = v.world.set_pem(v.index, p[0] == 1.0)
    if refusal is not None:
        return Outcome(TEMP, f"PEM {'engage' if p[0] == 1.0 else 'release'} refused: {refusal.reason}")
    v.statustext(mavlink.MAV_SEVERITY_INFO, f"PEM {'engaged' if p[0] == 1.0 else 'released'}")
    return Outcome(A)


def _dock_prepare(v: Vehicle, p: tuple[float, ...]) -> Outcome:
    if p[0] not in (0.0, 1.0):
        return Outcome(DENIED, f"Dock prepare: param1 must be 0 or 1, got {p[0]:g}")
    if v.commander.armed:
        return Outcome(TEMP, "Dock prepare refused: disarm first")
    refusal = v.world.set_dock_pose(v.index, p[0] == 1.0)
    if refusal is not None:
        return Outcome(TEMP, f"Dock prepare refused: {refusal.reason}")
    v.statustext(mavlink.MAV_SEVERITY_INFO, "Dock pose" if p[0] == 1.0 else "Flight pose")
    return Outcome(A)
