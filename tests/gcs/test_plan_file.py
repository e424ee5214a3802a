"""QGroundControl .plan files: a real plan loads into typed items; bad files are refused with the
item and the field named; a plan written back reads back equal."""

from __future__ import annotations

import copy
import json
import math
import re
from pathlib import Path
from typing import Any

import pytest

from gcs.plan.items import FENCE, MISSION, RALLY, MissionItem, from_wire
from gcs.plan.plan_file import PlanError, load_plan, parse_plan, plan_from_items, plan_to_json
from mavlink_dialect.generated import shapeshifter as mavlink

EXAMPLE = Path(__file__).resolve().parents[2] / "gcs" / "missions" / "home_base_square.plan"


def _doc() -> dict[str, Any]:
    doc: dict[str, Any] = json.loads(EXAMPLE.read_text())
    return doc


def _parse(doc: dict[str, Any]) -> Any:
    return parse_plan(json.dumps(doc), "t.plan")


def test_the_example_plan_loads_into_typed_items() -> None:
    plan = load_plan(EXAMPLE)
    cmds = [it.command for it in plan.mission]
    assert cmds == [22, 178, 16, 16, 16, 16, 21]
    takeoff = plan.mission[0]
    assert takeoff.frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
    assert takeoff.z == 3.0
    assert math.isnan(takeoff.param4)  # null: "unchanged" (yaw)
    assert abs(takeoff.x - -14.5) < 1e-9
    assert abs(takeoff.y - -40.0) < 1e-9
    assert plan.mission[1].x == 0.0
    assert plan.mission[1].param2 == 1.0  # DO_CHANGE_SPEED, frame MISSION
    assert len(plan.polygons) == 1
    assert plan.polygons[0].inclusion
    assert len(plan.polygons[0].vertices_deg) == 4
    assert len(plan.circles) == 1
    assert not plan.circles[0].inclusion
    assert plan.circles[0].radius_m == 1.0
    assert len(plan.rally) == 1
    assert plan.rally[0].alt_m == 3.0
    assert plan.home == (-14.5, -40.0, 0.0)
    fence = plan.items(FENCE)
    assert [it.command for it in fence] == [5001] * 4 + [5004]
    assert all(it.param1 == 4 for it in fence[:4])
    assert fence[4].param1 == 1.0
    assert [it.command for it in plan.items(RALLY)] == [mavlink.MAV_CMD_NAV_RALLY_POINT]
    assert plan.items(MISSION) == plan.mission


def test_a_written_plan_reads_back_equal() -> None:
    plan = load_plan(EXAMPLE)
    again = parse_plan(json.dumps(plan_to_json(plan)), "again.plan")
    assert len(again.mission) == len(plan.mission)
    assert all(a.same_as(b) for a, b in zip(again.mission, plan.mission, strict=True))
    assert again.polygons == plan.polygons
    assert again.circles == plan.circles
    assert again.rally == plan.rally


def test_the_vehicles_items_make_the_plan_again() -> None:
    plan = load_plan(EXAMPLE)

    def wire(items: tuple[MissionItem, ...]) -> tuple[MissionItem, ...]:
        out = []
        for it in items:
            x, y = it.wire_xy()
            params = (it.param1, it.param2, it.param3, it.param4)
            out.append(from_wire(it.command, it.frame, params, x, y, it.z, int(it.autocontinue)))
        return tuple(out)

    back = plan_from_items(wire(plan.mission), wire(plan.items(FENCE)), wire(plan.items(RALLY)))
    assert all(a.same_as(b) for a, b in zip(back.mission, plan.mission, strict=True))
    assert len(back.polygons) == 1
    assert len(back.polygons[0].vertices_deg) == 4
    for (la, lo), (lb, lob) in zip(back.polygons[0].vertices_deg, plan.polygons[0].vertices_deg, strict=True):
        assert abs(la - lb) < 2e-7
        assert abs(lo - lob) < 2e-7
    assert back.circles[0].radius_m == 1.0
    assert not back.circles[0].inclusion


def test_a_survey_is_flown_as_the_items_qgc_generated() -> None:
    doc = _doc()
    generated = copy.deepcopy(doc["mission"]["items"][2:4])
    doc["mission"]["items"][2:4] = [
        {
            "type": "ComplexItem",
            "complexItemType": "survey",
            "version": 5,
            "polygon": [[-14.5, -40.0], [-14.4999, -40.0], [-14.4999, -39.9999]],
            "TransectStyleComplexItem": {"version": 2, "Items": generated},
        }
    ]
    plan = _parse(doc)
    assert [it.command for it in plan.mission] == [22, 178, 16, 16, 16, 16, 21]


def _mutate(path: str, value: Any) -> dict[str, Any]:
    doc = _doc()
    keys: list[Any] = [int(k) if k.isdigit() else k for k in path.split("/")]
    node: Any = doc
    for k in keys[:-1]:
        node = node[k]
    if value is _DELETE:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return doc


