"""Commands to one Cobot (PX4 conventions; see ``commands.py`` for the table)."""

from __future__ import annotations

import math
import time
from typing import Any

from gcs.session.session import CommandResult, GcsSession, refused
from mavlink_dialect import loader, px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink

from .table import AUTOPILOT, NAN, Param, register, track_of

OFFBOARD_RATE_HZ = 20.0
PRESTREAM_S = 0.3
FORCE_DISARM = 21196.0
# SET_POSITION_TARGET_LOCAL_NED type_mask bits: 1-4 pos, 8-32 vel, 64-256 acc, 1024 yaw, 2048 yaw rate.
MASK_VELOCITY = 1 | 2 | 4 | 64 | 128 | 256 | 1024
INT32_MAX = 2**31 - 1  # COMMAND_INT x/y "unset": the vehicle's own centre (the MAVLink spec)
NO_ORIGIN = "no world origin (latitude/longitude of the Home-base) configured"


@register("arm", "arm the motors", True)
def arm(session: GcsSession, sysid: int) -> CommandResult:
    return session.command_long(sysid, AUTOPILOT, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,), name="arm")


@register("disarm", "disarm (force=1 also in the air)", True, Param("force", int, 0, "1: force"))
def disarm(session: GcsSession, sysid: int, force: int) -> CommandResult:
    return session.command_long(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
        (0.0, FORCE_DISARM if force else 0.0),
        name="disarm",
    )


@register("takeoff", "take off (alt_m above home; NaN: MIS_TAKEOFF_ALT)", True, Param("alt_m", float, NAN))
def takeoff(session: GcsSession, sysid: int, alt_m: float) -> CommandResult:
    p7 = NAN
    if not math.isnan(alt_m):
        t = track_of(session, sysid)
        if t is None or math.isnan(t.global_alt_m):
            return refused(
                "takeoff", str(sysid), "an altitude needs GLOBAL_POSITION_INT; omit alt_m for MIS_TAKEOFF_ALT"
            )
        p7 = (t.global_alt_m - t.relative_alt_m) + alt_m
    return session.command_long(
        sysid, AUTOPILOT, mavlink.MAV_CMD_NAV_TAKEOFF, (NAN, NAN, NAN, NAN, NAN, NAN, p7), name="takeoff"
    )


def _offboard(
    session: GcsSession,
    sysid: int,
    name: str,
    mask: int,
    xyz: tuple[float, float, float],
    vel: tuple[float, float, float],
    yaw: float,
    yaw_rate: float,
) -> CommandResult:
    for v in (*xyz, *vel, yaw_rate):
        if not math.isfinite(v):
            return refused(name, str(sysid), f"setpoint values must be finite, got {v}")
    t = track_of(session, sysid)
    if t is None:
        return refused(name, str(sysid), "no such Cobot heard yet")

    def build(codec: Any, _now: float) -> Any:
        return codec.set_position_target_local_ned_encode(
            session.time_boot_ms,
            sysid,
            AUTOPILOT,
            mavlink.MAV_FRAME_LOCAL_NED,
            mask,
            *xyz,
            *vel,
            0.0,
            0.0,
            0.0,
            yaw,
            yaw_rate,
        )

    key = f"offboard:{sysid}"
    streaming = key in session.streams()
    session.start_stream(key, OFFBOARD_RATE_HZ, build)
    if not streaming:
        time.sleep(PRESTREAM_S)  # PX4 needs the setpoint stream before it accepts OFFBOARD
    # Always ask for OFFBOARD, also when the last HEARTBEAT said so: that view is up to 1 s old (the
    # companion may have switched the Cobot to Hold since), and PX4 acks a switch to the current
    # mode as ACCEPTED.
    res = session.command_long(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_DO_SET_MODE,
        (float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(px4_modes.MAIN_OFFBOARD), 0.0),
        name=name,
    )
    if not res.accepted:
        session.stop_stream(key)
    return res


