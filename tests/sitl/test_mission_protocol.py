"""The mission transfer state machine (``sitl_models/vehicle/mission/protocol.py``) case by case,
on vehicle time: PX4's MAV_MISSION_RESULT for each, retries, time-outs, and the stored plan
untouched by every failed transfer."""

from __future__ import annotations

import math
from collections.abc import Sequence

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.mission.protocol import (
    RETRY_S,
    TIMEOUT_S,
    Ack,
    Count,
    ItemOut,
    MissionProtocol,
    Peer,
    Request,
    State,
    Text,
)
from sitl_models.vehicle.mission.store import FENCE, MISSION, RALLY, MissionItem, PlanStore

GCS = Peer(0, 255, 190)
OTHER = Peer(1, 245, 190)
WP = mavlink.MAV_CMD_NAV_WAYPOINT
REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


def wp(lat: float = 47.0, lon: float = 8.0, alt: float = 5.0) -> MissionItem:
    return MissionItem(WP, REL, 0.0, 0.0, 0.0, math.nan, lat, lon, alt)


def acks(out: Sequence[object]) -> list[int]:
    return [o.result for o in out if isinstance(o, Ack)]


def upload(
    p: MissionProtocol, items: list[MissionItem], t: float = 0.0, mtype: int = MISSION
) -> list[object]:
    out: list[object] = list(p.handle_count(t, GCS, len(items), mtype))
    for i, it in enumerate(items):
        out += p.handle_item(t, GCS, i, it, i == 0, mtype, True)
    return out


def test_upload_then_download_returns_the_items() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    items = [wp(47.0 + i * 1e-5) for i in range(3)]
    first = p.handle_count(0.0, GCS, 3, MISSION)
    assert first == [Request(GCS, 0, MISSION, True)]
    out = upload(p, items)
    assert acks(out)[-1] == mavlink.MAV_MISSION_ACCEPTED
    assert store.items[MISSION] == tuple(items)
    assert p.state is State.IDLE
    assert p.handle_request_list(1.0, GCS, MISSION) == [Count(GCS, 3, MISSION)]
    got = [p.handle_request(1.0, GCS, i, MISSION, True)[0] for i in range(3)]
    assert [o.item for o in got if isinstance(o, ItemOut)] == items
    assert p.handle_ack(1.0, GCS, mavlink.MAV_MISSION_ACCEPTED, MISSION) == []
    assert p.state is State.IDLE


def test_count_zero_clears_and_is_accepted() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    upload(p, [wp()])
    assert p.handle_count(1.0, GCS, 0, MISSION) == [Ack(GCS, mavlink.MAV_MISSION_ACCEPTED, MISSION)]
    assert store.count(MISSION) == 0
    assert p.state is State.IDLE


def test_too_many_items_no_space() -> None:
    p = MissionProtocol(PlanStore())
    assert acks(p.handle_count(0.0, GCS, 64, FENCE)) == [mavlink.MAV_MISSION_NO_SPACE]
    assert acks(p.handle_count(0.0, GCS, 8, RALLY)) == [mavlink.MAV_MISSION_NO_SPACE]


def test_out_of_sequence_item_is_ignored_and_the_request_repeated() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    p.handle_count(0.0, GCS, 3, MISSION)
    p.handle_item(0.01, GCS, 0, wp(), False, MISSION, True)
    assert p.handle_item(0.02, GCS, 2, wp(), False, MISSION, True) == []
    assert p.tick(0.02 + RETRY_S / 2) == []
    assert p.tick(0.02 + RETRY_S + 0.01) == [Request(GCS, 1, MISSION, True)]
    assert store.count(MISSION) == 0


def test_nan_coordinates_are_refused_and_nothing_is_stored() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    upload(p, [wp(), wp()])
    before = store.items[MISSION]
    p.handle_count(1.0, GCS, 2, MISSION)
    out = p.handle_item(1.0, GCS, 0, wp(alt=math.nan), False, MISSION, True)
    assert acks(out) == [mavlink.MAV_MISSION_INVALID_PARAM7]
    assert p.state is State.IDLE
    p.handle_count(2.0, GCS, 1, MISSION)
    out = p.handle_item(2.0, GCS, 0, wp(lat=math.nan), False, MISSION, False)
    assert acks(out) == [mavlink.MAV_MISSION_INVALID_PARAM5_X]
    assert store.items[MISSION] == before


