"""The operator command table: what a command is (name, summary, parameters), how arguments bind
(positional or by name, converted and checked), and ``execute``. The commands themselves are in
``cobot_commands.py`` and ``pair_commands.py``; ``commands.py`` assembles them (see its table).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from gcs.session.session import CommandResult, GcsSession, refused
from mavlink_dialect.generated import shapeshifter as mavlink

from .limits import FORCE, check

if TYPE_CHECKING:
    from gcs.fleet.tracks import CobotTrack

NAN = math.nan
AUTOPILOT = mavlink.MAV_COMP_ID_AUTOPILOT1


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


def register(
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
    except (TypeError, ValueError, OverflowError):  # int(inf): OverflowError
        raise UsageError(
            f"{cmd.name}: {p.name} must be {p.kind.__name__}, got {value!r}; usage: {cmd.usage}"
        ) from None


def _is_force(value: Any) -> bool:
    return isinstance(value, str) and value.strip().lower() == FORCE


def wants_force(cmd: OperatorCommand, args: Sequence[Any], kwargs: Mapping[str, Any]) -> bool:
    """``force`` among the arguments (a bare word, or ``force=1``): send beyond the local limits
    (``limits.py``). A command with a parameter of that name (``disarm``) keeps it as its own."""
    if any(p.name == FORCE for p in cmd.params):
        return False
    flag = kwargs.get(FORCE)
    return any(_is_force(a) for a in args) or str(flag).lower() in ("1", "true", "yes")


def bind(
    cmd: OperatorCommand, args: Sequence[Any], kwargs: Mapping[str, Any]
) -> tuple[list[int] | None, dict[str, Any]]:
    """(targets or None, parameter values) for ``cmd``; UsageError names what is wrong. The
    ``force`` word (``wants_force``) is not a parameter: it is left out here."""
    if not any(p.name == FORCE for p in cmd.params):
        args = [a for a in args if not _is_force(a)]
        kwargs = {k: v for k, v in kwargs.items() if k != FORCE}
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
            except (TypeError, ValueError, OverflowError):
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
    kwargs = kwargs or {}
    try:
        targets, values = bind(cmd, args, kwargs)
    except UsageError as exc:
        return refused(name, "-", str(exc))
    force = wants_force(cmd, args, kwargs)
    if not cmd.targeted:
        return _run_within_limits(session, cmd, None, values, force)
    if targets == []:
        with session.locked():
            targets = sorted(session.fleet.cobots)
        if not targets:
            return refused(name, "all", "no Cobot heard yet")
        parts = tuple(_run_within_limits(session, cmd, t, values, force) for t in targets)
        return CommandResult(
            name,
            "all",
            all(p.accepted for p in parts),
            parts[-1].result,
            "; ".join(str(p) for p in parts if not p.accepted),
            parts=parts,
        )
    assert targets is not None
    why = unheard(session, targets[0])
    if why is not None:  # nothing would answer: refuse now instead of 4 sends and NO_ACK
        return refused(name, f"{targets[0]}/1", why)
    return _run_within_limits(session, cmd, targets[0], values, force)


def unheard(session: GcsSession, *sysids: int) -> str | None:
    """Why a command naming these Cobots cannot be answered (one was never heard), or None."""
    with session.locked():
        known = sorted(session.fleet.cobots)
    for s in sysids:
        if s not in known:
            heard = ", ".join(str(k) for k in known) or "none yet"
            return f"no Cobot {s} heard (heard: {heard})"
    return None


def _run_within_limits(
    session: GcsSession, cmd: OperatorCommand, target: int | None, values: Mapping[str, Any], force: bool
) -> CommandResult:
    """Run the command, or refuse it locally when it is beyond a limit (``limits.py``) and not forced."""
    if not force:
        with session.locked():
            why = check(session.limits, session.fleet, cmd.name, target, values)
        if why is not None:
            who = "companion" if target is None else f"{target}/1"
            return refused(cmd.name, who, f"{why}; add 'force' to send it anyway")
    if target is None:
        return cmd.run(session, **values)
    return cmd.run(session, target, **values)


def track_of(session: GcsSession, sysid: int) -> CobotTrack | None:
    with session.locked():
        return session.fleet.cobots.get(sysid)


def companion_of(session: GcsSession) -> tuple[int, int] | None:
    with session.locked():
        c = session.fleet.companion
        return (c.sysid, c.compid) if c is not None else None


NO_COMPANION = (
    "no companion heard (HEARTBEAT MAV_TYPE_ONBOARD_CONTROLLER); is `shapeshifter companion` running?"
)
