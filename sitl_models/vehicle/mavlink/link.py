"""One MAVLink endpoint over a UDP socket that the caller opened (injected, never opened here).

As PX4's ``mavlink start -u BIND -o REMOTE``: the vehicle sends to ``default_remote`` until a
valid message arrives, then to whoever sent last. Replies (acks, parameters, text) leave one frame
per datagram; the telemetry of a vehicle tick is queued and leaves in one datagram per link
(``queue`` / ``flush``, split at frame boundaries beyond ``MAX_DATAGRAM``), as MAVLink over UDP
allows and every MAVLink parser reads; PX4 sends one frame per datagram. Each datagram received
is parsed on its own (a frame cut short at the end of a datagram is counted as truncated and
discarded, never glued onto the next datagram): a datagram of good MAVLink 2 frames only is
decoded lean (:mod:`mavlink_dialect.lean_decode`: the motor commands and TIMESYNC answers of
every tick), anything else by pymavlink's parser, which counts each reject by its reason.
Everything dropped is counted by reason in ``counters`` and logged (first few of each kind, then
every 1000th).

MAVLink 2 signing (``signing``, a :class:`mavlink_dialect.signing.LinkSigning`): every frame sent
is signed with the link's key, link id and timestamp; an incoming frame is used only if the
signing's policy accepts it (a valid, fresh signature; unsigned only on a link that accepts unsigned
traffic, or RADIO_STATUS / ADSB_VEHICLE / COLLISION as PX4). Rejected frames are counted by reason
in ``signing.stats`` and in ``counters["signature_rejected"]``. The link sends to whoever sent the
last frame it accepted, never to the sender of a rejected or exempt frame (an unsigned HEARTBEAT
cannot steer the vehicle's telemetry away from its GCS).
"""

from __future__ import annotations

import logging
import socket
from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.lean_decode import lean, split_frames
from mavlink_dialect.signing import LinkSigning, Verdict

from .frames import packer

log = logging.getLogger("shapeshifter.sitl.link")

Address = tuple[str, int]
MAX_DATAGRAM = 1472  # bytes of frames per datagram (an Ethernet MTU's UDP payload)


def _split(data: bytes) -> list[bytes]:
    """Unsigned MAVLink 2 frames laid end to end, one by one (length: 12 + the payload's)."""
    out, i = [], 0
    while i < len(data):
        n = 12 + data[i + 1]
        out.append(data[i : i + n])
        i += n
    return out


def _reason_kind(reason: str) -> str:
    r = reason.lower()
    if "crc" in r:
        return "bad_crc"
    if "signature" in r:
        return "bad_signature"
    if "prefix" in r:
        return "bad_prefix"
    if "length" in r:
        return "bad_length"
    return "malformed"


