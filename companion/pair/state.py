"""The pair's configuration state machine (pure): which transitions exist and their guards.

::

    SINGLE_FLIGHT --request--> DOCKING --dock confirmed--> DOCKED --request--> ROLLING
         ^                        |  (abort request / failure)      ^            |
         |                        v                                 +--stop------+
         +------------------- SINGLE_FLIGHT                         |
         +--undock done-- UNDOCKING <--request-- DOCKED ------------+

A request names the configuration the operator wants (MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION
param1); :func:`request_transition` returns the configuration to enter now (DOCKED asked while
single means "dock", so DOCKING is entered; SINGLE_FLIGHT asked while docked means UNDOCKING) or a
:class:`Refusal` with the reason a person can act on. Back to flight only from DOCKED, through
UNDOCKING. Guards: both links healthy, docking confirmed by both Cobots' SHAPESHIFTER_DOCK_STATUS,
speeds below a bound, batteries above a reserve (unknown values refuse: the companion does not
guess).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from mavlink_dialect.generated import shapeshifter as d


class PairConfig(IntEnum):
    """The dialect's SHAPESHIFTER_CONFIG, as an enum the state machine can name."""

    SINGLE_FLIGHT = d.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT
    DOCKING = d.SHAPESHIFTER_CONFIG_DOCKING
    DOCKED = d.SHAPESHIFTER_CONFIG_DOCKED
    ROLLING = d.SHAPESHIFTER_CONFIG_ROLLING
    UNDOCKING = d.SHAPESHIFTER_CONFIG_UNDOCKING


@dataclass(frozen=True, slots=True)
class CobotFacts:
    """What the guards know about one Cobot (None: not reported yet)."""

    sysid: int
    link_ok: bool
    armed: bool
    landed: bool | None  # EXTENDED_SYS_STATE ON_GROUND (or the heartbeat's standby state)
    speed_m_s: float | None  # |v| from LOCAL_POSITION_NED
    battery_pct: float | None
    docked: bool  # SHAPESHIFTER_DOCK_STATUS.docked
    dock_pose: bool  # SHAPESHIFTER_DOCK_STATUS.dock_pose


@dataclass(frozen=True, slots=True)
class PairFacts:
    cobots: tuple[CobotFacts, ...]
    base: int  # index of the base Cobot (lands, is docked onto)
    top: int  # index of the top Cobot (flies onto the base)
    roll_rate_rad_s: float | None = None  # |omega| of the pair from the leading IMU


@dataclass(frozen=True, slots=True)
class Guards:
    max_speed_m_s: float = 0.15  # to start docking (base) or undocking (pair at rest)
    max_rate_rad_s: float = 0.2  # pair at rest before undocking
    battery_reserve_pct: float = 20.0


@dataclass(frozen=True, slots=True)
class Refusal:
    """A refused transition. ``temporary``: retry may succeed (MAV_RESULT_TEMPORARILY_REJECTED)."""

    reason: str
    temporary: bool


def _links(facts: PairFacts, verb: str) -> Refusal | None:
    for c in facts.cobots:
        if not c.link_ok:
            return Refusal(f"{verb} refused: link to Cobot {c.sysid} is not healthy", True)
    return None


def _battery(facts: PairFacts, verb: str, guards: Guards, which: tuple[int, ...]) -> Refusal | None:
    for i in which:
        c = facts.cobots[i]
        if c.battery_pct is None:
            return Refusal(f"{verb} refused: battery of Cobot {c.sysid} not reported yet", True)
        if c.battery_pct < guards.battery_reserve_pct:
            return Refusal(
                f"{verb} refused: Cobot {c.sysid} battery {c.battery_pct:.0f}% is below the "
                f"{guards.battery_reserve_pct:.0f}% reserve",
                False,
            )
    return None


