"""The GCS side of the MAVLink mission protocol, as QGroundControl and MAVSDK run it.

* upload: MISSION_COUNT -> the vehicle asks each item (MISSION_REQUEST_INT, or MISSION_REQUEST)
  -> MISSION_ITEM_INT -> its MISSION_ACK; a request for an earlier item is answered again.
* download: MISSION_REQUEST_LIST -> MISSION_COUNT -> MISSION_REQUEST_INT per item ->
  MISSION_ITEM_INT -> our MISSION_ACK ACCEPTED.
* clear: MISSION_CLEAR_ALL -> MISSION_ACK; set current: MISSION_SET_CURRENT -> MISSION_CURRENT.

Each step waits ``timeout_s`` (QGC: 1.5 s) for its answer and then sends its last message again,
at most ``retries`` times (QGC and MAVSDK: 5); the seconds are the vehicle's (its telemetry's
clock, ``vehicle_wait.VehicleTimer``), as the vehicle's own retry and protocol timeouts are, so a
lockstep SITL many times faster than real time does not give a transfer up between two of our
resends (against a real vehicle they are the wall's, as QGC counts). Then the transfer ends with
``MissionTimeoutError`` (an upload also tells the vehicle MISSION_ACK OPERATION_CANCELLED, as MAVSDK
does, and so does an upload interrupted by Ctrl-C). A MISSION_ACK that is not ACCEPTED ends it
with ``MissionRefusedError``, which names the MAV_MISSION_RESULT and the STATUSTEXT that explains
it. Answers are taken from the vehicle and from its companion, which answers in the vehicle's
name with compid MAV_COMP_ID_ONBOARD_COMPUTER when it refuses (docs/companion.md). Runs in the
caller's thread under the session's condition, which the I/O thread notifies every 2 ms at most; the
messages come from ``fleet.missions.inbox``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from gcs.fleet.mission_track import MissionRecord
from gcs.plan.items import MISSION, MISSION_TYPE_NAMES, MissionItem, from_wire
from mavlink_dialect.generated import shapeshifter as mavlink

from .vehicle_wait import POLL_S, VehicleTimer

if TYPE_CHECKING:
    from .session import GcsSession

TIMEOUT_S = 1.5
RETRIES = 5
REASON_WAIT_S = 0.15  # how long a refusal waits for the STATUSTEXT that explains it
AUTOPILOT = mavlink.MAV_COMP_ID_AUTOPILOT1
ONBOARD = mavlink.MAV_COMP_ID_ONBOARD_COMPUTER
_ACK = mavlink.MAVLINK_MSG_ID_MISSION_ACK
_REQUESTS = (mavlink.MAVLINK_MSG_ID_MISSION_REQUEST_INT, mavlink.MAVLINK_MSG_ID_MISSION_REQUEST)


def mission_result_name(result: int) -> str:
    entry = mavlink.enums["MAV_MISSION_RESULT"].get(result)
    return entry.name if entry is not None else f"MAV_MISSION_RESULT {result}"


class MissionTransferError(Exception):
    """A transfer that did not complete: which, with which vehicle, and why."""

    def __init__(self, operation: str, sysid: int, mission_type: int, reason: str) -> None:
        self.operation = operation
        self.sysid = sysid
        self.mission_type = mission_type
        self.reason = reason
        kind = MISSION_TYPE_NAMES.get(mission_type, str(mission_type))
        super().__init__(f"{kind} {operation} to Cobot {sysid}: {reason}")


class MissionRefusedError(MissionTransferError):
    """The vehicle (or its companion) answered MISSION_ACK with ``result`` (not ACCEPTED)."""

    def __init__(self, operation: str, sysid: int, mission_type: int, result: int, text: str) -> None:
        self.result = result
        self.text = text
        reason = mission_result_name(result) + (f" ({text})" if text else "")
        super().__init__(operation, sysid, mission_type, reason)


class MissionTimeoutError(MissionTransferError):
    """No answer after the last retry."""


class MissionProtocolError(MissionTransferError):
    """An answer the protocol does not allow (an item asked that does not exist, ...)."""


class _Exchange:
    """One transfer's view of the mission inbox: answers from one vehicle, in arrival order."""

    def __init__(
        self,
        session: GcsSession,
        sysid: int,
        mission_type: int,
        operation: str,
        timeout_s: float,
        retries: int,
    ) -> None:
        self.session = session
        self.sysid = sysid
        self.mission_type = mission_type
        self.operation = operation
        self.timeout_s = timeout_s
        self.retries = retries
        self.next_index = session.fleet.missions.count
        self.since_wall = time.time() - 0.05
        self.attempts = 0

    def send(self, msg: Any) -> None:
        self.attempts += 1
        self.session.send(msg, self.sysid)

    def _take(self, accept: Callable[[Any], bool]) -> Any | None:
        for rec in self.session.fleet.missions.since(self.next_index):
            self.next_index = rec.index + 1
            if self._from_vehicle(rec) and accept(rec.msg):
                return rec.msg
        return None

    def _from_vehicle(self, rec: MissionRecord) -> bool:
        return rec.sysid == self.sysid and rec.compid in (AUTOPILOT, ONBOARD)

    def _vehicle_time_s(self) -> float:
        track = self.session.fleet.cobots.get(self.sysid)
        return track.t_vehicle_s if track is not None else 0.0

    def wait(self, accept: Callable[[Any], bool], resend: Callable[[], Any] | None, what: str) -> Any:
        """The first answer ``accept`` takes; on each timeout ``resend()`` goes out again; a
        MISSION_ACK of this type that is not ACCEPTED raises MissionRefusedError."""
        cond = self.session.condition
        tries = 0
        timer = VehicleTimer(self._vehicle_time_s)

        def accept_or_refusal(msg: Any) -> bool:
            if msg._header.msgId == _ACK and msg.mission_type == self.mission_type:
                return msg.type != mavlink.MAV_MISSION_ACCEPTED or accept(msg)
            return accept(msg)

        with cond:
            while True:
                msg = self._take(accept_or_refusal)
                if msg is not None:
                    if msg._header.msgId == _ACK and msg.type != mavlink.MAV_MISSION_ACCEPTED:
                        raise self.refused(msg.type)
                    return msg
                if timer.update() < self.timeout_s:
                    cond.wait(POLL_S)
                    continue
                tries += 1
                if resend is None or tries > self.retries:
                    raise MissionTimeoutError(
                        self.operation,
                        self.sysid,
                        self.mission_type,
                        f"no {what} after {self.attempts} sends ({self.timeout_s:g} s of vehicle time each)",
                    )
                self.send(resend())
                timer.restart()

    def refused(self, result: int) -> MissionRefusedError:
        cond = self.session.condition
        cond.wait_for(lambda: self.session.texts_since(self.since_wall, self.sysid) != "", REASON_WAIT_S)
        return MissionRefusedError(
            self.operation,
            self.sysid,
            self.mission_type,
            result,
            self.session.texts_since(self.since_wall, self.sysid),
        )