@register(
    "goto",
    "fly to a point (world NED about the Home-base, m; down < 0 is up) and hold there",
    True,
    Param("north_m", float),
    Param("east_m", float),
    Param("down_m", float),
    Param("yaw_deg", float, NAN),
    Param("speed_m_s", float, -1.0),
)
def goto(
    session: GcsSession,
    sysid: int,
    north_m: float,
    east_m: float,
    down_m: float,
    yaw_deg: float,
    speed_m_s: float = -1.0,
) -> CommandResult:
    """MAV_CMD_DO_REPOSITION as QGroundControl's "go to": PX4 flies it in Hold (AUTO.LOITER) on
    vehicle time, so nothing has to stream from the GCS. COMMAND_INT in MAV_FRAME_GLOBAL: x, y =
    lat/lon (1e-7 deg) of the world NED point through the world origin (the Home-base datum), z =
    AMSL altitude; param1 = ``speed_m_s`` (ground speed; -1, the default: the cruise speed),
    param2 = MAV_DO_REPOSITION_FLAGS_CHANGE_MODE (switch to Hold: sent every time, whatever the
    last HEARTBEAT said), param4 = yaw (rad, as PX4 reads it; NaN keeps the heading)."""
    for v in (north_m, east_m, down_m):
        if not math.isfinite(v):
            return refused("goto", str(sysid), f"position must be finite, got {v}")
    if not (speed_m_s == -1.0 or (math.isfinite(speed_m_s) and speed_m_s > 0.0)):
        return refused("goto", str(sysid), f"speed must be > 0 m/s (or -1: cruise), got {speed_m_s}")
    if track_of(session, sysid) is None:
        return refused("goto", str(sysid), "no such Cobot heard yet")
    origin = session.fleet.origin
    if origin is None:
        return refused("goto", str(sysid), NO_ORIGIN)
    lat, lon, alt = origin.to_geo(north_m, east_m, down_m)
    session.stop_stream(f"offboard:{sysid}")  # a `velocity` stream would otherwise keep OFFBOARD
    yaw = NAN if math.isnan(yaw_deg) else math.radians(yaw_deg)
    return session.command_int(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_DO_REPOSITION,
        mavlink.MAV_FRAME_GLOBAL,
        (float(speed_m_s), float(mavlink.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE), 0.0, yaw),
        round(lat * 1e7),
        round(lon * 1e7),
        alt,
        name="goto",
    )


@register(
    "orbit",
    "circle a centre (world N/E about the Home-base, m, or lat/lon; none: start on the circle)",
    True,
    Param("radius_m", float, help="> 0 clockwise seen from above, < 0 counter-clockwise"),
    Param("velocity_m_s", float, NAN, "tangential speed; NaN: the vehicle's (1 m/s at first)"),
    Param("north_m", float, NAN),
    Param("east_m", float, NAN),
    Param("down_m", float, NAN, "altitude (world NED, < 0 is up); NaN: the current one"),
    Param("yaw_behaviour", int, 0, "ORBIT_YAW_BEHAVIOUR: 0 front to the centre .. 3 tangent"),
    Param("lat_deg", float, NAN),
    Param("lon_deg", float, NAN),
)
def orbit(
    session: GcsSession,
    sysid: int,
    radius_m: float,
    velocity_m_s: float,
    north_m: float,
    east_m: float,
    down_m: float,
    yaw_behaviour: int,
    lat_deg: float,
    lon_deg: float,
) -> CommandResult:
    """MAV_CMD_DO_ORBIT as QGroundControl's "orbit": COMMAND_INT in MAV_FRAME_GLOBAL, param1 the
    radius (its sign the direction), param2 the speed (NaN: the vehicle keeps its own), param3
    the yaw behaviour, x/y the centre's lat/lon (1e-7 deg; INT32_MAX: none, the vehicle puts the
    centre one radius south of itself so it starts on the circle), z the altitude AMSL (NaN: the
    current one). PX4 flies it in POSCTL.ORBIT on vehicle time; the local limits (``limits.py``) check the
    circle like a ``goto`` target before anything is sent."""
    centre = orbit_centre(session, sysid, north_m, east_m, lat_deg, lon_deg, down_m, radius_m)
    if isinstance(centre, CommandResult):
        return centre
    lat, lon, alt = centre
    session.stop_stream(f"offboard:{sysid}")
    return session.command_int(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_DO_ORBIT,
        mavlink.MAV_FRAME_GLOBAL,
        (radius_m, velocity_m_s, float(yaw_behaviour), NAN),
        INT32_MAX if math.isnan(lat) else round(lat * 1e7),
        INT32_MAX if math.isnan(lon) else round(lon * 1e7),
        alt,
        name="orbit",
    )


