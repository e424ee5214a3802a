"""The condition language of mission steps: a small, safe subset of Python expressions.

``until = "alt(1) > 4.5 and mode(1) == 'AUTO.LOITER'"``. Parsed with ``ast`` and checked when the
mission loads (unknown names, calls or syntax are errors naming the step); evaluated against the
fleet on every telemetry update. Allowed: numbers, strings, ``and``/``or``/``not``, comparisons,
``+ - * /``, unary minus, and the functions in ``FUNCTIONS`` (each documented there). Positions are
world NED about the Home-base; ``alt`` is up-positive; times are vehicle time.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from gcs.fleet.fleet import Fleet
from gcs.fleet.names import config_name


class ConditionError(ValueError):
    """A condition that cannot be parsed or uses something not allowed; the message says what."""


@dataclass(slots=True)
class Context:
    """What a condition sees: the fleet and the vehicle time its step started."""

    fleet: Fleet
    step_start_s: float


def _c(ctx: Context, sysid: Any) -> Any:
    return ctx.fleet.cobot(int(sysid))


def _dist(ctx: Context, sysid: Any, north: Any, east: Any, down: Any = None) -> float:
    p = _c(ctx, sysid).p_world_ned_m
    d2 = (p[0] - float(north)) ** 2 + (p[1] - float(east)) ** 2
    if down is not None:
        d2 += (p[2] - float(down)) ** 2
    return math.sqrt(d2)


def _mission_done(ctx: Context, sysid: Any) -> bool:
    """The last item of the mission the GCS knows Cobot s holds was reached (or MISSION_CURRENT
    says MISSION_STATE_COMPLETE)."""
    p = ctx.fleet.missions.get(int(sysid))
    n = len(p.plans.get(0, ()))
    return (n > 0 and p.last_reached == n - 1) or p.state == 5  # MISSION_STATE_COMPLETE


def _comp(ctx: Context) -> Any:
    comp = ctx.fleet.companion
    if comp is None:
        raise KeyError("no companion heard yet")
    return comp


FUNCTIONS: dict[str, tuple[Callable[..., Any], str]] = {
    "heard": (lambda ctx, s: int(s) in ctx.fleet.cobots, "heard(s): a message from Cobot s arrived"),
    "armed": (lambda ctx, s: _c(ctx, s).armed, "armed(s): HEARTBEAT says armed"),
    "disarmed": (lambda ctx, s: not _c(ctx, s).armed, "disarmed(s)"),
    "landed": (lambda ctx, s: _c(ctx, s).on_ground, "landed(s): EXTENDED_SYS_STATE on ground"),
    "in_air": (lambda ctx, s: _c(ctx, s).in_air, "in_air(s): in air, taking off or landing"),
    "mode": (lambda ctx, s: _c(ctx, s).mode, "mode(s): PX4 mode name, e.g. 'AUTO.LOITER'"),
    "alt": (lambda ctx, s: _c(ctx, s).altitude_m, "alt(s): m above the Home-base datum"),
    "speed": (lambda ctx, s: _c(ctx, s).speed_m_s, "speed(s): |v| in m/s"),
    "battery": (lambda ctx, s: _c(ctx, s).battery_remaining_pct, "battery(s): remaining %"),
    "energy": (lambda ctx, s: _c(ctx, s).energy_used_J, "energy(s): J used (power model)"),
    "dist": (_dist, "dist(s, n, e[, d]): m from a world NED point (horizontal without d)"),
    "north": (lambda ctx, s: _c(ctx, s).p_world_ned_m[0], "north(s): m"),
    "east": (lambda ctx, s: _c(ctx, s).p_world_ned_m[1], "east(s): m"),
    "docked": (lambda ctx, s: _c(ctx, s).dock.docked, "docked(s): DOCK_STATUS latched"),
    "config": (lambda ctx: config_name(_comp(ctx).configuration), "config(): 'SINGLE_FLIGHT', 'DOCKED', ..."),
    "rolled": (lambda ctx: _comp(ctx).rolled_distance_m, "rolled(): m rolled since docking (companion)"),
    "safety_stop": (lambda ctx: _comp(ctx).safety_stop, "safety_stop(): the companion holds zero torque"),
    "mission_seq": (
        lambda ctx, s: ctx.fleet.missions.get(int(s)).current_seq,
        "mission_seq(s): the mission item being flown (MISSION_CURRENT; -1 before one came)",
    ),
    "reached": (
        lambda ctx, s: ctx.fleet.missions.get(int(s)).last_reached,
        "reached(s): the last mission item reached (MISSION_ITEM_REACHED; -1: none)",
    ),
    "mission_done": (_mission_done, "mission_done(s): the mission's last item was reached"),
    "elapsed": (
        lambda ctx: ctx.fleet.t_vehicle_s - ctx.step_start_s,
        "elapsed(): vehicle s since the step began",
    ),
    "t": (lambda ctx: ctx.fleet.t_vehicle_s, "t(): vehicle time, s"),
    "abs": (lambda ctx, x: abs(x), "abs(x)"),
}

_BINOPS: dict[type, Callable[[Any, Any], Any]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}
_CMPOPS: dict[type, Callable[[Any, Any], Any]] = {
    ast.Eq: operator.eq,
    ast.NotEq: operator.ne,
    ast.Lt: operator.lt,
    ast.LtE: operator.le,
    ast.Gt: operator.gt,
    ast.GtE: operator.ge,
}
Evaluator = Callable[[Context], Any]


def _compile(node: ast.AST, text: str) -> Evaluator:
    if isinstance(node, ast.Expression):
        return _compile(node.body, text)
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float | str | bool):
        value = node.value
        return lambda ctx: value
    if isinstance(node, ast.Name) and node.id in ("True", "False"):
        flag = node.id == "True"
        return lambda ctx: flag
    if isinstance(node, ast.BoolOp):
        parts = [_compile(v, text) for v in node.values]
        if isinstance(node.op, ast.And):
            return lambda ctx: all(p(ctx) for p in parts)
        return lambda ctx: any(p(ctx) for p in parts)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.Not | ast.USub):
        inner = _compile(node.operand, text)
        if isinstance(node.op, ast.Not):
            return lambda ctx: not inner(ctx)
        return lambda ctx: -inner(ctx)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        fn = _BINOPS[type(node.op)]
        left, right = _compile(node.left, text), _compile(node.right, text)
        return lambda ctx: fn(left(ctx), right(ctx))
    if isinstance(node, ast.Compare) and all(type(o) in _CMPOPS for o in node.ops):
        first = _compile(node.left, text)
        rest = [
            (_CMPOPS[type(o)], _compile(c, text)) for o, c in zip(node.ops, node.comparators, strict=True)
        ]

        def compare(ctx: Context) -> bool:
            a = first(ctx)
            for op, ev in rest:
                b = ev(ctx)
                if not op(a, b):
                    return False
                a = b
            return True

        return compare
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        entry = FUNCTIONS.get(node.func.id)
        if entry is None:
            raise ConditionError(
                f"{text!r}: unknown function {node.func.id}(); known: {', '.join(sorted(FUNCTIONS))}"
            )
        fn2 = entry[0]
        args = [_compile(a, text) for a in node.args]
        return lambda ctx: fn2(ctx, *(a(ctx) for a in args))
    raise ConditionError(f"{text!r}: {type(node).__name__} is not allowed in a condition")


@dataclass(frozen=True, slots=True)
class Condition:
    """A checked condition; ``holds(ctx)`` is False while data it needs has not arrived."""

    text: str
    _eval: Evaluator

    def holds(self, ctx: Context) -> bool:
        try:
            return bool(self._eval(ctx))
        except (KeyError, TypeError, ZeroDivisionError):
            return False


def parse_condition(text: str) -> Condition:
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ConditionError(f"{text!r}: not an expression ({exc.msg})") from None
    return Condition(text, _compile(tree, text))
