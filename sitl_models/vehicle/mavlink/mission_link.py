"""The mission manager's MAVLink face: MISSION_* messages in, the protocol's answers out, and the
progress PX4 streams (MISSION_CURRENT on every change and at 10 Hz, MISSION_ITEM_REACHED on every
new item reached and again up to 10 times at that rate, a DO_JUMP item again to the last transfer
partner each time the jump is taken, as ``MavlinkMissionManager::send``; the periodic ones go out
with the vehicle's other cold streams, ``due_at``).

Mission messages count only when addressed to this system exactly and to component 1, 190
(MISSION_PLANNER) or 0 (PX4's CHECK_SYSID_COMPID_MISSION); others are counted and dropped.
The transfer rules are in ``mission/protocol.py``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.mission.protocol import (
    Ack,
    Count,
    ItemOut,
    MissionProtocol,
    Out,
    Peer,
    Request,
    State,
    Text,
)
from sitl_models.vehicle.mission.store import GLOBAL_FRAMES, RELATIVE_FRAMES, MissionItem, PlanStore

if TYPE_CHECKING:
    from sitl_models.vehicle.vehicle import Vehicle

    from .link import UdpMavLink

MESSAGES = frozenset(
    (
        "MISSION_COUNT",
        "MISSION_ITEM",
        "MISSION_ITEM_INT",
        "MISSION_REQUEST",
        "MISSION_REQUEST_INT",
        "MISSION_REQUEST_LIST",
        "MISSION_ACK",
        "MISSION_CLEAR_ALL",
        "MISSION_SET_CURRENT",
    )
)
CURRENT_PERIOD_S = 0.1  # PX4's _slow_rate_limiter (10 Hz)
REACHED_REPEATS = 10
_CURRENT = mavlink.MAVLINK_MSG_ID_MISSION_CURRENT
_REACHED = mavlink.MAVLINK_MSG_ID_MISSION_ITEM_REACHED


def item_of(msg: Any, int_mode: bool) -> MissionItem:
    """A received MISSION_ITEM(_INT) as stored: global positions in degrees (x, y / 1e7 in INT)."""
    x, y = float(msg.x), float(msg.y)
    if int(msg.frame) in GLOBAL_FRAMES and int_mode:
        x, y = x * 1e-7, y * 1e-7
    return MissionItem(
        int(msg.command), int(msg.frame), float(msg.param1), float(msg.param2), float(msg.param3),
        float(msg.param4), x, y, float(msg.z), int(msg.autocontinue),
    )  # fmt: skip


def item_message(o: ItemOut, sysid_to: int, compid_to: int) -> Any:
    """PX4's format_mavlink_mission_item: global frames go out as the INT (or float) variant."""
    it = o.item
    frame = it.frame
    x: float = it.x
    y: float = it.y
    if it.is_global:
        rel = frame in RELATIVE_FRAMES
        if o.int_mode:
            frame = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT if rel else mavlink.MAV_FRAME_GLOBAL_INT
            x, y = round(it.x * 1e7), round(it.y * 1e7)
        else:
            frame = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT if rel else mavlink.MAV_FRAME_GLOBAL
    elif o.int_mode:
        x, y = round(it.x), round(it.y)
    args = (
        sysid_to, compid_to, o.seq, frame, it.command, 1 if o.current else 0, it.autocontinue,
        it.param1, it.param2, it.param3, it.param4,
    )  # fmt: skip
    if o.int_mode:
        return mavlink.MAVLink_mission_item_int_message(*args, int(x), int(y), it.z, o.mission_type)
    return mavlink.MAVLink_mission_item_message(*args, float(x), float(y), it.z, o.mission_type)