def _speed(facts: PairFacts, verb: str, guards: Guards, which: tuple[int, ...]) -> Refusal | None:
    for i in which:
        c = facts.cobots[i]
        if c.speed_m_s is None:
            return Refusal(f"{verb} refused: speed of Cobot {c.sysid} not reported yet", True)
        if c.speed_m_s > guards.max_speed_m_s:
            return Refusal(
                f"{verb} refused: Cobot {c.sysid} moving at {c.speed_m_s:.2f} m/s "
                f"(limit {guards.max_speed_m_s:.2f}), stop first",
                True,
            )
    return None


def _dock_guards(facts: PairFacts, guards: Guards) -> Refusal | None:
    if facts.base == facts.top:
        return Refusal("dock refused: base and top must be different Cobots", False)
    base, top = facts.cobots[facts.base], facts.cobots[facts.top]
    r = _links(facts, "dock") or _battery(facts, "dock", guards, (facts.base, facts.top))
    if r:
        return r
    if base.landed is not True or base.armed:
        return Refusal(
            f"dock refused: base Cobot {base.sysid} must be landed and disarmed, land it first", True
        )
    if top.landed is not False or not top.armed:
        return Refusal(f"dock refused: top Cobot {top.sysid} must be flying (armed, in the air)", True)
    return _speed(facts, "dock", guards, (facts.base,))


def _roll_guards(facts: PairFacts, guards: Guards) -> Refusal | None:
    r = _links(facts, "roll")
    if r:
        return r
    for c in facts.cobots:
        if not c.docked:
            return Refusal(f"roll refused: Cobot {c.sysid} does not report docked (PEMs not latched)", True)
    return _battery(facts, "roll", guards, tuple(range(len(facts.cobots))))


def _undock_guards(facts: PairFacts, guards: Guards) -> Refusal | None:
    r = _links(facts, "undock") or _battery(facts, "undock", guards, tuple(range(len(facts.cobots))))
    if r:
        return r
    if facts.roll_rate_rad_s is not None and facts.roll_rate_rad_s > guards.max_rate_rad_s:
        return Refusal(
            f"undock refused: pair turning at {facts.roll_rate_rad_s:.2f} rad/s, stop rolling first", True
        )
    return _speed(facts, "undock", guards, tuple(range(len(facts.cobots))))


def _verb(wanted: PairConfig) -> str:
    """The operator's word for asking ``wanted`` (as a GCS names the request: dock, roll, undock)."""
    if wanted == PairConfig.ROLLING:
        return "roll"
    return "undock" if wanted in (PairConfig.UNDOCKING, PairConfig.SINGLE_FLIGHT) else "dock"


def request_transition(
    current: PairConfig, wanted: PairConfig, facts: PairFacts, guards: Guards
) -> PairConfig | Refusal:
    """The configuration to enter for an operator's request, or why not."""
    C = PairConfig
    if wanted == current:
        return current
    if current == C.SINGLE_FLIGHT:
        if wanted in (C.DOCKING, C.DOCKED):
            return _dock_guards(facts, guards) or C.DOCKING
        return Refusal(f"{_verb(wanted)} refused: the pair is not docked, dock it first", False)
    if current == C.DOCKING:
        if wanted == C.SINGLE_FLIGHT:
            return C.SINGLE_FLIGHT  # abort: always allowed
        return Refusal(f"{_verb(wanted)} refused: docking in progress (wait, or undock to abort it)", True)
    if current == C.DOCKED:
        if wanted == C.ROLLING:
            return _roll_guards(facts, guards) or C.ROLLING
        if wanted in (C.UNDOCKING, C.SINGLE_FLIGHT):
            return _undock_guards(facts, guards) or C.UNDOCKING
        return Refusal("dock refused: already docked", False)
    if current == C.ROLLING:
        if wanted == C.DOCKED:
            return C.DOCKED  # stop: always allowed
        return Refusal(f"{_verb(wanted)} refused: the pair is rolling, stop it first", True)
    # UNDOCKING
    if wanted == C.SINGLE_FLIGHT:
        return C.UNDOCKING
    return Refusal(f"{_verb(wanted)} refused: undocking in progress, wait for it", True)


def roll_facts_ok(facts: PairFacts) -> Refusal | None:
    """While rolling: a link that is not healthy is a fault (the safety stop's trigger)."""
    return _links(facts, "roll")