def test_abandoned_upload_times_out_with_retries_on_vehicle_time() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    upload(p, [wp()])
    before = store.items[MISSION]
    p.handle_count(10.0, GCS, 4, MISSION)
    p.handle_item(10.0, GCS, 0, wp(1.0), False, MISSION, True)
    p.handle_item(10.0, GCS, 1, wp(2.0), False, MISSION, True)
    t, resent, texts = 10.0, 0, []
    while p.state is not State.IDLE and t < 20.0:
        t += 0.004
        for o in p.tick(t):
            resent += isinstance(o, Request) and o.seq == 2
            if isinstance(o, Text):
                texts.append(o.text)
    assert texts == ["Operation timeout"]
    assert TIMEOUT_S <= t - 10.0 < TIMEOUT_S + 0.01
    assert resent >= int(TIMEOUT_S / RETRY_S) - 2  # asked again every 0.25 s
    assert store.items[MISSION] == before


def test_second_upload_during_one() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    p.handle_count(0.0, GCS, 3, MISSION)
    # the same client again before any item: its request was lost, asked again
    assert p.handle_count(0.1, GCS, 3, MISSION) == [Request(GCS, 0, MISSION, True)]
    p.handle_item(0.2, GCS, 0, wp(), False, MISSION, True)
    # the same client again mid-way: busy, the transfer goes on
    assert acks(p.handle_count(0.3, GCS, 2, MISSION)) == [mavlink.MAV_MISSION_ERROR]
    # another client: refused, the transfer goes on
    assert acks(p.handle_count(0.3, OTHER, 1, MISSION)) == [mavlink.MAV_MISSION_ERROR]
    assert p.state is State.GETLIST
    p.handle_item(0.4, GCS, 1, wp(), False, MISSION, True)
    out = p.handle_item(0.5, GCS, 2, wp(), False, MISSION, True)
    assert acks(out) == [mavlink.MAV_MISSION_ACCEPTED]
    assert store.count(MISSION) == 3


def test_cancel_fence_rules_clear_and_set_current() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    p.handle_count(0.0, GCS, 2, MISSION)
    p.handle_ack(0.1, GCS, mavlink.MAV_MISSION_OPERATION_CANCELLED, MISSION)
    assert p.state is State.IDLE
    # a fence item in a mission: error
    fence_pt = MissionItem(
        mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, REL, 2.0, 0, 0, 0, 47.0, 8.0, 0.0
    )
    assert acks(upload(p, [fence_pt])) == [mavlink.MAV_MISSION_ERROR]
    # a polygon of two vertices: error; of four: accepted
    assert acks(upload(p, [fence_pt, fence_pt], mtype=FENCE))[-1] == mavlink.MAV_MISSION_ERROR
    square = [MissionItem(fence_pt.command, REL, 4.0, 0, 0, 0, 47.0, 8.0, 0.0)] * 4
    assert acks(upload(p, square, mtype=FENCE))[-1] == mavlink.MAV_MISSION_ACCEPTED
    assert store.count(FENCE) == 4
    # unsupported frame and command
    assert acks(upload(p, [MissionItem(WP, mavlink.MAV_FRAME_LOCAL_NED)])) == [
        mavlink.MAV_MISSION_UNSUPPORTED_FRAME
    ]
    assert acks(upload(p, [MissionItem(31000, REL, x=47.0, y=8.0)])) == [mavlink.MAV_MISSION_UNSUPPORTED]
    upload(p, [wp(), wp(), wp()])
    assert p.handle_set_current(1.0, 2) == []
    assert store.current_seq == 2
    assert isinstance(p.handle_set_current(1.0, 3)[0], Text)
    assert acks(p.handle_clear_all(2.0, GCS, mavlink.MAV_MISSION_TYPE_ALL)) == [mavlink.MAV_MISSION_ACCEPTED]
    assert store.count(MISSION) == store.count(FENCE) == 0


def test_download_errors_and_timeout() -> None:
    store = PlanStore()
    p = MissionProtocol(store)
    upload(p, [wp(), wp()])
    p.handle_request_list(1.0, GCS, MISSION)
    assert isinstance(p.handle_request_list(1.0, OTHER, MISSION)[0], Text)  # busy
    p.handle_request(1.0, GCS, 0, MISSION, True)
    again = p.handle_request(1.1, GCS, 0, MISSION, True)  # the previous one again: resent
    assert isinstance(again[0], ItemOut)
    assert again[0].seq == 0
    assert acks(p.handle_request(1.2, GCS, 5, MISSION, True)) == [mavlink.MAV_MISSION_ERROR]
    assert p.state is State.IDLE
    p.handle_request_list(2.0, GCS, MISSION)
    assert [o.text for o in p.tick(2.0 + TIMEOUT_S + 0.01) if isinstance(o, Text)] == ["Operation timeout"]
