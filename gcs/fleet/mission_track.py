"""What the GCS knows of each vehicle's mission, rebuilt from the mission protocol's traffic.

Both directions pass through the fleet (the GCS's own frames are decoded from their bytes), so
the plan a vehicle holds is what the traffic shows: an upload (our MISSION_COUNT and
MISSION_ITEM_INTs to it) counts once the vehicle's MISSION_ACK ACCEPTED of that mission type
comes; a download (its MISSION_COUNT and MISSION_ITEM_INTs to us) once we send our MISSION_ACK
ACCEPTED; a MISSION_CLEAR_ALL acked ACCEPTED empties it. A replay of the tlog rebuilds the same.
Progress: MISSION_CURRENT (the item flown, the count, MISSION_STATE) and MISSION_ITEM_REACHED.

``inbox`` keeps the last mission messages addressed to us (``MissionRecord``, numbered as the
fleet's acks are) for the protocol client (``gcs/session/mission_protocol.py``), which waits on
them in the caller's thread.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from itertools import islice
from typing import Any

from gcs.plan.items import FENCE, MISSION, MISSION_TYPE_NAMES, MissionItem, from_wire
from mavlink_dialect.generated import shapeshifter as mavlink

from .events import Kind, Level

Note = tuple[int, Kind, Level, str]  # (sysid, kind, level, text): an event for the fleet to raise

INBOX_MSGIDS = frozenset(
    {
        mavlink.MAVLINK_MSG_ID_MISSION_REQUEST_INT,
        mavlink.MAVLINK_MSG_ID_MISSION_REQUEST,
        mavlink.MAVLINK_MSG_ID_MISSION_ACK,
        mavlink.MAVLINK_MSG_ID_MISSION_COUNT,
        mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT,
        mavlink.MAVLINK_MSG_ID_MISSION_CURRENT,
    }
)
PROGRESS_MSGIDS = frozenset(
    {mavlink.MAVLINK_MSG_ID_MISSION_CURRENT, mavlink.MAVLINK_MSG_ID_MISSION_ITEM_REACHED}
)
OUTGOING_MSGIDS = frozenset(
    {
        mavlink.MAVLINK_MSG_ID_MISSION_COUNT,
        mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT,
        mavlink.MAVLINK_MSG_ID_MISSION_ACK,
        mavlink.MAVLINK_MSG_ID_MISSION_CLEAR_ALL,
    }
)
MSGIDS = INBOX_MSGIDS | PROGRESS_MSGIDS


@dataclass(frozen=True, slots=True)
class MissionRecord:
    index: int
    t_wall_s: float
    sysid: int
    compid: int
    msg: Any


@dataclass(slots=True)
class MissionProgress:
    """One vehicle's mission as the GCS knows it."""

    plans: dict[int, tuple[MissionItem, ...]] = field(default_factory=dict)  # by MAV_MISSION_TYPE
    plan_version: int = 0  # +1 whenever a part of the plan changes (the view redraws it)
    current_seq: int = -1  # MISSION_CURRENT.seq
    total: int = 0  # MISSION_CURRENT.total (0: not reported)
    state: int = 0  # MISSION_CURRENT.mission_state (MISSION_STATE)
    reached: list[int] = field(default_factory=list)  # MISSION_ITEM_REACHED seqs, in order

    @property
    def last_reached(self) -> int:
        return self.reached[-1] if self.reached else -1

    def line(self) -> str:
        """``mission: 7 items, flying 3, reached 2`` (empty when no mission is known)."""
        n = len(self.plans.get(MISSION, ()))
        if n == 0:
            return ""
        done = self.last_reached == n - 1
        state = "complete" if done else f"flying {self.current_seq}"
        if not done and self.current_seq < 0:
            state = "not started"
        reached = f", reached {self.last_reached}" if self.reached and not done else ""
        fence = len(self.plans.get(FENCE, ()))
        return f"mission: {n} items, {state}{reached}" + (f"; fence: {fence} items" if fence else "")


@dataclass(slots=True)
class _Transfer:
    count: int
    items: dict[int, MissionItem] = field(default_factory=dict)
    clear: bool = False


def _item(msg: Any) -> MissionItem:
    return from_wire(
        msg.command,
        msg.frame,
        (msg.param1, msg.param2, msg.param3, msg.param4),
        msg.x,
        msg.y,
        msg.z,
        msg.autocontinue,
    )