class MissionLink:
    """One vehicle's mission manager: the protocol on its links, the progress messages."""

    def __init__(self, store: PlanStore) -> None:
        self.store = store
        self.protocol = MissionProtocol(store)
        self._next_current_t = 0.0
        self._sent_current = -1
        self._sent_reached = -1
        self._reached_repeats = 0
        self._poked = True

    def poke(self) -> None:
        """Something to send may have changed (a message, the navigator's item): tick next time."""
        self._poked = True

    def due_at(self) -> float:
        """The vehicle time of the next ``tick`` that must run: now while a transfer runs or after a
        ``poke``; else none (the periodic MISSION_CURRENT rides on the ticks that send the other
        cold streams, at least 10 Hz by default, so it adds no datagram of its own)."""
        if self._poked or self.protocol.state is not State.IDLE:
            return -math.inf
        return math.inf

    def handle(self, v: Vehicle, t_type: str, msg: Any, link: UdpMavLink) -> None:
        if msg.target_system != v.sysid or msg.target_component not in (v.compid, 190, 0):
            v.counters["mission_wrong_target"] += 1
            return
        now = v.world.t_s
        p = self.protocol
        src = Peer(v.links.index(link), msg.get_srcSystem(), msg.get_srcComponent())
        mtype = int(getattr(msg, "mission_type", 0))
        out: list[Out]
        if t_type == "MISSION_COUNT":
            out = p.handle_count(now, src, int(msg.count), mtype)
        elif t_type in ("MISSION_ITEM", "MISSION_ITEM_INT"):
            int_mode = t_type == "MISSION_ITEM_INT"
            out = p.handle_item(
                now, src, int(msg.seq), item_of(msg, int_mode), bool(msg.current), mtype, int_mode
            )
        elif t_type in ("MISSION_REQUEST", "MISSION_REQUEST_INT"):
            out = p.handle_request(now, src, int(msg.seq), mtype, t_type == "MISSION_REQUEST_INT")
        elif t_type == "MISSION_REQUEST_LIST":
            out = p.handle_request_list(now, src, mtype)
        elif t_type == "MISSION_ACK":
            out = p.handle_ack(now, src, int(msg.type), mtype)
        elif t_type == "MISSION_CLEAR_ALL":
            out = p.handle_clear_all(now, src, mtype)
        else:  # MISSION_SET_CURRENT
            out = p.handle_set_current(now, int(msg.seq))
        v.counters[f"mission_rx_{t_type.lower()}"] += 1
        self._poked = True
        self._send(v, out)

    def _send(self, v: Vehicle, out: list[Out]) -> None:
        for o in out:
            if isinstance(o, Text):
                v.statustext(o.severity, o.text)
                continue
            link = v.links[o.to.link] if 0 <= o.to.link < len(v.links) else v.links[0]
            ts, tc = o.to.sysid, o.to.compid
            if isinstance(o, Ack):
                v.counters[f"mission_ack_{o.result}"] += 1
                link.send(mavlink.MAVLink_mission_ack_message(ts, tc, o.result, o.mission_type))
            elif isinstance(o, Count):
                link.send(mavlink.MAVLink_mission_count_message(ts, tc, o.count, o.mission_type))
            elif isinstance(o, Request):
                cls = (
                    mavlink.MAVLink_mission_request_int_message
                    if o.int_mode
                    else mavlink.MAVLink_mission_request_message
                )
                link.send(cls(ts, tc, o.seq, o.mission_type))
            else:
                link.send(item_message(o, ts, tc))

    def tick(
        self, v: Vehicle, seq_current: int, seq_reached: int, state: int, jumps: tuple[int, ...] = ()
    ) -> None:
        """Per vehicle tick: the protocol's retries and timeouts, the DO_JUMP items taken since
        the last tick (sent again), then the progress messages."""
        t = v.world.t_s
        self._poked = False
        out = self.protocol.tick(t)
        for seq in jumps:
            again = self.protocol.jump_changed(seq)
            v.counters["mission_jump_item_sent"] += len(again)
            out += again
        if out:
            self._send(v, out)
        count = self.store.count(0)
        total = count if count > 0 else 65535
        periodic = t >= self._next_current_t
        if seq_current != self._sent_current or periodic:
            self._sent_current = seq_current
            for lk in v.links:
                lk.queue_values(_CURRENT, (max(seq_current, 0), total, state, 0))
        if seq_reached != self._sent_reached:
            self._sent_reached = seq_reached
            self._reached_repeats = 0
            if count > 0 and seq_reached >= 0:
                for lk in v.links:
                    lk.queue_values(_REACHED, (seq_reached,))
        elif periodic and count > 0 and seq_reached >= 0 and self._reached_repeats < REACHED_REPEATS:
            self._reached_repeats += 1
            for lk in v.links:
                lk.queue_values(_REACHED, (seq_reached,))
        if periodic:
            self._next_current_t = t + CURRENT_PERIOD_S if math.isfinite(t) else 0.0