def _is(mid: int, mission_type: int | None = None) -> Callable[[Any], bool]:
    def accept(msg: Any) -> bool:
        if msg._header.msgId != mid:
            return False
        return mission_type is None or msg.mission_type == mission_type

    return accept


def upload(
    session: GcsSession,
    sysid: int,
    items: tuple[MissionItem, ...],
    mission_type: int = MISSION,
    *,
    compid: int = AUTOPILOT,
    timeout_s: float = TIMEOUT_S,
    retries: int = RETRIES,
) -> None:
    """Upload ``items`` (replacing what the vehicle holds of that type); raises on failure."""
    codec = session.codec
    ex = _Exchange(session, sysid, mission_type, "upload", timeout_s, retries)
    count = len(items)

    def count_msg() -> Any:
        return codec.mission_count_encode(sysid, compid, count, mission_type)

    def item_msg(seq: int) -> Any:
        it = items[seq]
        x, y = it.wire_xy()
        return codec.mission_item_int_encode(
            sysid,
            compid,
            seq,
            it.frame,
            it.command,
            0,
            int(it.autocontinue),
            it.param1,
            it.param2,
            it.param3,
            it.param4,
            x,
            y,
            it.z,
            mission_type,
        )

    def request_or_ack(msg: Any) -> bool:
        mid = msg._header.msgId
        # An ACK of another list (a late copy of the mission's, say) is not this transfer's answer.
        return bool((mid in _REQUESTS or mid == _ACK) and msg.mission_type == mission_type)

    last_seq = -1  # the item sent last (-1: only the count so far): what a timeout resends
    sent_last = count == 0

    def resend() -> Any:
        return count_msg() if last_seq < 0 else item_msg(last_seq)

    with session.condition:
        ex.send(count_msg())
        while True:
            what = "MISSION_ACK" if sent_last else f"MISSION_REQUEST_INT {last_seq + 1}"
            try:
                msg = ex.wait(request_or_ack, resend, what)
            except (MissionTimeoutError, KeyboardInterrupt):  # given up, or Ctrl-C in the console
                cancel(session, sysid, mission_type, compid)
                raise
            if msg._header.msgId == _ACK:
                if not sent_last:
                    cancel(session, sysid, mission_type, compid)
                    raise MissionProtocolError(
                        "upload",
                        sysid,
                        mission_type,
                        f"MISSION_ACK ACCEPTED before item {count - 1} was sent",
                    )
                return
            seq = msg.seq
            if not 0 <= seq < count:
                cancel(session, sysid, mission_type, compid)
                raise MissionProtocolError(
                    "upload", sysid, mission_type, f"item {seq} asked, the plan has {count}"
                )
            ex.send(item_msg(seq))
            last_seq = seq
            sent_last = sent_last or seq == count - 1