class MissionTracks:
    """Every vehicle's ``MissionProgress`` and the transfers under way; ``inbox`` for the client."""

    def __init__(self, gcs_sysid: int) -> None:
        self.gcs_sysid = gcs_sysid
        self.vehicles: dict[int, MissionProgress] = {}
        self.inbox: deque[MissionRecord] = deque(maxlen=1024)
        self.count = 0  # records ever put in the inbox (the next one's index)
        self._uploads: dict[tuple[int, int], _Transfer] = {}  # (sysid, mission type)
        self._downloads: dict[tuple[int, int], _Transfer] = {}

    def progress(self, sysid: int) -> MissionProgress:
        p = self.vehicles.get(sysid)
        if p is None:
            p = self.vehicles[sysid] = MissionProgress()
        return p

    def get(self, sysid: int) -> MissionProgress:
        """What is known of ``sysid`` (an empty picture when nothing is), without recording it."""
        p = self.vehicles.get(sysid)
        return p if p is not None else MissionProgress()

    def since(self, index: int) -> list[MissionRecord]:
        """Records numbered ``index`` and later, oldest first (the inbox is in index order)."""
        inbox = self.inbox
        if not inbox:
            return []
        skip = max(0, index - inbox[0].index)
        return list(islice(inbox, skip, None))

    # -- the traffic -----------------------------------------------------------------------

    def outgoing(self, msg: Any, mid: int) -> list[Note]:
        """A mission message the GCS sent; the events it raises."""
        notes: list[Note] = []
        key = (msg.target_system, getattr(msg, "mission_type", MISSION))
        if mid == mavlink.MAVLINK_MSG_ID_MISSION_COUNT:
            self._uploads[key] = _Transfer(msg.count)
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_CLEAR_ALL:
            self._uploads[key] = _Transfer(0, clear=True)
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT:
            up = self._uploads.get(key)
            if up is not None and 0 <= msg.seq < up.count:
                up.items[msg.seq] = _item(msg)
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_ACK:
            down = self._downloads.pop(key, None)
            if down is not None and msg.type == mavlink.MAV_MISSION_ACCEPTED:
                text = self._commit(msg.target_system, key[1], down, "downloaded")
                if text:
                    notes.append((msg.target_system, Kind.MISSION, Level.INFO, text))
        return notes

    def incoming(self, msg: Any, mid: int, sysid: int, compid: int, t_wall_s: float) -> list[Note]:
        """A mission message from a vehicle (or from a companion answering for it); its events."""
        events: list[Note] = []
        target = getattr(msg, "target_system", 0)
        if mid in INBOX_MSGIDS and target in (0, self.gcs_sysid):
            self.inbox.append(MissionRecord(self.count, t_wall_s, sysid, compid, msg))
            self.count += 1
        key = (sysid, getattr(msg, "mission_type", MISSION))
        if mid == mavlink.MAVLINK_MSG_ID_MISSION_COUNT:
            self._downloads[key] = _Transfer(msg.count)
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT:
            down = self._downloads.get(key)
            if down is not None and 0 <= msg.seq < down.count:
                down.items[msg.seq] = _item(msg)
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_ACK:
            up = self._uploads.pop(key, None)
            if up is not None and msg.type == mavlink.MAV_MISSION_ACCEPTED:
                text = self._commit(sysid, key[1], up, "cleared" if up.clear else "uploaded")
                if text:
                    events.append((sysid, Kind.MISSION, Level.INFO, text))
            elif up is not None:
                name = mavlink.enums["MAV_MISSION_RESULT"].get(msg.type)
                label = name.name if name is not None else str(msg.type)
                events.append(
                    (
                        sysid,
                        Kind.REFUSAL,
                        Level.WARN,
                        f"{MISSION_TYPE_NAMES.get(key[1], key[1])} upload: {label}",
                    )
                )
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_CURRENT:
            p = self.progress(sysid)
            if msg.seq != p.current_seq and p.current_seq >= 0:
                events.append((sysid, Kind.MISSION, Level.INFO, f"mission item {msg.seq} is current"))
            p.current_seq = msg.seq
            p.total = msg.total
            p.state = msg.mission_state
        elif mid == mavlink.MAVLINK_MSG_ID_MISSION_ITEM_REACHED:
            p = self.progress(sysid)
            if not p.reached or p.reached[-1] != msg.seq:
                p.reached.append(msg.seq)
                label = ""
                items = p.plans.get(MISSION, ())
                if 0 <= msg.seq < len(items):
                    label = f" ({items[msg.seq].label})"
                events.append((sysid, Kind.MISSION, Level.INFO, f"mission item {msg.seq}{label} reached"))
        return events

    def _commit(self, sysid: int, mission_type: int, t: _Transfer, how: str) -> str:
        if len(t.items) != t.count:
            return ""
        p = self.progress(sysid)
        p.plans[mission_type] = tuple(t.items[i] for i in range(t.count))
        p.plan_version += 1
        if mission_type == MISSION:  # a new mission: nothing of it reached or completed yet
            p.reached.clear()
            p.state = 0
        return f"{MISSION_TYPE_NAMES.get(mission_type, mission_type)} {how}: {t.count} items"
