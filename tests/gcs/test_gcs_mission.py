"""Mission files and their conditions: what loads, what is refused (with the step named), and how
conditions evaluate against a fleet built from real dialect messages."""

from __future__ import annotations

from pathlib import Path

import pytest

from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import GeoOrigin
from gcs.operator.conditions import ConditionError, Context, parse_condition
from gcs.operator.mission_file import MissionError, load_mission, parse_mission
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from mavlink_dialect.px4_modes import MAIN_AUTO, SUB_AUTO_LOITER, custom_mode, mode_name, parse_mode


def _fleet() -> Fleet:
    fleet = Fleet(255, GeoOrigin(-14.5, -40.0, 0.0, 2574730.0))
    v, c, dec = new_codec(1, 1), new_codec(191, 191), new_codec()
    msgs = [
        v.heartbeat_encode(2, 12, 129, custom_mode(MAIN_AUTO, SUB_AUTO_LOITER), 4).pack(v),
        v.extended_sys_state_encode(0, mavlink.MAV_LANDED_STATE_IN_AIR).pack(v),
        v.local_position_ned_encode(5000, 3.0, 4.0, -2.5, 0.3, 0.4, 0.0).pack(v),
        v.sys_status_encode(0, 0, 0, 0, 11800, 100, 87, 0, 0, 0, 0, 0, 0).pack(v),
        c.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, 8, 0, 0, 4).pack(c),
        c.shapeshifter_configuration_encode(5_000_000, 3, 1, 2, 1, 3, 0, 4.25).pack(c),
    ]
    for frame in msgs:
        for m in dec.parse_buffer(frame) or []:
            fleet.apply(m, 1.0)
    return fleet


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("armed(1)", True),
        ("not disarmed(1) and in_air(1)", True),
        ("alt(1) > 2.4 and alt(1) < 2.6", True),
        ("mode(1) == 'AUTO.LOITER'", True),
        ("abs(speed(1) - 0.5) < 1e-6", True),
        ("dist(1, 0, 0) == 5", True),
        ("dist(1, 3, 4, -2.5) < 0.01", True),
        ("config() == 'ROLLING' and rolled() > 4", True),
        ("battery(1) >= 87", True),
        ("elapsed() >= 1.0", True),
        ("armed(2)", False),  # not heard: false, never an exception
        ("-alt(1) < 0", True),
        ("1 < alt(1) <= 3", True),
    ],
)
def test_conditions_evaluate(text: str, expected: bool) -> None:
    fleet = _fleet()
    assert parse_condition(text).holds(Context(fleet, fleet.t_vehicle_s - 1.0)) is expected


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("__import__('os')", "unknown function __import__"),
        ("alt(1).real", "Attribute is not allowed"),
        ("[1, 2]", "List is not allowed"),
        ("alt(1) >", "not an expression"),
        ("armed(s=1)", "Call is not allowed"),
        ("lambda: 1", "Lambda is not allowed"),
    ],
)
def test_conditions_refuse_what_is_not_allowed(text: str, message: str) -> None:
    with pytest.raises(ConditionError, match=message):
        parse_condition(text)


GOOD = """
[mission]
name = "demo"
timeout_s = 30

[[step]]
command = "arm"
args = [1]
until = "armed(1)"

[[step]]
name = "up"
command = "takeoff"
args = [1]
kwargs = { alt_m = 4.0 }
until = "alt(1) > 3.5"
timeout_s = 20
retry_s = 1.0

[[step]]
until = "elapsed() > 2"
optional = true
"""


def test_a_good_mission_loads(tmp_path: Path) -> None:
    (tmp_path / "m.toml").write_text(GOOD)
    m = load_mission(tmp_path / "m.toml")
    assert m.name == "demo"
    assert [s.name for s in m.steps] == ["arm 1", "up", "wait"]
    assert [s.timeout_s for s in m.steps] == [30.0, 20.0, 30.0]
    assert m.steps[1].kwargs == {"alt_m": 4.0}
    assert m.steps[1].retry_s == 1.0
    assert m.steps[2].optional


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[[step]]\ncommand = 'fly'\n", "step 1: unknown command 'fly'"),
        ("[[step]]\ncommand = 'arm'\nargs = [1]\nuntill = 'armed(1)'\n", "step 1: unknown keys"),
        ("[[step]]\ncommand = 'goto'\nargs = [1, 2]\n", "step 1: goto: missing east_m; usage: goto"),
        ("[[step]]\ncommand = 'takeoff'\nargs = [1]\nkwargs = { altitude = 3 }\n", "unknown argument"),
        (
            "[[step]]\ncommand = 'arm'\nargs = [1]\n[[step]]\nuntil = 'alt(1) >'\n",
            "step 2: .*not an expression",
        ),
        ("[[step]]\nname = 'nothing'\n", "needs a command, an until condition, or both"),
        ("[[step]]\nuntil = 'armed(1)'\ntimeout_s = 0\n", "timeout_s must be > 0"),
        ("[mission]\nname = 'x'\n", "no \\[\\[step\\]\\] tables"),
        ("this is = = not toml", "not valid TOML"),
    ],
)
def test_bad_missions_name_the_step(text: str, message: str) -> None:
    with pytest.raises(MissionError, match=message):
        parse_mission(text)


def test_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(MissionError, match="No such file"):
        load_mission(tmp_path / "nope.toml")


def test_px4_mode_names_round_trip() -> None:
    for name in ("MANUAL", "POSCTL", "OFFBOARD", "AUTO.TAKEOFF", "AUTO.LOITER", "AUTO.RTL", "AUTO.LAND"):
        main, sub = parse_mode(name)
        assert mode_name(custom_mode(main, sub)) == name
    assert mode_name(custom_mode(4, 9)) == "UNKNOWN(4,9)"
    assert mode_name(custom_mode(3, 1)) == "POSCTL.ORBIT"  # DO_ORBIT's, as PX4 reports it
    with pytest.raises(ValueError, match="known: "):
        parse_mode("SPORT")


@pytest.mark.parametrize("world", ["titan", "earth"])
@pytest.mark.parametrize(
    "ned", [(0.0, 0.0, 0.0), (6.0, -3.0, -3.0), (-2280.0, 150.0, 12.5), (1.0e5, -4.0e4, -250.0)]
)
def test_goto_positions_go_out_by_the_sitls_projection(world: str, ned: tuple[float, float, float]) -> None:
    """`goto` turns world NED into lat/lon/AMSL with the SITL's equirectangular projection about
    the world origin (``sitl_models/vehicle/geodesy.py``) and the GCS reads telemetry back with
    its inverse: both directions agree with the SITL's functions."""
    from companion.airframe import load_airframe
    from gcs.app import geo_origin
    from sitl_models.vehicle.geodesy import GeoOrigin, geo_to_ned, ned_to_geo

    cfg = load_airframe(world)
    ours, sitl = geo_origin(cfg), GeoOrigin.of(cfg.world)
    geo = ours.to_geo(*ned)
    assert geo == pytest.approx(ned_to_geo(sitl, *ned), abs=1e-12)
    assert ours.to_ned(*geo) == pytest.approx(geo_to_ned(sitl, *geo), abs=1e-6)
    assert ours.to_ned(*geo) == pytest.approx(ned, abs=1e-6)
