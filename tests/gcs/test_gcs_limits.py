"""Local limits (``gcs/operator/limits.py``): goto distance, altitude, the companion's roll rate as
it reports it, a mission file's geofence; ``force`` sends anyway. The session is real but has no
peer, so a command that passes the limits ends "nothing to send to" instead of going out: the
reason tells which way it went."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest

from gcs.link.udp import open_link
from gcs.operator.limits import (
    Geofence,
    GeofenceError,
    OperatorLimits,
    change_limits,
    parse_geofence,
    with_plan_fence,
)
from gcs.operator.mission_file import MissionError, parse_mission, run_mission
from gcs.session.session import LOCAL, GcsSession
from gcs.synthetic import TITAN_ORIGIN
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

SENT = "nothing to send to"  # what a command that passed the limits meets without a peer


def _feed(session: GcsSession, codec: Any, msg: Any) -> None:
    session.ingest(msg.pack(codec), 1_000_000)


@pytest.fixture
def session() -> Iterator[GcsSession]:
    s = GcsSession(open_link("udpin:127.0.0.1:0"), origin=TITAN_ORIGIN)  # not started: the test feeds it
    cobot, comp = new_codec(1, 1), new_codec(191, 191)
    loiter = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
    _feed(s, cobot, cobot.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4,
                                           mavlink.MAV_MODE_FLAG_SAFETY_ARMED, loiter, 4))  # fmt: skip
    _feed(s, cobot, cobot.local_position_ned_encode(1000, 10.0, -2.0, -3.0, 0.0, 0.0, 0.0))
    lat, lon, alt = TITAN_ORIGIN.to_geo(10.0, -2.0, -3.0)
    _feed(s, cobot, cobot.global_position_int_encode(1000, round(lat * 1e7), round(lon * 1e7),
                                                     round(alt * 1e3), 3000, 0, 0, 0, 0))  # fmt: skip
    _feed(s, comp, comp.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID,
                                         0, 0, 4))  # fmt: skip
    config = comp.shapeshifter_configuration_encode(1_000_000, 2, 1, 2, 1, 3, 0, 0.0, (1, 2), (0, 0), 4.0)
    _feed(s, comp, config)
    yield s
    s.close()


def test_the_companion_reports_its_roll_limit(session: GcsSession) -> None:
    comp = session.fleet.companion
    assert comp is not None
    assert comp.max_roll_rate_rad_s == pytest.approx(4.0)


def test_a_roll_rate_above_the_companions_limit_is_refused_unless_forced(session: GcsSession) -> None:
    res = session.command("roll", "rate", 100)
    assert res.result == LOCAL
    assert "100.00 rad/s is above the companion's 4.00 rad/s roll limit" in res.reason
    assert "add 'force'" in res.reason
    assert "above" in session.command("roll", "distance", 5.0, rate_rad_s=-4.5).reason
    assert SENT in session.command("roll", "rate", 3.9).reason
    assert SENT in session.command("roll", "rate", 100, "force").reason
    assert SENT in session.command("roll", "distance", 5.0, rate_rad_s=4.5, force=1).reason


def test_goto_far_or_high_and_takeoff_high_are_refused(session: GcsSession) -> None:
    far = session.command("goto", 1, 10000, 0, -3)
    assert far.result == LOCAL
    assert "9990 m from Cobot 1, beyond the 1000 m goto limit" in far.reason
    high = session.command("takeoff", 1, alt_m=5000)
    assert "take-off altitude 5000 m is above the 20 m limit" in high.reason
    assert "target altitude 50 m" in session.command("goto", 1, 12, 0, -50).reason
    assert SENT in session.command("goto", 1, 510, 0, -3).reason  # 500 m from where Cobot 1 is
    assert SENT in session.command("goto", 1, 10000, 0, -3, "FORCE").reason
    assert "add 'force'" in session.command("goto", "all", 10000, 0, -3).reason  # per target


def test_a_mission_geofence_becomes_the_sessions(session: GcsSession) -> None:
    mission = parse_mission(
        """
        [mission]
        name = "fenced"
        [geofence]
        north_m = [-5.0, 30.0]
        east_m = [-4.0, 4.0]
        max_alt_m = 8.0
        [[step]]
        until = "heard(1)"
        timeout_s = 1
        """
    )
    assert mission.geofence == Geofence((-5.0, 30.0), (-4.0, 4.0), 8.0, "mission fenced")
    run_mission(session, mission)
    assert session.limits.geofence == mission.geofence
    east = session.command("goto", 1, 12, 6, -3)
    assert "east 6 m is outside the geofence's -4 .. 4 m (mission fenced)" in east.reason
    assert "above the geofence's 8 m" in session.command("takeoff", 1, alt_m=9).reason
    assert SENT in session.command("goto", 1, 12, 6, -3, "force").reason
    assert SENT in session.command("goto", 1, 12, 3, -3).reason
    with session.locked():
        assert "geofence north -5 .. 30 m" in session.limits.describe(session.fleet)


@pytest.mark.parametrize(
    "table",
    [{"north_m": [5, 1]}, {"east_m": [1]}, {"max_alt_m": -1}, {"max_alt_m": math.nan}, {"ceiling": 3}, []],
)
def test_bad_geofences_are_refused_when_the_file_loads(table: Any) -> None:
    with pytest.raises(GeofenceError):
        parse_geofence(table, "test")
    with pytest.raises(MissionError, match="geofence"):
        parse_mission('[[step]]\nuntil = "heard(1)"\n[geofence]\nnorth_m = [5, 1]\n')


def test_limits_without_a_companion_report_do_not_block(session: GcsSession) -> None:
    session.limits = OperatorLimits(goto_max_m=1e9, max_alt_m=1e9)
    session.fleet.companion = None
    assert "no companion" in session.command("roll", "rate", 100).reason
    assert SENT in session.command("goto", 1, 10000, 0, -3).reason


def test_commands_naming_an_unheard_cobot_are_refused_at_once(session: GcsSession) -> None:
    assert session.command("dock", base=9, top=1).reason == "no Cobot 9 on the companion's links (1, 2)"
    assert session.command("stop", 7).reason == "no Cobot 7 heard (heard: 1)"


def test_the_console_changes_the_limits() -> None:
    limits = OperatorLimits(geofence=Geofence(max_alt_m=5.0))
    changed = change_limits(limits, [], {"goto_max_m": "250", "max_alt_m": "30", "fence": "off"})
    assert changed == OperatorLimits(goto_max_m=250.0, max_alt_m=30.0, geofence=None)
    for args, kwargs in (([], {"goto_max_m": "-1"}), ([], {"max_alt_m": "nan"}), ([], {"fence": "on"}),
                         ([], {"speed": "3"}), (["200"], {})):  # fmt: skip
        with pytest.raises(ValueError, match=r"must be|fence=off|unknown limit|name=value"):
            change_limits(limits, args, kwargs)


def test_an_uploaded_plans_fence_limits_goto(session: GcsSession) -> None:
    """A QGroundControl plan's inclusion polygon and exclusion circle (lat/lon through the world
    origin), as PX4 judges them: inside an inclusion zone, outside every exclusion zone."""
    from gcs.plan.plan_file import FenceCircle, FencePolygon, Plan

    def geo(n: float, e: float) -> tuple[float, float]:
        lat, lon, _ = TITAN_ORIGIN.to_geo(n, e, 0.0)
        return (lat, lon)

    square = FencePolygon(tuple(geo(n, e) for n, e in ((-20, -20), (-20, 40), (40, 40), (40, -20))), True)
    hole = FenceCircle(geo(20.0, 0.0), 5.0, False)
    plan = Plan(polygons=(square,), circles=(hole,), source="/x/fenced.plan")
    session.limits = with_plan_fence(session.limits, plan, TITAN_ORIGIN)
    assert SENT in session.command("goto", 1, 30, 30, -3).reason
    assert "N 50 E 0 m is outside the plan's inclusion fence (plan fenced.plan)" in session.command(
        "goto", 1, 50, 0, -3
    ).reason
    assert "N 21 E 1 m is inside the plan's exclusion fence" in session.command("goto", 1, 21, 1, -3).reason
    assert SENT in session.command("goto", 1, 21, 1, -3, "force").reason
    with session.locked():
        assert "2 plan fence zones" in session.limits.describe(session.fleet)
    cleared = with_plan_fence(session.limits, Plan(source="/x/open.plan"), TITAN_ORIGIN)
    assert cleared.geofence is not None
    assert cleared.geofence.zones == ()


def test_orbit_is_checked_as_goto_targets_are(session: GcsSession) -> None:
    """``orbit``: the circle's far side within the goto distance, its altitude under the limit and
    every point of it inside the geofence; the centre as N/E, as lat/lon, or none (one radius
    south of the Cobot, where the vehicle puts it); bad centres refused with the reason."""
    from dataclasses import replace

    far = session.command("orbit", 1, radius_m=50, north_m=990, east_m=-2)  # Cobot 1 at N 10 E -2
    assert far.result == LOCAL
    assert "the orbit reaches 1030 m from Cobot 1, beyond the 1000 m goto limit" in far.reason
    assert SENT in session.command("orbit", 1, radius_m=50, north_m=900, east_m=-2).reason
    assert SENT in session.command("orbit", 1, radius_m=50, north_m=990, east_m=-2, force=1).reason
    lat, lon, _ = TITAN_ORIGIN.to_geo(990.0, -2.0, 0.0)
    assert "1030 m from Cobot 1" in session.command("orbit", 1, 50, lat_deg=lat, lon_deg=lon).reason
    assert "reaches 1990 m" in session.command("orbit", 1, -995).reason  # no centre: 995 m south
    assert SENT in session.command("orbit", 1, 3).reason
    assert "orbit altitude 30 m is above the 20 m limit" in session.command("orbit", 1, 3, down_m=-30).reason
    session.limits = replace(session.limits, geofence=Geofence((-5.0, 30.0), (-4.0, 4.0), 8.0, "box"))
    wide = session.command("orbit", 1, radius_m=5, north_m=12, east_m=0).reason
    assert "the orbit leaves the geofence: east" in wide
    assert "outside the geofence's -4 .. 4 m (box)" in wide
    assert SENT in session.command("orbit", 1, radius_m=3, north_m=12, east_m=0).reason
    for args, kwargs, why in (
        ((0,), {}, "radius_m must be finite and not 0"),
        (("wide",), {}, "radius_m must be float"),
        ((3,), {"north_m": 5}, "north_m and east_m go together"),
        ((3,), {"lat_deg": lat, "lon_deg": math.inf}, "lat_deg and lon_deg go together"),
        ((3,), {"north_m": 5, "east_m": 1, "lat_deg": lat, "lon_deg": lon}, "not both"),
        ((3,), {"lat_deg": 95.0, "lon_deg": lon}, "out of range"),
        ((3,), {"down_m": -math.inf}, "down_m must be finite or NaN"),
    ):
        res = session.command("orbit", 1, *args, **kwargs)
        assert not res.accepted
        assert why in res.reason, (args, kwargs, res.reason)