def cancel(session: GcsSession, sysid: int, mission_type: int = MISSION, compid: int = AUTOPILOT) -> None:
    """Tell the vehicle a transfer is abandoned (MISSION_ACK OPERATION_CANCELLED)."""
    session.send(
        session.codec.mission_ack_encode(
            sysid, compid, mavlink.MAV_MISSION_OPERATION_CANCELLED, mission_type
        ),
        sysid,
    )


def download(
    session: GcsSession,
    sysid: int,
    mission_type: int = MISSION,
    *,
    compid: int = AUTOPILOT,
    timeout_s: float = TIMEOUT_S,
    retries: int = RETRIES,
) -> tuple[MissionItem, ...]:
    """The items the vehicle holds of ``mission_type``; raises on failure."""
    codec = session.codec
    ex = _Exchange(session, sysid, mission_type, "download", timeout_s, retries)

    def request_list() -> Any:
        return codec.mission_request_list_encode(sysid, compid, mission_type)

    with session.condition:
        ex.send(request_list())
        msg = ex.wait(_is(mavlink.MAVLINK_MSG_ID_MISSION_COUNT, mission_type), request_list, "MISSION_COUNT")
        count = msg.count
        items: list[MissionItem] = []
        for seq in range(count):

            def request(s: int = seq) -> Any:
                return codec.mission_request_int_encode(sysid, compid, s, mission_type)

            def the_item(m: Any, s: int = seq) -> bool:
                return _is(mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT, mission_type)(m) and m.seq == s

            ex.send(request())
            m = ex.wait(the_item, request, f"MISSION_ITEM_INT {seq}")
            items.append(
                from_wire(
                    m.command,
                    m.frame,
                    (m.param1, m.param2, m.param3, m.param4),
                    m.x,
                    m.y,
                    m.z,
                    m.autocontinue,
                )
            )
        session.send(
            codec.mission_ack_encode(sysid, compid, mavlink.MAV_MISSION_ACCEPTED, mission_type), sysid
        )
    return tuple(items)


def _send_and_wait(
    session: GcsSession,
    sysid: int,
    mission_type: int,
    operation: str,
    build: Callable[[], Any],
    answer: Callable[[Any], bool],
    what: str,
    timeout_s: float,
    retries: int,
) -> None:
    """One message and its answer: ``build()`` sent, again on each timeout, until ``answer``
    takes a reply (a refusal raises, as in every transfer)."""
    ex = _Exchange(session, sysid, mission_type, operation, timeout_s, retries)
    with session.condition:
        ex.send(build())
        ex.wait(answer, build, what)


def clear(
    session: GcsSession,
    sysid: int,
    mission_type: int = MISSION,
    *,
    compid: int = AUTOPILOT,
    timeout_s: float = TIMEOUT_S,
    retries: int = RETRIES,
) -> None:
    """MISSION_CLEAR_ALL of one type; raises on failure."""
    codec = session.codec
    _send_and_wait(
        session, sysid, mission_type, "clear",
        lambda: codec.mission_clear_all_encode(sysid, compid, mission_type),
        _is(_ACK, mission_type), "MISSION_ACK", timeout_s, retries,
    )  # fmt: skip


def set_current(
    session: GcsSession,
    sysid: int,
    seq: int,
    *,
    compid: int = AUTOPILOT,
    timeout_s: float = TIMEOUT_S,
    retries: int = RETRIES,
) -> None:
    """MISSION_SET_CURRENT ``seq``: done when MISSION_CURRENT reports it; raises on failure."""
    codec = session.codec

    def current(m: Any) -> bool:
        return bool(m._header.msgId == mavlink.MAVLINK_MSG_ID_MISSION_CURRENT and m.seq == seq)

    _send_and_wait(
        session, sysid, MISSION, "set current", lambda: codec.mission_set_current_encode(sysid, compid, seq),
        current, f"MISSION_CURRENT {seq}", timeout_s, retries,
    )  # fmt: skip
