"""Operator commands, one table for the console, mission files and the demo.

Each command follows PX4/MAVSDK conventions (COMMAND_LONG with retries, waiting for COMMAND_ACK):

========  =============================================================================================
arm       MAV_CMD_COMPONENT_ARM_DISARM 1                        (disarm: 0, ``force`` = 21196)
takeoff   MAV_CMD_NAV_TAKEOFF, param7 = home AMSL + ``alt_m`` (NaN: PX4's MIS_TAKEOFF_ALT)
goto      SET_POSITION_TARGET_LOCAL_NED position stream (20 Hz, world NED about the Home-base, turned
          into the vehicle's local frame), pre-streamed, then MAV_CMD_DO_SET_MODE OFFBOARD
velocity  the same with a velocity setpoint (NED, m/s) and a yaw rate
hold      stop the stream, MAV_CMD_DO_SET_MODE AUTO.LOITER      (``stop N`` is the same)
land      stop the stream, MAV_CMD_NAV_LAND
return    stop the stream, MAV_CMD_NAV_RETURN_TO_LAUNCH
mode      MAV_CMD_DO_SET_MODE with PX4's custom main/sub mode
dock      companion: MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION DOCKED (base, top, IMU sysids)
roll      ``rate W``: SHAPESHIFTER_ROLL_SETPOINT stream (10 Hz, y_P = W) after SET_CONFIGURATION
          ROLLING; ``distance D [R]``: MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE (companion stops at D)
stop      no target: stop rolling (zero-rate setpoints, SET_CONFIGURATION DOCKED); ``stop N``: hold N
undock    companion: SET_CONFIGURATION SINGLE_FLIGHT (the companion goes through UNDOCKING)
pem       MAV_CMD_SHAPESHIFTER_PEM (engage 1 / release 0) to one Cobot
prepare   MAV_CMD_SHAPESHIFTER_DOCK_PREPARE (1: docking pose, 0: on its feet) to one Cobot
========  =============================================================================================
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as mavlink

from . import px4_modes
from .names import CONFIG_BY_NAME
from .session import CommandResult, GcsSession, refused

if TYPE_CHECKING:
    from .tracks import CobotTrack

NAN = math.nan
AUTOPILOT = 1
OFFBOARD_RATE_HZ = 20.0
ROLL_RATE_HZ = 10.0
PRESTREAM_S = 0.3
FORCE_DISARM = 21196.0
# SET_POSITION_TARGET_LOCAL_NED type_mask bits: 1-4 pos, 8-32 vel, 64-256 acc, 1024 yaw, 2048 yaw rate.
MASK_POSITION = 8 | 16 | 32 | 64 | 128 | 256 | 2048
MASK_VELOCITY = 1 | 2 | 4 | 64 | 128 | 256 | 1024
MASK_YAW = 1024


class UsageError(ValueError):
    """Arguments that do not fit the command; the message includes its usage line."""


@dataclass(frozen=True, slots=True)
class Param:
    name: str
    kind: type
    default: Any = None  # None: required
    help: str = ""


@dataclass(frozen=True, slots=True)
class OperatorCommand:
    name: str
    summary: str
    targeted: bool  # first argument is a Cobot sysid (or "all")
    params: tuple[Param, ...]
    run: Callable[..., CommandResult]

    @property
    def usage(self) -> str:
        parts = [self.name] + (["<sysid|all>"] if self.targeted else [])
        parts += [f"<{p.name}>" if p.default is None else f"[{p.name}={p.default}]" for p in self.params]
        return " ".join(parts)


COMMANDS: dict[str, OperatorCommand] = {}


def _command(
    name: str, summary: str, targeted: bool, *params: Param
) -> Callable[[Callable[..., CommandResult]], Callable[..., CommandResult]]:
    def deco(fn: Callable[..., CommandResult]) -> Callable[..., CommandResult]:
        COMMANDS[name] = OperatorCommand(name, summary, targeted, params, fn)
        return fn

    return deco


# -- argument handling ------------------------------------------------------------------------


def _convert(cmd: OperatorCommand, p: Param, value: Any) -> Any:
    try:
        if p.kind is float:
            out = float(value)
            if math.isnan(out) and p.default is None:
                raise ValueError("NaN")
            return out
        if p.kind is int:
            return int(value)
        return str(value)
    except (TypeError, ValueError):
        raise UsageError(
            f"{cmd.name}: {p.name} must be {p.kind.__name__}, got {value!r}; usage: {cmd.usage}"
        ) from None


def bind(
    cmd: OperatorCommand, args: Sequence[Any], kwargs: Mapping[str, Any]
) -> tuple[list[int] | None, dict[str, Any]]:
    """(targets or None, parameter values) for ``cmd``; UsageError names what is wrong."""
    args = list(args)
    targets: list[int] | None = None
    if cmd.targeted:
        tgt = kwargs.get("target", args.pop(0) if args else None)
        if tgt is None:
            raise UsageError(f"{cmd.name}: which Cobot? usage: {cmd.usage}")
        if str(tgt).lower() == "all":
            targets = []
        else:
            try:
                targets = [int(tgt)]
            except ValueError:
                raise UsageError(f"{cmd.name}: target must be a sysid or 'all', got {tgt!r}") from None
    names = [p.name for p in cmd.params]
    unknown = set(kwargs) - set(names) - {"target"}
    if unknown:
        raise UsageError(f"{cmd.name}: unknown argument(s) {sorted(unknown)}; usage: {cmd.usage}")
    if len(args) > len(cmd.params):
        raise UsageError(f"{cmd.name}: too many arguments; usage: {cmd.usage}")
    values: dict[str, Any] = {}
    for i, p in enumerate(cmd.params):
        if i < len(args):
            values[p.name] = _convert(cmd, p, args[i])
        elif p.name in kwargs:
            values[p.name] = _convert(cmd, p, kwargs[p.name])
        elif p.default is None:
            raise UsageError(f"{cmd.name}: missing {p.name}; usage: {cmd.usage}")
        else:
            values[p.name] = p.default
    return targets, values


def execute(
    session: GcsSession, name: str, args: Sequence[Any] = (), kwargs: Mapping[str, Any] | None = None
) -> CommandResult:
    """Run operator command ``name``; unknown names and bad arguments are refused, not raised."""
    cmd = COMMANDS.get(name)
    if cmd is None:
        return refused(name, "-", f"unknown command; known: {', '.join(sorted(COMMANDS))}")
    try:
        targets, values = bind(cmd, args, kwargs or {})
    except UsageError as exc:
        return refused(name, "-", str(exc))
    if not cmd.targeted:
        return cmd.run(session, **values)
    if targets == []:
        with session.locked():
            targets = sorted(session.fleet.cobots)
        if not targets:
            return refused(name, "all", "no Cobot heard yet")
        parts = tuple(cmd.run(session, t, **values) for t in targets)
        return CommandResult(
            name,
            "all",
            all(p.accepted for p in parts),
            parts[-1].result,
            "; ".join(str(p) for p in parts if not p.accepted),
            parts=parts,
        )
    assert targets is not None
    return cmd.run(session, targets[0], **values)


def _track(session: GcsSession, sysid: int) -> CobotTrack | None:
    with session.locked():
        return session.fleet.cobots.get(sysid)


def _companion(session: GcsSession) -> tuple[int, int] | None:
    with session.locked():
        c = session.fleet.companion
        return (c.sysid, c.compid) if c is not None else None


_NO_COMPANION = (
    "no companion heard (HEARTBEAT MAV_TYPE_ONBOARD_CONTROLLER); is `shapeshifter companion` running?"
)


# -- Cobot commands ---------------------------------------------------------------------------


@_command("arm", "arm the motors", True)
def arm(session: GcsSession, sysid: int) -> CommandResult:
    return session.command_long(sysid, AUTOPILOT, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,), name="arm")


@_command("disarm", "disarm (force=1 also in the air)", True, Param("force", int, 0, "1: force"))
def disarm(session: GcsSession, sysid: int, force: int) -> CommandResult:
    return session.command_long(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
        (0.0, FORCE_DISARM if force else 0.0),
        name="disarm",
    )


@_command("takeoff", "take off (alt_m above home; NaN: MIS_TAKEOFF_ALT)", True, Param("alt_m", float, NAN))
def takeoff(session: GcsSession, sysid: int, alt_m: float) -> CommandResult:
    p7 = NAN
    if not math.isnan(alt_m):
        t = _track(session, sysid)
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
    t = _track(session, sysid)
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
    session.start_stream(key, OFFBOARD_RATE_HZ, build)
    if t.mode == "OFFBOARD":
        return CommandResult(
            name, str(sysid), True, mavlink.MAV_RESULT_ACCEPTED, "already in OFFBOARD: new setpoint"
        )
    time.sleep(PRESTREAM_S)  # PX4 needs the setpoint stream before it accepts OFFBOARD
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


@_command(
    "goto",
    "fly to a point (world NED about the Home-base, m; down < 0 is up)",
    True,
    Param("north_m", float),
    Param("east_m", float),
    Param("down_m", float),
    Param("yaw_deg", float, NAN),
)
def goto(
    session: GcsSession, sysid: int, north_m: float, east_m: float, down_m: float, yaw_deg: float
) -> CommandResult:
    t = _track(session, sysid)
    o = t.offset_ned_m if t is not None else (0.0, 0.0, 0.0)
    local = (north_m - o[0], east_m - o[1], down_m - o[2])
    mask = MASK_POSITION | (MASK_YAW if math.isnan(yaw_deg) else 0)
    yaw = 0.0 if math.isnan(yaw_deg) else math.radians(yaw_deg)
    return _offboard(session, sysid, "goto", mask, local, (0.0, 0.0, 0.0), yaw, 0.0)


@_command(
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


def _set_mode(session: GcsSession, sysid: int, name: str, main: int, sub: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(
        sysid,
        AUTOPILOT,
        mavlink.MAV_CMD_DO_SET_MODE,
        (float(mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(main), float(sub)),
        name=name,
    )


@_command("hold", "stop and hold position (AUTO.LOITER)", True)
def hold(session: GcsSession, sysid: int) -> CommandResult:
    return _set_mode(session, sysid, "hold", px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)


@_command("mode", "set a PX4 mode by name (POSCTL, AUTO.LOITER, OFFBOARD, ...)", True, Param("name", str))
def mode(session: GcsSession, sysid: int, name: str) -> CommandResult:
    try:
        main, sub = px4_modes.parse_mode(name)
    except ValueError as exc:
        return refused("mode", str(sysid), str(exc))
    return _set_mode(session, sysid, f"mode {name.upper()}", main, sub)


@_command("land", "land here", True)
def land(session: GcsSession, sysid: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(
        sysid, AUTOPILOT, mavlink.MAV_CMD_NAV_LAND, (0.0, 0.0, 0.0, NAN, NAN, NAN, NAN), name="land"
    )


@_command("return", "return to launch and land", True)
def return_to_launch(session: GcsSession, sysid: int) -> CommandResult:
    session.stop_stream(f"offboard:{sysid}")
    return session.command_long(sysid, AUTOPILOT, mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, (), name="return")


@_command("pem", "engage (1) or release (0) a Cobot's PEMs", True, Param("engage", int))
def pem(session: GcsSession, sysid: int, engage: int) -> CommandResult:
    return session.command_long(sysid, AUTOPILOT, loader.CMD_PEM, (1.0 if engage else 0.0, 0.0), name="pem")


@_command(
    "prepare",
    "turn a landed Cobot into docking pose (1) or back on its feet (0)",
    True,
    Param("pose", int, 1),
)
def prepare(session: GcsSession, sysid: int, pose: int) -> CommandResult:
    return session.command_long(
        sysid, AUTOPILOT, loader.CMD_DOCK_PREPARE, (1.0 if pose else 0.0,), name="prepare"
    )


# -- pair commands (the companion) ------------------------------------------------------------


def _set_configuration(
    session: GcsSession, name: str, config: str, base: int = 0, top: int = 0, imu: int = 0
) -> CommandResult:
    comp = _companion(session)
    if comp is None:
        return refused(name, "companion", _NO_COMPANION)
    return session.command_long(
        comp[0],
        comp[1],
        loader.CMD_SET_CONFIGURATION,
        (float(CONFIG_BY_NAME[config]), float(base), float(top), float(imu)),
        name=name,
    )


@_command(
    "dock",
    "dock the top Cobot onto the landed base (companion)",
    False,
    Param("base", int, 0, "base sysid (0: keep)"),
    Param("top", int, 0, "top sysid (0: keep)"),
    Param("imu", int, 0, "IMU sysid (0: keep)"),
)
def dock(session: GcsSession, base: int, top: int, imu: int) -> CommandResult:
    return _set_configuration(session, "dock", "DOCKED", base, top, imu)


@_command("undock", "release the PEMs and lift the top Cobot off (companion)", False)
def undock(session: GcsSession) -> CommandResult:
    session.stop_stream("roll")
    return _set_configuration(session, "undock", "SINGLE_FLIGHT")


@_command(
    "roll",
    "roll the docked pair: 'rate W' (rad/s about y_P) or 'distance D [R]'",
    False,
    Param("how", str),
    Param("value", float),
    Param("rate_rad_s", float, 1.0),
)
def roll(session: GcsSession, how: str, value: float, rate_rad_s: float) -> CommandResult:
    comp = _companion(session)
    if comp is None:
        return refused("roll", "companion", _NO_COMPANION)
    if not math.isfinite(value) or not math.isfinite(rate_rad_s):
        return refused("roll", "companion", "rate and distance must be finite")
    how = how.lower()
    if how == "distance":
        session.stop_stream("roll")
        return session.command_long(
            comp[0],
            comp[1],
            loader.CMD_ROLL_DISTANCE,
            (value, abs(rate_rad_s)),
            name=f"roll distance {value:g} m",
        )
    if how != "rate":
        return refused("roll", "companion", f"roll how? 'rate' or 'distance', got {how!r}")
    _roll_stream(session, comp, value)
    res = _set_configuration(session, f"roll rate {value:g} rad/s", "ROLLING")
    if not res.accepted:
        session.stop_stream("roll")
    return res


def _roll_stream(
    session: GcsSession, comp: tuple[int, int], omega_y: float, duration_s: float = math.inf
) -> None:
    def build(codec: Any, _now: float) -> Any:
        return codec.shapeshifter_roll_setpoint_encode(
            comp[0], comp[1], session.time_boot_ms, 0.0, omega_y, 0.0
        )

    session.start_stream("roll", ROLL_RATE_HZ, build, duration_s)


@_command("stop", "stop rolling (no sysid), or hold Cobot N ('stop N')", False, Param("sysid", int, 0))
def stop(session: GcsSession, sysid: int) -> CommandResult:
    if sysid:
        return hold(session, sysid)
    comp = _companion(session)
    if comp is None:
        return refused("stop", "companion", _NO_COMPANION)
    with session.locked():
        c = session.fleet.companion
        rolling = c is not None and c.configuration == CONFIG_BY_NAME["ROLLING"]
    if not rolling and "roll" not in session.streams():
        return refused("stop", "companion", "the pair is not rolling; to hold a Cobot: stop <sysid>")
    _roll_stream(session, comp, 0.0, duration_s=1.5)
    return _set_configuration(session, "stop", "DOCKED")