_DELETE = object()


@pytest.mark.parametrize(
    ("path", "value", "message"),
    [
        ("fileType", "Mission", "fileType must be 'Plan'"),
        ("version", 2, "the file: version 2 is not supported"),
        ("mission", _DELETE, "no 'mission' object"),
        ("mission/version", 1, "mission: version 1 is not supported"),
        ("mission/items/2/params/4", None, "item 3 (NAV_WAYPOINT): latitude must be finite"),
        ("mission/items/2/params/5", "8.5", "item 3 (NAV_WAYPOINT): param6 must be a number"),
        ("mission/items/3/params/4", 91.0, "item 4 (NAV_WAYPOINT): latitude 91.0 is outside"),
        ("mission/items/2/params/6", None, "item 3 (NAV_WAYPOINT): altitude (param7) must be finite"),
        ("mission/items/2/params", [0, 0, 0], "item 3 (NAV_WAYPOINT): params must hold 7 values"),
        ("mission/items/2/command", "16", "item 3: command must be a MAV_CMD number"),
        ("mission/items/2/command", 70000, "item 3: command must be a MAV_CMD number"),
        ("mission/items/2/frame", 99, "item 3 (NAV_WAYPOINT): frame must be a MAV_FRAME number"),
        ("mission/items/2/autoContinue", 1, "item 3 (NAV_WAYPOINT): autoContinue must be true or false"),
        ("mission/items/2/params/0", 1e999, "item 3 (NAV_WAYPOINT): param1 must be finite or null"),
        ("mission/items/2/type", "FancyItem", "item 3: type must be SimpleItem or ComplexItem"),
        ("mission/items/1/params/4", float("inf"), "item 2 (DO_CHANGE_SPEED): param5 must be finite"),
        ("mission/items", {}, "mission.items: must be a JSON array"),
        (
            "geoFence/polygons/0/polygon",
            [[-14.5, -40.0], [-14.4, -40.0]],
            "fence polygon 1: needs at least 3",
        ),
        ("geoFence/polygons/0/polygon/1/0", None, "fence polygon 1, vertex 2: latitude must be finite"),
        ("geoFence/polygons/0/inclusion", "yes", "fence polygon 1: inclusion must be true or false"),
        ("geoFence/circles/0/circle/radius", -1.0, "fence circle 1: radius must be > 0 m"),
        ("geoFence/version", 1, "geoFence: version 1 is not supported"),
        ("rallyPoints/points/0", [-14.5, -40.0], "rally point 1: must be [lat, lon, alt]"),
        ("mission/plannedHomePosition", [0, 0], "plannedHomePosition: must be [lat, lon, alt]"),
    ],
)
def test_bad_plans_are_refused_naming_the_item(path: str, value: Any, message: str) -> None:
    text = json.dumps(_mutate(path, value)).replace("Infinity", "1e999")
    with pytest.raises(PlanError) as err:
        parse_plan(text, "t.plan")
    assert str(err.value).startswith("t.plan: ")
    assert message in str(err.value), str(err.value)


def test_nan_coordinates_in_the_json_text_are_refused() -> None:
    text = json.dumps(_doc()).replace("-39.999931044", "NaN", 1)
    with pytest.raises(PlanError, match=r"(longitude|latitude) must be finite"):
        parse_plan(text, "t.plan")


def test_a_complex_item_without_generated_items_is_refused_by_name() -> None:
    doc = _doc()
    doc["mission"]["items"].insert(
        2, {"type": "ComplexItem", "complexItemType": "StructureScan", "version": 3}
    )
    with pytest.raises(
        PlanError, match=r"item 3 \(StructureScan\): ComplexItem 'StructureScan' is not supported"
    ):
        _parse(doc)
    doc["mission"]["items"][2] = {
        "type": "ComplexItem",
        "complexItemType": "survey",
        "TransectStyleComplexItem": {
            "Items": [{"type": "SimpleItem", "command": 16, "frame": 3, "params": [0] * 6}]
        },
    }
    with pytest.raises(
        PlanError, match=r"item 3 \(survey\), generated item 1 \(NAV_WAYPOINT\): params must hold 7"
    ):
        _parse(doc)


@pytest.mark.parametrize(
    ("text", "message"),
    [("{", r"not valid JSON \(line 1"), ("[]", "the file: must be a JSON object"), ("", "not valid JSON")],
)
def test_not_a_plan(text: str, message: str) -> None:
    with pytest.raises(PlanError, match=message):
        parse_plan(text, "t.plan")


def test_missing_and_binary_files(tmp_path: Path) -> None:
    with pytest.raises(PlanError, match="No such file"):
        load_plan(tmp_path / "none.plan")
    bad = tmp_path / "bin.plan"
    bad.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(PlanError, match="not UTF-8"):
        load_plan(bad)


