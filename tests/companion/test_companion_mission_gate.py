"""Mission traffic through the companion: routed by target in single flight, refused while docked.

The companion runs in-process on real UDP sockets (``test_companion_app.Rig``); a GCS peer sends
the mission protocol's messages and reads what comes back; each Cobot peer records what reached it.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from test_companion_app import Rig, _docked_rig, texts

from companion.mainloop import VehicleClock
from companion.pair.mission_gate import refusal, starts_mission
from companion.pair.state import PairConfig
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

AUTO, MISSION, LOITER = px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION, px4_modes.SUB_AUTO_LOITER


@pytest.fixture
def rig() -> Iterator[Rig]:
    r = Rig(VehicleClock())
    yield r
    r.close()


def _msg(name: str, *args: Any) -> Any:
    gcs = new_codec(255, 190)
    raw = getattr(gcs, f"{name}_encode")(*args).pack(gcs)
    return new_codec().decode(bytearray(raw))


@pytest.mark.parametrize(
    ("name", "args", "starts"),
    [
        ("mission_count", (1, 1, 5, d.MAV_MISSION_TYPE_MISSION), True),
        ("mission_count", (1, 1, 5, d.MAV_MISSION_TYPE_FENCE), False),
        ("mission_count", (1, 1, 1, d.MAV_MISSION_TYPE_RALLY), False),
        ("mission_set_current", (1, 1, 2), True),
        ("command_long", (1, 1, d.MAV_CMD_DO_SET_MODE, 0, 1, AUTO, MISSION, 0, 0, 0, 0), True),
        ("command_long", (1, 1, d.MAV_CMD_DO_SET_MODE, 0, 1, AUTO, LOITER, 0, 0, 0, 0), False),
        ("command_long", (1, 1, d.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0), True),
        ("command_long", (1, 1, d.MAV_CMD_NAV_LAND, 0, 0, 0, 0, 0, 0, 0, 0), False),
        ("command_int", (1, 1, 0, d.MAV_CMD_DO_ORBIT, 0, 0, 3.0, 1.0, 0, 0, 10, 20, 5.0), True),
        ("set_mode", (1, 1, px4_modes.custom_mode(AUTO, MISSION)), True),
        ("set_mode", (1, 1, px4_modes.custom_mode(AUTO, LOITER)), False),
        ("mission_request_list", (1, 1, d.MAV_MISSION_TYPE_MISSION), False),
    ],
)
def test_what_starts_a_mission(name: str, args: tuple[Any, ...], starts: bool) -> None:
    msg = _msg(name, *args)
    assert starts_mission(msg) is starts
    assert refusal(msg, PairConfig.SINGLE_FLIGHT, (1, 2)) is None
    for config in (PairConfig.DOCKING, PairConfig.DOCKED, PairConfig.ROLLING, PairConfig.UNDOCKING):
        found = refusal(msg, config, (1, 2))
        assert (found is not None) is starts
        if found is not None:
            assert found[0] == (1,)
            assert f"the pair is {config.name}" in found[1]


def test_a_broadcast_is_refused_for_both_and_another_system_passes() -> None:
    found = refusal(_msg("mission_count", 0, 0, 3, 0), PairConfig.DOCKED, (1, 2))
    assert found is not None
    assert found[0] == (1, 2)
    assert refusal(_msg("mission_count", 7, 1, 3, 0), PairConfig.DOCKED, (1, 2)) is None


def test_in_single_flight_mission_traffic_goes_by_target(rig: Rig) -> None:
    rig.status(0, docked=False)
    rig.status(1, docked=False)
    rig.pump()
    rig.gcs.send("mission_count", 2, 1, 4, d.MAV_MISSION_TYPE_MISSION)
    rig.gcs.send("mission_item_int", 2, 1, 0, 3, 16, 0, 1, 0, 0, 0, 0, 1, 2, 3.0, 0)
    rig.gcs.send("mission_request_list", 1, 1, d.MAV_MISSION_TYPE_FENCE)
    rig.pump()
    to_1 = [m.get_type() for m in rig.v[0].drain()]
    to_2 = [m.get_type() for m in rig.v[1].drain()]
    assert "MISSION_COUNT" in to_2
    assert "MISSION_ITEM_INT" in to_2
    assert "MISSION_COUNT" not in to_1
    assert "MISSION_REQUEST_LIST" in to_1
    assert "MISSION_REQUEST_LIST" not in to_2
    rig.v[1].send("mission_request_int", 255, 190, 1, 0)  # the vehicle's answer reaches the GCS
    rig.v[1].send("mission_item_reached", 3)
    rig.pump()
    got = rig.gcs.drain()
    req = [m for m in got if m.get_type() == "MISSION_REQUEST_INT"]
    assert len(req) == 1
    assert req[0].get_srcSystem() == 2
    assert [m.seq for m in got if m.get_type() == "MISSION_ITEM_REACHED"] == [3]


def test_while_docked_a_mission_is_refused_in_the_cobots_name(rig: Rig) -> None:
    _docked_rig(rig)
    for p in (*rig.v, rig.gcs):
        p.drain()
        p.inbox.clear()
    rig.gcs.send("mission_count", 1, 1, 4, d.MAV_MISSION_TYPE_MISSION)
    rig.gcs.send("mission_count", 1, 1, 5, d.MAV_MISSION_TYPE_FENCE)  # a fence flies nothing: passes
    rig.gcs.send("command_long", 2, 1, d.MAV_CMD_DO_SET_MODE, 0, 1, AUTO, MISSION, 0, 0, 0, 0)
    rig.gcs.send("command_long", 2, 1, d.MAV_CMD_DO_SET_MODE, 0, 1, AUTO, LOITER, 0, 0, 0, 0)
    rig.gcs.send("mission_set_current", 0, 0, 1)
    rig.pump()
    to_1 = rig.v[0].drain()
    to_2 = rig.v[1].drain()
    assert [m.mission_type for m in to_1 if m.get_type() == "MISSION_COUNT"] == [d.MAV_MISSION_TYPE_FENCE]
    modes = [
        int(m.param3) for m in to_2 if m.get_type() == "COMMAND_LONG" and m.command == d.MAV_CMD_DO_SET_MODE
    ]
    assert modes == [LOITER]
    assert not [m for m in (*to_1, *to_2) if m.get_type() == "MISSION_SET_CURRENT"]
    got = rig.gcs.drain()
    acks = [(m.get_srcSystem(), m.get_srcComponent(), m.type, m.mission_type)
            for m in got if m.get_type() == "MISSION_ACK"]  # fmt: skip
    onboard = d.MAV_COMP_ID_ONBOARD_COMPUTER
    assert acks == [(1, onboard, d.MAV_MISSION_DENIED, 0), (1, onboard, d.MAV_MISSION_DENIED, 0),
                    (2, onboard, d.MAV_MISSION_DENIED, 0)]  # fmt: skip
    ours = [m for m in got if m.get_srcComponent() == onboard]
    cmd_acks = [
        (m.get_srcSystem(), m.command, m.result, m.target_system)
        for m in ours
        if m.get_type() == "COMMAND_ACK"
    ]
    assert cmd_acks == [(2, d.MAV_CMD_DO_SET_MODE, d.MAV_RESULT_DENIED, 255)]
    said = texts(ours)
    assert said
    assert all("mission refused: the pair is DOCKED; undock first" in t for t in said)
    assert rig.companion.stats()["missions_refused"] == 3
