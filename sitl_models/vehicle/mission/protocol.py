"""The MAVLink mission transfer state machine, as PX4's ``MavlinkMissionManager`` runs it.

Pure: every call carries the vehicle time and returns what to send (``Out`` values); the stored
plans (``store.PlanStore``) change only when an upload has received its last item, a count of 0
arrived, or a clear. One machine per vehicle, shared by its links (PX4 keeps one
``_transfer_in_progress`` for all its mavlink instances): a second client gets MAV_MISSION_ERROR.

States IDLE, SENDLIST (a download), GETLIST (an upload). Timeouts in vehicle time: during an
upload the request for the awaited item is sent again every ``RETRY_S`` (0.25 s,
MAVLINK_MISSION_RETRY_TIMEOUT_DEFAULT) since it was last sent; ``TIMEOUT_S`` (5 s,
MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT) after the last message received in a transfer the
machine says "Operation timeout" and goes idle, the stored plan untouched. The results for each
case are PX4's (mavlink_mission.cpp); docs/px4_emulation.md lists them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from mavlink_dialect.generated import shapeshifter as mavlink

from .store import FENCE, GLOBAL_FRAMES, MAX_COUNT, MISSION, RALLY, TYPES, MissionItem, PlanStore

RETRY_S = 0.25
TIMEOUT_S = 5.0

ACCEPTED = int(mavlink.MAV_MISSION_ACCEPTED)
ERROR = int(mavlink.MAV_MISSION_ERROR)
NO_SPACE = int(mavlink.MAV_MISSION_NO_SPACE)
UNSUPPORTED = int(mavlink.MAV_MISSION_UNSUPPORTED)
UNSUPPORTED_FRAME = int(mavlink.MAV_MISSION_UNSUPPORTED_FRAME)
INVALID = int(mavlink.MAV_MISSION_INVALID)
CANCELLED = int(mavlink.MAV_MISSION_OPERATION_CANCELLED)
SEV_CRITICAL = int(mavlink.MAV_SEVERITY_CRITICAL)
SEV_INFO = int(mavlink.MAV_SEVERITY_INFO)

_FENCE_CMDS = frozenset(
    (
        mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
        mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
        mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
    )
)
POLYGON_CMDS = frozenset(
    (mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
)
# parse_mavlink_mission_item: the commands PX4 takes with a global position ...
GLOBAL_CMDS = frozenset(
    (
        mavlink.MAV_CMD_NAV_WAYPOINT,
        mavlink.MAV_CMD_NAV_LOITER_UNLIM,
        mavlink.MAV_CMD_NAV_LOITER_TIME,
        mavlink.MAV_CMD_NAV_LAND,
        mavlink.MAV_CMD_NAV_TAKEOFF,
        mavlink.MAV_CMD_NAV_LOITER_TO_ALT,
        mavlink.MAV_CMD_DO_SET_ROI_LOCATION,
        mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT,
        mavlink.MAV_CMD_NAV_RALLY_POINT,
        *_FENCE_CMDS,
    )
)
# ... and without one (MAV_FRAME_MISSION)
MISSION_FRAME_CMDS = frozenset(
    (
        mavlink.MAV_CMD_DO_JUMP,
        mavlink.MAV_CMD_DO_CHANGE_SPEED,
        mavlink.MAV_CMD_DO_SET_HOME,
        mavlink.MAV_CMD_DO_LAND_START,
        mavlink.MAV_CMD_DO_TRIGGER_CONTROL,
        mavlink.MAV_CMD_DO_DIGICAM_CONTROL,
        mavlink.MAV_CMD_DO_MOUNT_CONFIGURE,
        mavlink.MAV_CMD_DO_MOUNT_CONTROL,
        mavlink.MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW,
        mavlink.MAV_CMD_IMAGE_START_CAPTURE,
        mavlink.MAV_CMD_IMAGE_STOP_CAPTURE,
        mavlink.MAV_CMD_VIDEO_START_CAPTURE,
        mavlink.MAV_CMD_VIDEO_STOP_CAPTURE,
        mavlink.MAV_CMD_DO_SET_CAM_TRIGG_DIST,
        mavlink.MAV_CMD_DO_SET_CAM_TRIGG_INTERVAL,
        mavlink.MAV_CMD_SET_CAMERA_MODE,
        mavlink.MAV_CMD_DO_VTOL_TRANSITION,
        mavlink.MAV_CMD_NAV_DELAY,
        mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
        mavlink.MAV_CMD_DO_SET_ROI_NONE,
        mavlink.MAV_CMD_CONDITION_DELAY,
        mavlink.MAV_CMD_CONDITION_DISTANCE,
    )
)


class State(Enum):
    IDLE = 0
    SENDLIST = 1
    GETLIST = 2


@dataclass(frozen=True, slots=True)
class Peer:
    link: int  # the vehicle's link it came on (replies go back on it)
    sysid: int
    compid: int


@dataclass(frozen=True, slots=True)
class Ack:
    to: Peer
    result: int
    mission_type: int


@dataclass(frozen=True, slots=True)
class Count:
    to: Peer
    count: int
    mission_type: int


@dataclass(frozen=True, slots=True)
class Request:
    to: Peer
    seq: int
    mission_type: int
    int_mode: bool


@dataclass(frozen=True, slots=True)
class ItemOut:
    to: Peer
    seq: int
    item: MissionItem
    current: bool
    mission_type: int
    int_mode: bool


@dataclass(frozen=True, slots=True)
class Text:
    severity: int
    text: str


Out = Ack | Count | Request | ItemOut | Text


def parse_item(item: MissionItem, mission_type: int) -> int:
    """PX4's checks of one received item (parse_mavlink_mission_item and the per-type checks):
    ACCEPTED or the MAV_MISSION_RESULT to answer. A non-finite or out-of-range position is
    refused with INVALID_PARAM5_X / 6_Y / 7 (PX4's parse copies it and leaves it to the
    navigator's feasibility check; here it never reaches the store)."""
    if item.frame in GLOBAL_FRAMES:
        if item.command not in GLOBAL_CMDS:
            return UNSUPPORTED
        if not (math.isfinite(item.x) and -90.0 <= item.x <= 90.0):
            return int(mavlink.MAV_MISSION_INVALID_PARAM5_X)
        if not (math.isfinite(item.y) and -180.0 <= item.y <= 180.0):
            return int(mavlink.MAV_MISSION_INVALID_PARAM6_Y)
        if not math.isfinite(item.z):
            return int(mavlink.MAV_MISSION_INVALID_PARAM7)
    elif item.frame == mavlink.MAV_FRAME_MISSION:
        if item.command not in MISSION_FRAME_CMDS:
            return UNSUPPORTED
    else:
        return UNSUPPORTED_FRAME
    if mission_type == MISSION and item.command in (*_FENCE_CMDS, mavlink.MAV_CMD_NAV_RALLY_POINT):
        return ERROR
    if mission_type == FENCE and item.command in POLYGON_CMDS and int(item.param1 + 0.5) < 3:
        return ERROR  # "Fence: too few vertices"
    return ACCEPTED


class MissionProtocol:
    """One vehicle's transfers (module doc). ``handle_*`` and ``tick`` return what to send."""

    def __init__(self, store: PlanStore) -> None:
        self.store = store
        self.state = State.IDLE
        self.partner = Peer(-1, 0, 0)
        self.mission_type = MISSION
        self.transfer_count = 0
        self.transfer_seq = 0
        self.transfer_current = -1
        self.int_mode = True
        self.items: list[MissionItem] = []
        self.last_sent_t = -math.inf
        self.last_recv_t = -math.inf
        self.counters: dict[str, int] = {}

    def _count(self, kind: str) -> None:
        self.counters[kind] = self.counters.get(kind, 0) + 1

    def _idle(self) -> None:
        self.state = State.IDLE
        self.items = []

    def _request(self, t: float) -> Request:
        self.last_sent_t = t
        return Request(self.partner, self.transfer_seq, self.mission_type, self.int_mode)

    # ---- upload ----------------------------------------------------------------------------
    def handle_count(self, t: float, src: Peer, count: int, mission_type: int) -> list[Out]:
        if self.state is State.IDLE:
            self.last_recv_t = t
            if mission_type not in TYPES:
                return [Ack(src, INVALID, mission_type)]
            self.partner, self.mission_type = src, mission_type
            if count > MAX_COUNT[mission_type]:
                self._count("upload_no_space")
                return [Ack(src, NO_SPACE, mission_type)]
            if count == 0:  # clears the list, stays idle
                self.store.commit(mission_type, [])
                self._count("upload_empty")
                self.transfer_seq = 0
                return [Ack(src, ACCEPTED, mission_type)]
            self.state = State.GETLIST
            self.transfer_count, self.transfer_seq, self.transfer_current = count, 0, -1
            self.items = []
            return [self._request(t)]
        if self.state is State.GETLIST:
            self.last_recv_t = t
            if src != self.partner:
                self._count("upload_refused_busy")
                return [Ack(src, ERROR, mission_type)]
            if self.transfer_seq == 0:  # our first request was lost: ask again
                return [self._request(t)]
            self._count("upload_refused_busy")
            return [Text(SEV_CRITICAL, "WPM: REJ. CMD: Busy"), Ack(self.partner, ERROR, self.mission_type)]
        self._count("upload_refused_busy")
        return [Text(SEV_CRITICAL, "WPM: IGN MISSION_COUNT: Busy"), Ack(src, ERROR, mission_type)]

    def handle_item(
        self,
        t: float,
        src: Peer,
        seq: int,
        item: MissionItem,
        current: bool,
        mission_type: int,
        int_mode: bool,
    ) -> list[Out]:
        if src != self.partner:
            return [Text(SEV_CRITICAL, "REJ. MIS ITEM: partner id mismatch")]
        self.int_mode = int_mode
        if mission_type != self.mission_type:
            return [Ack(self.partner, ERROR, self.mission_type)]
        if self.state is State.IDLE:
            if self.transfer_seq == seq + 1:  # the last item again: our ack was lost
                return [Ack(self.partner, ACCEPTED, self.mission_type)]
            return [
                Text(SEV_CRITICAL, "IGN MISSION_ITEM: No transfer"),
                Ack(self.partner, ERROR, self.mission_type),
            ]
        if self.state is State.SENDLIST:
            return [Text(SEV_CRITICAL, "IGN MISSION_ITEM: Busy"), Ack(self.partner, ERROR, self.mission_type)]
        self.last_recv_t = t
        if seq != self.transfer_seq:
            self._count("upload_item_out_of_sequence")
            return []  # ignored: the request is repeated on the retry timeout
        result = parse_item(item, mission_type)
        if result != ACCEPTED:
            self._count("upload_item_invalid")
            text = "IGN MISSION_ITEM: Invalid item" if result != ERROR else "Mission item refused"
            self._idle()
            return [Text(SEV_CRITICAL, f"{text} (seq {seq})"), Ack(self.partner, result, mission_type)]
        self.items.append(item)
        if current:
            self.transfer_current = seq
        self.transfer_seq = seq + 1
        if self.transfer_seq < self.transfer_count:
            return [self._request(t)]
        self.store.commit(mission_type, self.items, self.transfer_current)
        self._count(f"upload_{mission_type}_accepted")
        self._idle()
        return [Ack(self.partner, ACCEPTED, mission_type)]

    # ---- download --------------------------------------------------------------------------
    def handle_request_list(self, t: float, src: Peer, mission_type: int) -> list[Out]:
        if mission_type not in TYPES:
            return [Ack(src, INVALID, mission_type)]
        if self.state is State.SENDLIST and self.transfer_seq == self.transfer_count:
            self._idle()  # all sent, the final ack lost: a new download may start
        same = self.state is State.SENDLIST and mission_type == self.mission_type and src == self.partner
        if self.state is not State.IDLE and not same:
            return [Text(SEV_INFO, "Mission download request ignored, already active")]
        self.last_recv_t = t
        self.state = State.SENDLIST
        self.mission_type, self.partner = mission_type, src
        self.transfer_seq, self.transfer_count = 0, self.store.count(mission_type)
        self.last_sent_t = t
        return [Count(src, self.transfer_count, mission_type)]

    def handle_request(self, t: float, src: Peer, seq: int, mission_type: int, int_mode: bool) -> list[Out]:
        self.int_mode = int_mode
        if src != self.partner:
            return [Text(SEV_CRITICAL, "WPM: REJ. CMD: partner id mismatch")]
        if self.state is State.IDLE:
            return []  # PX4 ignores these silently
        if self.state is State.GETLIST:
            return [Text(SEV_CRITICAL, "WPM: REJ. CMD: Busy")]
        if mission_type != self.mission_type:
            return []
        self.last_recv_t = t
        if seq == self.transfer_seq and seq < self.transfer_count:
            self.transfer_seq += 1
        elif seq != self.transfer_seq - 1 or seq >= self.store.count(mission_type):
            self._idle()
            self._count("download_unexpected_request")
            return [
                Ack(self.partner, ERROR, mission_type),
                Text(SEV_CRITICAL, "WPM: REJ. CMD: Req. WP was unexpected"),
            ]
        items = self.store.items[mission_type]
        self.last_sent_t = t
        current = mission_type == MISSION and seq == self.store.current_seq
        return [ItemOut(self.partner, seq, items[seq], current, mission_type, int_mode)]

    def handle_ack(self, t: float, src: Peer, result: int, mission_type: int) -> list[Out]:
        if src != self.partner:
            return [Text(SEV_CRITICAL, "REJ. WP CMD: partner id mismatch")]
        if self.state is State.SENDLIST and mission_type == self.mission_type:
            self.last_recv_t = t
            self._idle()
            if result == ACCEPTED:
                self._count(f"download_{mission_type}_done")
        elif self.state is State.GETLIST and result == CANCELLED:
            self._count("upload_cancelled")
            self._idle()
        return []

    # ---- the rest --------------------------------------------------------------------------
    def handle_clear_all(self, t: float, src: Peer, mission_type: int) -> list[Out]:
        if self.state is not State.IDLE:
            return [Text(SEV_CRITICAL, "WPM: IGN CLEAR CMD: Busy")]
        self.last_recv_t = t
        if mission_type not in (*TYPES, mavlink.MAV_MISSION_TYPE_ALL):
            return [Ack(src, ERROR, mission_type)]
        self.store.clear(mission_type)
        return [Ack(src, ACCEPTED, mission_type)]

    def handle_set_current(self, t: float, seq: int) -> list[Out]:
        if self.state is not State.IDLE:
            return [Text(SEV_CRITICAL, "WPM: IGN WP CURR CMD: Busy")]
        if not 0 <= seq < self.store.count(MISSION):
            return [Text(SEV_CRITICAL, "WPM: WP CURR CMD: Not in list")]
        self.store.set_current(seq)
        return []

    def jump_changed(self, seq: int) -> list[Out]:
        """A DO_JUMP was taken: the item goes again to the last transfer partner, unless a
        transfer runs (PX4's send() on mission_result.item_do_jump_changed)."""
        if self.state is not State.IDLE or self.partner.link < 0 or not 0 <= seq < self.store.count(MISSION):
            return []
        self.mission_type = MISSION
        self._count("jump_item_sent")
        return [ItemOut(self.partner, seq, self.store.items[MISSION][seq], False, MISSION, self.int_mode)]

    def tick(self, t: float) -> list[Out]:
        """Retries and the protocol timeout (PX4's ``send``: the retry first)."""
        if (
            self.state is State.GETLIST
            and t - self.last_sent_t > RETRY_S
            and t - self.last_recv_t <= TIMEOUT_S
        ):
            self._count("upload_request_resent")
            return [self._request(t)]
        if self.state is not State.IDLE and t - self.last_recv_t > TIMEOUT_S:
            kind = "upload" if self.state is State.GETLIST else "download"
            self._count(f"{kind}_timeout")
            self._idle()
            return [Text(SEV_CRITICAL, "Operation timeout")]
        return []


__all__ = ["FENCE", "MISSION", "RALLY", "MissionProtocol", "Out", "Peer", "State", "parse_item"]
