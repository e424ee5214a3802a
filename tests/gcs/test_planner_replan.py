"""Replanning on the learnt C_rr (gcs/planner/replan.py) and the console's ``route`` command.

A pair rolls north over flat ground the operator assumed firm (C_rr 0.02) and finds sand (0.3)
from 100 m on: the first estimate there replans the rest of the leg (flying over what it found),
estimates that agree with the new ground do not, and the ``route`` command plans from the leading
Cobot's position, then raises a MISSION event when the learnt ground contradicts it.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.fleet.events import Event, Kind
from gcs.fleet.ground_map import GroundPoint
from gcs.link.decode import FrameDecoder
from gcs.operator.commands import execute
from gcs.planner.replan import (
    RouteGoal,
    RouteWatch,
    disagreement,
    mode_runs,
    overlay,
    roll_command,
    rolling_direction_ne,
)
from gcs.session.session import LOCAL, NO_ACK, GcsSession
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from sitl_models.api import build_model, uniform_field

CFG = load_airframe("titan")
MODEL = build_model(CFG)
FIRM = uniform_field(0.02)


def point(north: float, crr: float, sigma: float = 0.0004) -> GroundPoint:
    return GroundPoint(north / 0.3, north, 0.0, crr, sigma, 0.0, 4.4, 3675)


def test_agreement_is_the_estimates_accuracy_bound() -> None:
    assert disagreement(FIRM, point(10, 0.021)) is None
    assert disagreement(FIRM, point(10, 0.024)) is None  # within 0.005
    assert disagreement(FIRM, point(10, 0.03, sigma=0.004)) is None  # within 3 sigma
    why = disagreement(FIRM, point(10, 0.15))
    assert why is not None
    assert "learnt C_rr 0.150" in why
    assert "assumed 0.020" in why


def test_overlay_lays_the_learnt_ground_on_the_assumed() -> None:
    ground = overlay(FIRM, [point(10, 0.05), point(12, 0.3)], persist_m=25.0)
    assert ground.crr_at(10.0, 0.0) == pytest.approx(0.3)  # the newest wins, and persists 25 m
    assert ground.crr_at(36.0, 0.0) == pytest.approx(0.3)
    assert ground.crr_at(40.0, 0.0) == pytest.approx(0.02)
    short = overlay(FIRM, [point(10, 0.05), point(30, 0.3)], persist_m=5.0)
    assert short.crr_at(10.0, 0.0) == pytest.approx(0.05)


def test_sand_found_on_the_way_replans_the_leg_once_per_stretch() -> None:
    goal = RouteGoal("flat", (1000.0, 0.0), FIRM)
    watch = RouteWatch(MODEL, goal, (0.0, 0.0))
    assert {s.mode for s in watch.plan.segments} == {"roll"}
    learnt: list[GroundPoint] = []
    replans = []
    n = 0.0
    while n < 160.0:
        learnt.append(point(n, 0.02 if n < 100.0 else 0.3))
        r = watch.on_estimate(learnt[-1], learnt)
        if r is not None:
            replans.append(r)
        n += 0.63
    # 100 m on, then again each time the pair leaves the 25 m the last plan assumed as found
    assert 2 <= len(replans) <= 3, [r.line() for r in replans]
    first = replans[0]
    assert first.from_ne[0] == pytest.approx(100.0, abs=0.7)
    assert "learnt C_rr 0.300" in first.why
    assert first.plan.segments[0].crr == pytest.approx(0.3)
    assert first.plan.segments[0].mode == "fly"  # 25 m of sand at 0.3: flying pays (> ~12 m)
    assert first.new_energy_J > 0.0
    assert "replanned from (100, 0)" in first.line()


@pytest.fixture
def session() -> Iterator[GcsSession]:
    s = open_gcs(CFG, GcsOptions(connect="udpin:127.0.0.1:0"))
    try:
        yield s
    finally:
        s.close()


def _feed(session: GcsSession, frames: list[bytes]) -> None:
    decoder = FrameDecoder()
    with session.locked():
        for f in frames:
            for msg in decoder.decode(f):
                session.fleet.apply(msg, 1.7e9)


def test_route_plans_from_the_pair_and_replans_on_the_learnt_ground(session: GcsSession) -> None:
    assert not execute(session, "route", [100.0, 0.0])  # no pair position yet
    comp: Any = new_codec(191, 191)
    cobot: Any = new_codec(1, 1)
    rolling = mavlink.SHAPESHIFTER_CONFIG_ROLLING
    _feed(
        session,
        [
            comp.shapeshifter_configuration_encode(0, rolling, 1, 2, 1, 3, 0, 0.0).pack(comp),
            cobot.local_position_ned_encode(1000, 5.0, 0.0, -0.2, 0.3, 0.0, 0.0).pack(cobot),
        ],
    )
    res = execute(session, "route", [400.0, 0.0], {"crr": 0.02})
    assert res.accepted, res
    assert "roll 0-395 m" in res.reason
    assert "always fly" in res.reason
    got: list[Event] = []
    session.on_event.append(got.append)  # the I/O thread hands the fleet's events on
    frames = []
    for k in range(3):
        t_us = int((20 + k) * 1e6)
        est = comp.shapeshifter_ground_estimate_encode(t_us, 6 + 0.63 * k, 0, 0.3, 0.001, 0, 4.4, 3675)
        frames.append(est.pack(comp))
    _feed(session, frames)
    deadline = time.monotonic() + 10.0
    while not any(e.kind is Kind.MISSION for e in got) and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.2)
    events = [e for e in got if e.kind is Kind.MISSION]
    assert len(events) == 1, events
    assert "replanned from (6, 0)" in events[0].text
    assert "learnt C_rr 0.300" in events[0].text
    assert execute(session, "route").accepted  # nan: the route ends
    with session.locked():
        assert session.fleet.ground_watch is None


def test_the_rolling_direction_is_the_base_axis_cross_up() -> None:
    # the SITL's docked base lies on its back (180 deg about x): y_P west, rolls north for omega_y > 0
    assert rolling_direction_ne((0.0, 1.0, 0.0, 0.0)) == pytest.approx((1.0, 0.0))
    c = math.sqrt(0.5)  # upright, yawed 90 deg (facing east): y_P south, e = south x up = west
    assert rolling_direction_ne((c, 0.0, 0.0, c)) == pytest.approx((0.0, -1.0), abs=1e-12)


def test_roll_command_carries_out_an_all_roll_plan_along_the_axis() -> None:
    plan = RouteWatch(MODEL, RouteGoal("flat", (0.0, 30.0), FIRM), (0.0, 0.0)).plan
    l = CFG.pair.cylinder_radius_m
    d, rate = roll_command(plan.segments, (0.0, -1.0), l, 4.0)  # the axis rolls west for omega_y > 0
    assert d == pytest.approx(-30.0, rel=1e-6)
    assert rate == pytest.approx(plan.segments[0].speed_m_s / l)
    assert roll_command(plan.segments, (0.0, 1.0), l, 0.5)[1] == 0.5  # capped at the companion's limit
    with pytest.raises(ValueError, match="cannot turn"):
        roll_command(plan.segments, (1.0, 0.0), l, 4.0)
    sandy = RouteWatch(MODEL, RouteGoal("flat", (300.0, 0.0), uniform_field(0.3)), (0.0, 0.0)).plan
    with pytest.raises(ValueError, match="cannot be rolled"):
        roll_command(sandy.segments, (1.0, 0.0), l, 4.0)
    assert [r[0].mode for r in mode_runs(sandy)] == ["fly"]


def test_go_refuses_without_a_route_and_rolls_one(session: GcsSession) -> None:
    refusal = execute(session, "go")
    assert not refusal.accepted
    assert "no route" in refusal.reason
    comp: Any = new_codec(191, 191)
    base: Any = new_codec(2, 1)
    top: Any = new_codec(1, 1)
    rolling = mavlink.SHAPESHIFTER_CONFIG_ROLLING
    _feed(
        session,
        [
            comp.shapeshifter_configuration_encode(0, rolling, 1, 2, 1, 3, 0, 0.0).pack(comp),
            top.local_position_ned_encode(1000, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0).pack(top),
            base.local_position_ned_encode(1000, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0).pack(base),
            base.attitude_quaternion_encode(1000, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, [0.0] * 4).pack(base),
        ],
    )
    assert execute(session, "route", [0.0, 20.0], {"crr": 0.02}).accepted  # east: across the axis
    across = execute(session, "go")
    assert not across.accepted
    assert "cannot turn" in across.reason
    assert execute(session, "route", [20.0, 0.0], {"crr": 0.02}).accepted  # north: along it
    sent = execute(session, "go")  # the ROLL_DISTANCE, to a link that heard no one (nothing to send to)
    assert not sent.accepted
    assert sent.result in (NO_ACK, LOCAL)
    assert sent.result == NO_ACK or "nothing to send to" in sent.reason, sent


def test_route_takes_a_ground_map(session: GcsSession, tmp_path: Path) -> None:
    comp: Any = new_codec(191, 191)
    top: Any = new_codec(1, 1)
    rolling = mavlink.SHAPESHIFTER_CONFIG_ROLLING
    _feed(
        session,
        [
            comp.shapeshifter_configuration_encode(0, rolling, 1, 2, 1, 3, 0, 0.0).pack(comp),
            top.local_position_ned_encode(1000, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0).pack(top),
        ],
    )
    ground = tmp_path / "ground.json"
    patch = {"north_m": 200, "east_m": 0, "radius_m": 60, "crr": 0.3}
    ground.write_text(json.dumps({"background_crr": 0.01, "patches": [patch]}))
    res = execute(session, "route", [400.0, 0.0], {"crr_map": str(ground)})
    assert res.accepted, res
    assert "fly 1" in res.reason  # over the patch
    assert "roll 2" in res.reason  # and rolling again after it
    bad = execute(session, "route", [400.0, 0.0], {"crr_map": str(tmp_path / "none.json")})
    assert not bad.accepted
    assert "cannot read" in bad.reason


def test_a_replan_lays_only_the_estimates_that_touch_the_rest_of_the_leg() -> None:
    behind = [point(-0.63 * k, 0.02) for k in range(5000, 0, -1)]  # 3 km rolled to get here
    ahead = [point(40.0, 0.3), point(0.0, 0.3)]  # revisited ground ahead, and the newest, here
    ground = overlay(FIRM, [*behind, *ahead], leg=((0.0, 0.0), (100.0, 0.0)))
    assert len(ground.patches) == 5  # the two ahead and the 3 behind whose discs reach the start
    assert ground.crr_at(40.0, 0.0) == pytest.approx(0.3)
    assert len(overlay(FIRM, [*behind, *ahead]).patches) == 5002

