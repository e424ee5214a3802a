"""Commands to the docked pair, through the companion (see ``commands.py`` for the table)."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from gcs.fleet.names import CONFIG_BY_NAME
from gcs.session.session import CommandResult, GcsSession, refused
from gcs.session.streams import Refuser
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as mavlink

from .cobot_commands import hold
from .table import NO_COMPANION, Param, companion_of, register, unheard

ROLL_RATE_HZ = 10.0
# How the companion's refusals of a ROLL_SETPOINT begin (companion/control/roll_supervisor.py,
# companion/pair/gcs_requests.py), and how long (vehicle s) a new stream waits for one: the
# companion reports a stream's refusals at most once a second.
STREAM_REFUSALS = ("roll setpoint refused", "roll refused")
VERDICT_S = 1.1


def _set_configuration(
    session: GcsSession, name: str, config: str, base: int = 0, top: int = 0, imu: int = 0
) -> CommandResult:
    comp = companion_of(session)
    if comp is None:
        return refused(name, "companion", NO_COMPANION)
    return session.command_long(
        comp[0],
        comp[1],
        loader.CMD_SET_CONFIGURATION,
        (float(CONFIG_BY_NAME[config]), float(base), float(top), float(imu)),
        name=name,
    )


@register(
    "dock",
    "dock the top Cobot onto the landed base (companion)",
    False,
    Param("base", int, 0, "base sysid (0: keep)"),
    Param("top", int, 0, "top sysid (0: keep)"),
    Param("imu", int, 0, "IMU sysid (0: keep)"),
)
def dock(session: GcsSession, base: int, top: int, imu: int) -> CommandResult:
    with session.locked():  # the Cobots on the companion's links, as it reports them
        c = session.fleet.companion
        linked = sorted(s for s in (c.cobot_sysid if c is not None else ()) if s)
    for s in (base, top, imu):
        if s and linked and s not in linked:
            known = ", ".join(str(k) for k in linked)
            return refused("dock", "companion", f"no Cobot {s} on the companion's links ({known})")
    return _set_configuration(session, "dock", "DOCKED", base, top, imu)


@register("undock", "release the PEMs and lift the top Cobot off (companion)", False)
def undock(session: GcsSession) -> CommandResult:
    session.stop_stream("roll")
    return _set_configuration(session, "undock", "SINGLE_FLIGHT")


@register(
    "roll",
    "roll the docked pair: 'rate W' (rad/s about y_P) or 'distance D [R]'",
    False,
    Param("how", str),
    Param("value", float),
    Param("rate_rad_s", float, 1.0),
)
def roll(session: GcsSession, how: str, value: float, rate_rad_s: float) -> CommandResult:
    comp = companion_of(session)
    if comp is None:
        return refused("roll", "companion", NO_COMPANION)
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
    _roll_stream(session, comp, value, refused_by=(comp[0], STREAM_REFUSALS))
    res = _set_configuration(session, f"roll rate {value:g} rad/s", "ROLLING")
    if res.accepted:
        res = _stream_verdict(session, res)
        if not res.accepted:  # ROLLING was entered for a stream it refuses: back to DOCKED
            back = _set_configuration(session, "stop", "DOCKED")
            res = dataclasses.replace(res, reason=f"{res.reason}; asked DOCKED again: {back.result_name}")
    if not res.accepted:
        session.stop_stream("roll")
    return res


def _stream_verdict(session: GcsSession, res: CommandResult) -> CommandResult:
    """The companion acks the configuration but judges every setpoint of the stream on its own
    (a refusal is a STATUSTEXT, at most one a second). Wait that second of vehicle time for one:
    a refused stream is DENIED, with the companion's reason, and stopped (the session's watch
    stops it, also later, e.g. after a safety stop)."""
    session.wait_until(lambda _f: session.stream_refusal("roll") is not None, VERDICT_S, wall_timeout_s=5.0)
    why = session.stream_refusal("roll")
    if why is None:
        return res
    return CommandResult(
        res.name, res.target, False, mavlink.MAV_RESULT_DENIED, f"{why}; setpoint stream stopped",
        res.attempts, res.elapsed_s,
    )  # fmt: skip


def _roll_stream(
    session: GcsSession,
    comp: tuple[int, int],
    omega_y: float,
    duration_s: float = math.inf,
    refused_by: Refuser | None = None,
) -> None:
    def build(codec: Any, _now: float) -> Any:
        return codec.shapeshifter_roll_setpoint_encode(
            comp[0], comp[1], session.time_boot_ms, 0.0, omega_y, 0.0
        )

    session.start_stream("roll", ROLL_RATE_HZ, build, duration_s, refused_by)


@register("stop", "stop rolling (no sysid), or hold Cobot N ('stop N')", False, Param("sysid", int, 0))
def stop(session: GcsSession, sysid: int) -> CommandResult:
    if sysid:
        why = unheard(session, sysid)
        return refused("stop", f"{sysid}/1", why) if why is not None else hold(session, sysid)
    comp = companion_of(session)
    if comp is None:
        return refused("stop", "companion", NO_COMPANION)
    with session.locked():
        c = session.fleet.companion
        rolling = c is not None and c.configuration == CONFIG_BY_NAME["ROLLING"]
    if not rolling and "roll" not in session.streams():
        return refused("stop", "companion", "the pair is not rolling; to hold a Cobot: stop <sysid>")
    _roll_stream(session, comp, 0.0, duration_s=1.5)
    return _set_configuration(session, "stop", "DOCKED")
