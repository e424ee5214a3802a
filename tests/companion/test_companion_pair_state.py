"""The pair's state machine: transitions, guards, refusals with reasons."""

from __future__ import annotations

import dataclasses

import pytest

from companion.pair.state import CobotFacts, Guards, PairConfig, PairFacts, Refusal, request_transition

C = PairConfig
G = Guards(max_speed_m_s=0.15, max_rate_rad_s=0.2, battery_reserve_pct=20.0)


def cobot(sysid: int, **kw: object) -> CobotFacts:
    base = CobotFacts(
        sysid=sysid,
        link_ok=True,
        armed=False,
        landed=True,
        speed_m_s=0.0,
        battery_pct=80.0,
        docked=False,
        dock_pose=False,
    )
    return dataclasses.replace(base, **kw)  # type: ignore[arg-type]


def facts(top: CobotFacts, base: CobotFacts, rate: float | None = 0.0) -> PairFacts:
    return PairFacts((top, base), base=1, top=0, roll_rate_rad_s=rate)


FLYING_TOP = cobot(1, armed=True, landed=False, speed_m_s=0.05)
LANDED_BASE = cobot(2)
DOCKED = facts(cobot(1, armed=True, docked=True), cobot(2, docked=True, dock_pose=True))


def test_dock_from_single_flight() -> None:
    assert request_transition(C.SINGLE_FLIGHT, C.DOCKED, facts(FLYING_TOP, LANDED_BASE), G) == C.DOCKING
    assert request_transition(C.SINGLE_FLIGHT, C.DOCKING, facts(FLYING_TOP, LANDED_BASE), G) == C.DOCKING


@pytest.mark.parametrize(
    ("top", "base", "words", "temporary"),
    [
        (FLYING_TOP, dataclasses.replace(LANDED_BASE, link_ok=False), "link to Cobot 2", True),
        (
            FLYING_TOP,
            dataclasses.replace(LANDED_BASE, landed=False, armed=True),
            "base Cobot 2 must be landed",
            True,
        ),
        (FLYING_TOP, dataclasses.replace(LANDED_BASE, armed=True), "disarmed", True),
        (dataclasses.replace(FLYING_TOP, landed=True), LANDED_BASE, "top Cobot 1 must be flying", True),
        (
            FLYING_TOP,
            dataclasses.replace(LANDED_BASE, battery_pct=12.0),
            "12% is below the 20% reserve",
            False,
        ),
        (
            FLYING_TOP,
            dataclasses.replace(LANDED_BASE, battery_pct=None),
            "battery of Cobot 2 not reported",
            True,
        ),
        (FLYING_TOP, dataclasses.replace(LANDED_BASE, speed_m_s=0.5), "moving at 0.50 m/s", True),
    ],
)
def test_dock_guards(top: CobotFacts, base: CobotFacts, words: str, temporary: bool) -> None:
    r = request_transition(C.SINGLE_FLIGHT, C.DOCKED, facts(top, base), G)
    assert isinstance(r, Refusal)
    assert words in r.reason
    assert r.reason.startswith("dock refused")
    assert r.temporary is temporary


def test_same_cobot_cannot_be_base_and_top() -> None:
    f = PairFacts((FLYING_TOP, LANDED_BASE), base=0, top=0)
    r = request_transition(C.SINGLE_FLIGHT, C.DOCKED, f, G)
    assert isinstance(r, Refusal)
    assert "different" in r.reason


def test_roll_needs_docked_confirmed_by_both() -> None:
    assert request_transition(C.DOCKED, C.ROLLING, DOCKED, G) == C.ROLLING
    half = facts(cobot(1, armed=True, docked=True), cobot(2, docked=False))
    r = request_transition(C.DOCKED, C.ROLLING, half, G)
    assert isinstance(r, Refusal)
    assert "Cobot 2 does not report docked" in r.reason
    r = request_transition(C.SINGLE_FLIGHT, C.ROLLING, DOCKED, G)
    assert isinstance(r, Refusal)
    assert "not docked" in r.reason
    assert not r.temporary


def test_back_to_flight_only_from_docked_through_undocking() -> None:
    r = request_transition(C.ROLLING, C.SINGLE_FLIGHT, DOCKED, G)
    assert isinstance(r, Refusal)
    assert r.reason == "undock refused: the pair is rolling, stop it first"  # the operator's words
    r = request_transition(C.ROLLING, C.UNDOCKING, DOCKED, G)
    assert isinstance(r, Refusal)
    assert request_transition(C.ROLLING, C.DOCKED, DOCKED, G) == C.DOCKED
    assert request_transition(C.DOCKED, C.SINGLE_FLIGHT, DOCKED, G) == C.UNDOCKING
    assert request_transition(C.DOCKED, C.UNDOCKING, DOCKED, G) == C.UNDOCKING
    assert request_transition(C.UNDOCKING, C.SINGLE_FLIGHT, DOCKED, G) == C.UNDOCKING


def test_undock_guards_rest_and_battery() -> None:
    turning = dataclasses.replace(DOCKED, roll_rate_rad_s=0.9)
    r = request_transition(C.DOCKED, C.UNDOCKING, turning, G)
    assert isinstance(r, Refusal)
    assert "turning at 0.90 rad/s" in r.reason
    low = facts(cobot(1, armed=True, docked=True, battery_pct=5.0), cobot(2, docked=True))
    r = request_transition(C.DOCKED, C.UNDOCKING, low, G)
    assert isinstance(r, Refusal)
    assert "Cobot 1 battery 5%" in r.reason


def test_docking_can_be_aborted_but_not_redirected() -> None:
    assert request_transition(C.DOCKING, C.SINGLE_FLIGHT, DOCKED, G) == C.SINGLE_FLIGHT
    r = request_transition(C.DOCKING, C.ROLLING, DOCKED, G)
    assert isinstance(r, Refusal)
    assert "docking in progress" in r.reason
    r = request_transition(C.DOCKED, C.DOCKING, DOCKED, G)
    assert isinstance(r, Refusal)
    assert "already docked" in r.reason


def test_every_pair_of_states_has_an_answer() -> None:
    for cur in C:
        for want in C:
            r = request_transition(cur, want, DOCKED, G)
            assert isinstance(r, (PairConfig, Refusal))
            if isinstance(r, Refusal):
                assert r.reason