class UdpMavLink:
    """MAVLink over one bound UDP socket; ``receive`` drains it without blocking."""

    def __init__(
        self,
        sock: socket.socket,
        default_remote: Address | None,
        sysid: int,
        compid: int,
        name: str,
        signing: LinkSigning | None = None,
    ) -> None:
        self.sock = sock
        self.sock.setblocking(False)
        self.name = name
        self.default_remote = default_remote
        self.remote: Address | None = default_remote
        self.last_sender: Address | None = None
        self.counters: Counter[str] = Counter()
        self.signing = signing
        self._mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
        self._mav.robust_parsing = True  # no key in the codec: signatures are checked on raw frames
        self._pending: list[bytes] = []
        self._pending_count = 0
        self.seq_cell: NDArray[np.int64] = np.zeros(1, dtype=np.int64)
        self.sysid, self.compid = sysid, compid

    @property
    def seq(self) -> int:
        """The sequence number of the next frame sent (kept in ``seq_cell``)."""
        return int(self.seq_cell[0])

    @seq.setter
    def seq(self, value: int) -> None:
        self.seq_cell[0] = value % 256

    def attach_seq(self, cell: NDArray[np.int64]) -> None:
        """Keep the sequence number in ``cell`` (a one-element view the compiled telemetry numbers
        its frames from and advances); the value is kept."""
        cell[0] = self.seq_cell[0]
        self.seq_cell = cell

    def fileno(self) -> int:
        return self.sock.fileno()

    @property
    def local_port(self) -> int:
        return int(self.sock.getsockname()[1])

    def _count(self, kind: str, detail: str = "") -> None:
        self.counters[kind] += 1
        n = self.counters[kind]
        if n <= 3 or n % 1000 == 0:
            log.warning("%s: dropped (%s, #%d) %s", self.name, kind, n, detail)

    def _reset_parser(self) -> None:
        mav = self._mav
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2

    def receive(self, max_datagrams: int = 256) -> list[Any]:
        """Every valid message waiting on the socket (at most ``max_datagrams`` datagrams)."""
        out: list[Any] = []
        for _ in range(max_datagrams):
            try:
                data, addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionError:
                # ICMP port unreachable from an earlier send (nobody listening yet): harmless
                self.counters["icmp_unreachable"] += 1
                continue
            except OSError as exc:
                self._count("rx_error", str(exc))
                break
            self.counters["rx_datagrams"] += 1
            msgs = self._parse(data)
            if self.signing is not None:
                msgs, peer = self._authenticated(msgs)
            else:
                peer = bool(msgs)
            out += msgs
            if peer:
                self.last_sender = addr
                self.remote = addr
        return out

    def _authenticated(self, msgs: list[Any]) -> tuple[list[Any], bool]:
        """The messages the signing policy accepts, and whether one of them may make the sender
        our peer (a valid signature, or an unsigned frame on a link that accepts unsigned)."""
        assert self.signing is not None
        check = self.signing.check
        good = []
        peer = False
        for m in msgs:
            v = check(m.get_msgbuf())
            if v:
                good.append(m)
                peer = peer or v >= Verdict.UNSIGNED
            else:
                self.counters["signature_rejected"] += 1
        return good, peer

    def _parse(self, data: bytes) -> list[Any]:
        frames = split_frames(data)
        if frames is not None:  # only good MAVLink 2 frames (what the companion and MAVSDK send)
            try:
                good = [lean(data, a, b) or self._mav.decode(bytearray(data[a:b])) for _, a, b in frames]
            except Exception:  # pymavlink refusing a text message's payload: the slow path counts it
                return self._parse_slowly(data)
            self.counters["rx_messages"] += len(good)
            return good
        return self._parse_slowly(data)

    def _parse_slowly(self, data: bytes) -> list[Any]:
        """pymavlink's stream parser on one datagram, each reject counted by its reason."""
        try:
            parsed = self._mav.parse_buffer(data) or []
        except Exception as exc:  # pymavlink raises on a few malformed inputs even when robust
            self._reset_parser()
            self._count("malformed", repr(exc))
            return []
        if self._mav.buf_len() > 0:
            self._count("truncated", f"{self._mav.buf_len()} bytes left in datagram")
            self._reset_parser()
        good = []
        for m in parsed:
            t = m.get_type()
            if t == "BAD_DATA":
                self._count(_reason_kind(str(getattr(m, "reason", ""))), str(getattr(m, "reason", "")))
            elif t.startswith("UNKNOWN_"):
                self._count("unknown_id", t)
            else:
                self.counters["rx_messages"] += 1
                good.append(m)
        return good

    def send(self, msg: Any) -> None:
        """Pack with this link's sequence (and signature) and send to the current remote."""
        if self.remote is None:
            self.counters["tx_no_remote"] += 1
            return
        seq = self.seq
        self._mav.seq = seq
        buf = msg.pack(self._mav)
        self.seq = seq + 1
        self._transmit(buf)

    def send_values(self, msg_id: int, values: Sequence[Any]) -> None:
        """``send(mavlink_map[msg_id](*values))`` without the message object (``frames``): the same
        bytes and sequence, about a sixth of pymavlink's packing cost."""
        if self.remote is None:
            self.counters["tx_no_remote"] += 1
            return
        seq = self.seq
        buf = packer(msg_id).pack(values, seq, self.sysid, self.compid)
        self.seq = seq + 1
        self._transmit(buf)

    def _transmit(self, buf: bytes) -> None:
        assert self.remote is not None
        if self.signing is not None:
            signed = self.signing.sign(buf)
            if signed is None:
                self.counters["tx_unsignable"] += 1
                return
            buf = signed
        self._sendto(buf, 1)

    def queue(self, frames: bytes, count: int) -> None:
        """Frames to send with the next ``flush`` (one datagram: the tick's telemetry)."""
        if count:
            self._pending.append(frames)
            self._pending_count += count

    def queue_values(self, msg_id: int, values: Sequence[Any]) -> None:
        """``send_values`` into the queue (the link's sequence advances now)."""
        if self.remote is None:
            self.counters["tx_no_remote"] += 1
            return
        seq = self.seq
        self.queue(packer(msg_id).pack(values, seq, self.sysid, self.compid), 1)
        self.seq = seq + 1

    def flush(self) -> None:
        """Send what was queued: one datagram, or several split at frame boundaries beyond
        ``MAX_DATAGRAM`` bytes; each frame signed on a signing link."""
        if not self._pending:
            return
        data, count = b"".join(self._pending), self._pending_count
        self._pending.clear()
        self._pending_count = 0
        if self.remote is None:
            self.counters["tx_no_remote"] += count
            return
        if self.signing is None and len(data) <= MAX_DATAGRAM:
            self._sendto(data, count)
            return
        frames = _split(data)
        if self.signing is not None:
            signed = [self.signing.sign(f) for f in frames]
            self.counters["tx_unsignable"] += sum(f is None for f in signed)
            frames = [f for f in signed if f is not None]
        chunk: list[bytes] = []
        size = 0
        for f in frames:
            if chunk and size + len(f) > MAX_DATAGRAM:
                self._sendto(b"".join(chunk), len(chunk))
                chunk, size = [], 0
            chunk.append(f)
            size += len(f)
        if chunk:
            self._sendto(b"".join(chunk), len(chunk))

    def _sendto(self, data: bytes, count: int) -> None:
        assert self.remote is not None
        try:
            self.sock.sendto(data, self.remote)
            self.counters["tx_messages"] += count
            self.counters["tx_datagrams"] += 1
        except (BlockingIOError, InterruptedError):
            self.counters["tx_dropped_busy"] += count
        except OSError:
            self.counters["tx_error"] += count

    def send_all(self, msgs: Iterable[Any]) -> None:
        for m in msgs:
            self.send(m)

    def close(self) -> None:
        self.sock.close()