def orbit_centre(
    session: GcsSession,
    sysid: int,
    north_m: float,
    east_m: float,
    lat_deg: float,
    lon_deg: float,
    down_m: float,
    radius_m: float,
) -> tuple[float, float, float] | CommandResult:
    """(lat, lon, AMSL altitude) of an orbit's centre (NaN: not given), or the refusal."""
    if not math.isfinite(radius_m) or radius_m == 0.0:
        return refused("orbit", str(sysid), f"radius_m must be finite and not 0, got {radius_m:g}")
    ne, ll = (north_m, east_m), (lat_deg, lon_deg)
    for pair, names in ((ne, "north_m and east_m"), (ll, "lat_deg and lon_deg")):
        if sum(math.isnan(v) for v in pair) == 1 or any(math.isinf(v) for v in pair):
            return refused("orbit", str(sysid), f"{names} go together, both finite, got {pair}")
    if not math.isnan(north_m) and not math.isnan(lat_deg):
        return refused("orbit", str(sysid), "a centre as north_m/east_m or as lat_deg/lon_deg, not both")
    if math.isinf(down_m):
        return refused("orbit", str(sysid), f"down_m must be finite or NaN, got {down_m}")
    if not (math.isnan(lat_deg) or (-90.0 <= lat_deg <= 90.0 and -180.0 <= lon_deg <= 180.0)):
        return refused("orbit", str(sysid), f"lat_deg/lon_deg out of range, got {ll}")
    origin = session.fleet.origin
    if origin is None and not (math.isnan(north_m) and math.isnan(down_m)):
        return refused("orbit", str(sysid), NO_ORIGIN)
    lat, lon, alt = lat_deg, lon_deg, NAN
    if origin is not None:
        down = 0.0 if math.isnan(down_m) else down_m
        if not math.isnan(north_m):
            lat, lon, _ = origin.to_geo(north_m, east_m, down)
        if not math.isnan(down_m):
            alt = origin.to_geo(0.0, 0.0, down_m)[2]
    return lat, lon, alt


@register(
    "velocity",
    "fly at a velocity (NED, m/s) and yaw rate (deg/s)",
    True,
    Param("vn_m_s", float),
    Param("ve_m_s", float),
    Param("vd_m_s", float),
    Param("yaw_rate_deg_s", float, 0.0),
)
def velocity(
    session: GcsSession, sysid: int, vn_m_s: float, ve_m_s: float, vd_m_s: float, yaw_rate_deg_s: float
) -> CommandResult:
    return _offboard(
        session,
        sysid,
        "velocity",
        MASK_VELOCITY,
        (0.0, 0.0, 0.0),
        (vn_m_s, ve_m_s, vd_m_s),
        0.0,
        math.radians(yaw_rate_deg_s),
    )


def set_mode(session: GcsSession, sysid: int, name: str, main: int, sub: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_DO_SET_MODE,
        (float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(main), float(sub)),
        name=name,
    )


@register("hold", "stop and hold position (AUTO.LOITER)", True)
def hold(session: GcsSession, sysid: int) -> CommandResult:
    return set_mode(session, sysid, "hold", px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)


@register("mode", "set a PX4 mode by name (POSCTL, AUTO.LOITER, OFFBOARD, ...)", True, Param("name", str))
def mode(session: GcsSession, sysid: int, name: str) -> CommandResult:
    try:
        main, sub = px4_modes.parse_mode(name)
    except ValueError as exc:
        return refused("mode", str(sysid), str(exc))
    return set_mode(session, sysid, f"mode {name.upper()}", main, sub)


@register("land", "land here", True)
def land(session: GcsSession, sysid: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(
        sysid, AUTOPILOT, mavlink.MAV_CMD_NAV_LAND, (0.0, 0.0, 0.0, NAN, NAN, NAN, NAN), name="land"
    )


@register("return", "return to launch and land", True)
def return_to_launch(session: GcsSession, sysid: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(sysid, AUTOPILOT, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, (), name="return")


@register("pem", "engage (1) or release (0) a Cobot's PEMs", True, Param("engage", int))
def pem(session: GcsSession, sysid: int, engage: int) -> CommandResult:
    return session.command_long(sysid, AUTOPILOT, loader.CMD_PEM, (1.0 if engage else 0.0, 0.0), name="pem")


@register(
    "prepare",
    "turn a landed Cobot into docking pose (1) or back on its feet (0)",
    True,
    Param("pose", int, 1),
)
def prepare(session: GcsSession, sysid: int, pose: int) -> CommandResult:
    return session.command_long(
        sysid, AUTOPILOT, loader.CMD_DOCK_PREPARE, (1.0 if pose else 0.0,), name="prepare"
    )
