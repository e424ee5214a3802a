"""One MAVLink endpoint over a UDP socket that the caller opened (injected, never opened here).

As PX4's ``mavlink start -u BIND -o REMOTE``: the vehicle sends to ``default_remote`` until a
valid message arrives, then to whoever sent last. Each datagram is parsed on its own (a frame
cut short at the end of a datagram is counted as truncated and discarded, never glued onto the
next datagram). Everything dropped is counted by reason in ``counters`` and logged (first few of
each kind, then every 1000th).

MAVLink 2 signing (``Signing``): outgoing frames are signed with the 32-byte key; incoming frames
must carry a valid signature except the ids in ``accept_unsigned`` (HEARTBEAT and RADIO_STATUS
by default, as PX4 accepts RADIO_STATUS unsigned: a GCS without the key is seen but cannot
command). Frames with a bad or missing signature are dropped and counted.
"""

from __future__ import annotations

import logging
import socket
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.signing_key import load_key, unix_to_mavlink_ts

log = logging.getLogger("shapeshifter.sitl.link")

Address = tuple[str, int]


@dataclass(frozen=True, slots=True)
class Signing:
    key: bytes
    link_id: int = 0
    accept_unsigned: frozenset[int] = field(
        default_factory=lambda: frozenset(
            {mavlink.MAVLINK_MSG_ID_HEARTBEAT, mavlink.MAVLINK_MSG_ID_RADIO_STATUS}
        )
    )

    def __post_init__(self) -> None:
        if len(self.key) != 32:
            raise ValueError(f"a MAVLink signing key has 32 bytes, got {len(self.key)}")


def read_key_file(path: str) -> bytes:
    """A key file holds 32 raw bytes, or 64 hexadecimal characters (whitespace ignored)."""
    return load_key(path)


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
        signing: Signing | None = None,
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
        self._mav.robust_parsing = True
        if signing is not None:
            sg = self._mav.signing
            sg.secret_key = signing.key
            sg.link_id = signing.link_id
            sg.sign_outgoing = True
            sg.timestamp = unix_to_mavlink_ts(time.time())
            accept = signing.accept_unsigned
            sg.allow_unsigned_callback = lambda _mav, msg_id: msg_id in accept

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
            for m in msgs:
                out.append(m)
            if msgs:
                self.last_sender = addr
                self.remote = addr
        return out

    def _parse(self, data: bytes) -> list[Any]:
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
        buf = msg.pack(self._mav)
        self._mav.seq = (self._mav.seq + 1) % 256
        try:
            self.sock.sendto(buf, self.remote)
            self.counters["tx_messages"] += 1
        except (BlockingIOError, InterruptedError):
            self.counters["tx_dropped_busy"] += 1
        except OSError:
            self.counters["tx_error"] += 1

    def send_all(self, msgs: Iterable[Any]) -> None:
        for m in msgs:
            self.send(m)

    def close(self) -> None:
        self.sock.close()