def test_a_fence_of_broken_polygons_from_a_vehicle_is_refused() -> None:
    vertex = MissionItem(mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, 0, 4.0, x=1.0, y=2.0)
    with pytest.raises(PlanError, match="fence item 1: a polygon of 4 vertices is not whole"):
        plan_from_items((), (vertex, vertex, vertex))


def test_the_demo_mission_with_its_survey_as_plans_loads() -> None:
    from gcs.demo.mission import load_demo_mission, phases

    folder = EXAMPLE.parent
    flown = load_demo_mission(folder / "titan_demo_plan.toml")
    shipped = load_demo_mission(None)
    assert [key for key, _ in phases(flown)] == [key for key, _ in phases(shipped)]
    plans = [s for s in flown.steps if s.plan is not None]
    assert [s.args for s in plans] == [(1,), (2,)]
    for s in plans:
        assert s.start
        assert s.plan is not None
        assert [it.command for it in s.plan.mission] == [22, 16, 16, 16, 16]
    assert not [s for s in flown.steps if s.command == "goto" and s.name.startswith("survey")]


def test_a_do_jump_goes_to_the_sequence_number_of_its_target() -> None:
    doc = _doc()
    # DO_JUMP to the first waypoint (doJumpId 3, the third item: seq 2), twice
    doc["mission"]["items"].insert(
        6, {"type": "SimpleItem", "command": 177, "frame": 2, "doJumpId": 7, "params": [3, 2, 0, 0, 0, 0, 0]}
    )
    for i, it in enumerate(doc["mission"]["items"][7:], start=8):
        it["doJumpId"] = i
    plan = _parse(doc)
    jump = plan.mission[6]
    assert jump.command == mavlink.MAV_CMD_DO_JUMP
    assert jump.param1 == 2.0
    assert jump.param2 == 2.0
    again = parse_plan(json.dumps(plan_to_json(plan)), "again.plan")
    assert again.mission[6].param1 == 2.0
    doc["mission"]["items"][6]["params"][0] = 42
    with pytest.raises(PlanError, match=r"item 7 \(DO_JUMP\): to doJumpId 42, which no item has"):
        _parse(doc)


@pytest.mark.parametrize(
    ("step", "message"),
    [
        ('plan = "nowhere.plan"', "missions/nowhere.plan: No such file"),
        ('plan = "home_base_square.plan"\nargs = ["one"]', "args of a plan step must be [sysid]"),
        ('plan = "home_base_square.plan"\nargs = [1, 2]', "args of a plan step must be [sysid]"),
        ('plan = "home_base_square.plan"\ncommand = "arm"', "a plan step takes no command"),
        ('plan = "home_base_square.plan"\nstart = "yes"', "start must be true or false"),
    ],
)
def test_a_bad_plan_step_is_refused_when_the_mission_loads(step: str, message: str) -> None:
    from gcs.operator.mission_file import MissionError, parse_mission

    with pytest.raises(MissionError, match=re.escape(message)):
        parse_mission(f"[[step]]\n{step}\n", str(EXAMPLE.parent / "m.toml"))


def test_the_fleet_takes_a_plan_once_the_vehicle_acks_it() -> None:
    """``MissionTracks`` from the traffic alone: our COUNT and items, then the vehicle's ACK; a
    new mission clears what was reached and completed of the last one."""
    from gcs.fleet.mission_track import MissionTracks
    from mavlink_dialect.loader import new_codec

    gcs, v, dec = new_codec(255, 190), new_codec(1, 1), new_codec()

    def msg(codec: Any, name: str, *args: Any) -> Any:
        return dec.decode(bytearray(getattr(codec, f"{name}_encode")(*args).pack(codec)))

    tracks = MissionTracks(255)
    old = tracks.progress(1)
    old.state, old.reached = mavlink.MISSION_STATE_COMPLETE, [0, 1]
    tracks.outgoing(msg(gcs, "mission_count", 1, 1, 1, 0), mavlink.MAVLINK_MSG_ID_MISSION_COUNT)
    lat, lon = -145_000_000, -400_000_000
    item = msg(gcs, "mission_item_int", 1, 1, 0, 6, 16, 0, 1, 0, 0.5, 0, 0, lat, lon, 3.0, 0)
    tracks.outgoing(item, mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT)
    assert tracks.get(1).plans == {}  # not before the vehicle says so
    ack = msg(v, "mission_ack", 255, 190, mavlink.MAV_MISSION_ACCEPTED, 0)
    notes = tracks.incoming(ack, mavlink.MAVLINK_MSG_ID_MISSION_ACK, 1, 1, 0.0)
    assert [n[3] for n in notes] == ["mission uploaded: 1 items"]
    got = tracks.get(1)
    assert got.plans[0][0].frame == mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT  # the plain synonym
    assert got.plans[0][0].x == -14.5
    assert got.reached == []
    assert got.state == 0
    assert got.line() == "mission: 1 items, not started"
    assert tracks.since(0)[0].msg.get_type() == "MISSION_ACK"  # the client's inbox
