"""MAVLink 2 message signing for the GCS link (``--key FILE``), on raw frames.

Signature block (13 bytes after the CRC): ``link_id`` (1), ``timestamp`` (6, little endian, units
of 10 us since 2015-01-01 00:00 UTC), ``signature`` = first 6 bytes of
``sha256(key + frame[: -6])`` -- the header (with incompat flag 0x01 set), payload, CRC, link id and
timestamp. Setting the flag changes the header, so a forwarded frame's CRC is recomputed.

Incoming frames: the timestamp of each stream (link id, sysid, compid) must increase; a new stream
is accepted if it is at most one minute behind our own timestamp (as pymavlink and PX4 do). Every
rejection is counted by reason.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable
from dataclasses import dataclass

from mavlink_dialect.signing_key import TICKS_PER_S, unix_to_mavlink_ts

from .framing import HEADER_LEN_V2, INCOMPAT_SIGNED, MSG_TABLE, SIGNATURE_LEN, STX_V2, Frame, frame_crc

ONE_MINUTE_TS = 60 * TICKS_PER_S


@dataclass(slots=True)
class SigningStats:
    signed_out: int = 0
    accepted: int = 0
    unsigned_in: int = 0
    bad_signature: int = 0
    replayed: int = 0
    unsignable_v1: int = 0

    def as_dict(self) -> dict[str, int]:
        return {
            "signed_out": self.signed_out,
            "accepted": self.accepted,
            "unsigned_in": self.unsigned_in,
            "bad_signature": self.bad_signature,
            "replayed": self.replayed,
            "unsignable_v1": self.unsignable_v1,
        }


class Signer:
    """Signs frames going out on one link and checks frames coming in on it."""

    def __init__(self, key: bytes, link_id: int = 0, unix_clock: Callable[[], float] = time.time) -> None:
        if len(key) != 32:
            raise ValueError("a MAVLink 2 signing key is 32 bytes")
        self.key = key
        self.link_id = link_id & 0xFF
        self._clock = unix_clock
        self._ts = 0
        self._streams: dict[tuple[int, int, int], int] = {}
        self.stats = SigningStats()

    def _next_ts(self) -> int:
        self._ts = max(self._ts + 1, unix_to_mavlink_ts(self._clock()))
        return self._ts

    def sign(self, raw: bytes) -> bytes | None:
        """The frame signed with our key (an old signature is replaced); None for MAVLink 1."""
        if not raw or raw[0] != STX_V2:
            self.stats.unsignable_v1 += 1
            return None
        plen = raw[1]
        msgid = raw[7] | (raw[8] << 8) | (raw[9] << 16)
        body = bytearray(raw[: HEADER_LEN_V2 + plen])
        body[2] |= INCOMPAT_SIGNED
        info = MSG_TABLE[msgid]
        crc = frame_crc(body, HEADER_LEN_V2, plen, info.crc_extra)
        body += bytes((crc & 0xFF, crc >> 8, self.link_id))
        body += self._next_ts().to_bytes(6, "little")
        body += hashlib.sha256(self.key + body).digest()[:6]
        self.stats.signed_out += 1
        return bytes(body)

    def verify(self, frame: Frame) -> bool:
        """True if ``frame`` carries a valid, fresh signature made with our key."""
        if not frame.signed:
            self.stats.unsigned_in += 1
            return False
        raw = frame.raw
        sig_block = raw[-SIGNATURE_LEN:]
        link_id = sig_block[0]
        ts = int.from_bytes(sig_block[1:7], "little")
        if hashlib.sha256(self.key + raw[:-6]).digest()[:6] != sig_block[7:]:
            self.stats.bad_signature += 1
            return False
        stream = (link_id, frame.sysid, frame.compid)
        last = self._streams.get(stream)
        now = max(self._ts, unix_to_mavlink_ts(self._clock()))
        if (last is not None and ts <= last) or (last is None and ts + ONE_MINUTE_TS < now):
            self.stats.replayed += 1
            return False
        self._streams[stream] = ts
        self._ts = max(self._ts, ts)
        self.stats.accepted += 1
        return True
