"""Lean MAVLink frame splitter: reads only what routing needs (header ids and the target bytes).

A frame is checked (start byte, length, CRC with the message's CRC_EXTRA) but its payload is not
decoded: the router learns ``sysid``, ``compid``, ``msgid`` and, for messages that carry them,
``target_system`` / ``target_component`` read straight from their byte offsets in the payload, as
mavlink-router does. MAVLink 2 truncates trailing zero bytes of a payload, so a target offset past
the payload's end reads 0 (broadcast).

Wire layout (MAVLink 2): ``FD len incompat compat seq sysid compid msgid[3] payload crc[2]
[signature 13]``; MAVLink 1: ``FE len seq sysid compid msgid payload crc[2]``. The CRC (X.25 /
MCRF4XX) covers everything after the start byte up to the payload's end, then CRC_EXTRA.

Bad input never raises: junk between frames, bad CRCs, truncated frames and unknown message ids are
counted in :class:`SplitStats` and skipped (unknown ids are dropped because their CRC cannot be
checked).
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass
from typing import NamedTuple

import fastcrc

from mavlink_dialect.generated import shapeshifter as _dialect

STX_V2 = 0xFD
STX_V1 = 0xFE
HEADER_LEN_V2 = 10
HEADER_LEN_V1 = 6
SIGNATURE_LEN = 13
INCOMPAT_SIGNED = 0x01
MAX_FRAME_LEN = HEADER_LEN_V2 + 255 + 2 + SIGNATURE_LEN

_crc16 = fastcrc.crc16.mcrf4xx


class MsgInfo(NamedTuple):
    """What routing needs to know about a message id: CRC_EXTRA and where its targets sit."""

    crc_extra: int
    target_system_ofs: int  # -1 if the message has no target_system
    target_component_ofs: int  # -1 if the message has no target_component


def _field_offsets(fmt: str, names: list[str]) -> dict[str, int]:
    tokens = re.findall(r"(\d*)([a-zA-Z])", fmt.lstrip("<"))
    if len(tokens) != len(names):
        raise ValueError(f"format {fmt!r} does not match fields {names}")
    offsets: dict[str, int] = {}
    pos = 0
    for name, (count, code) in zip(names, tokens, strict=True):
        offsets[name] = pos
        pos += struct.calcsize(f"<{count}{code}")
    return offsets


def build_msg_table() -> dict[int, MsgInfo]:
    """Message id -> :class:`MsgInfo` for every message of the generated dialect (common + ours)."""
    table: dict[int, MsgInfo] = {}
    for msgid, cls in _dialect.mavlink_map.items():
        offsets = _field_offsets(cls.unpacker.format, list(cls.ordered_fieldnames))
        table[msgid] = MsgInfo(
            cls.crc_extra, offsets.get("target_system", -1), offsets.get("target_component", -1)
        )
    return table


MSG_TABLE: dict[int, MsgInfo] = build_msg_table()


class Frame(NamedTuple):
    """One checked frame. ``raw`` is the whole frame as on the wire (signature included)."""

    sysid: int
    compid: int
    msgid: int
    target_system: int  # 0 = broadcast (or the message has no target)
    target_component: int
    raw: bytes
    payload_ofs: int  # index of the payload's first byte in ``raw``
    payload_len: int
    signed: bool

    @property
    def seq(self) -> int:
        """The sender's sequence number (one byte, wraps), for loss counting."""
        return self.raw[4] if self.raw[0] == STX_V2 else self.raw[2]

    @property
    def payload(self) -> bytes:
        return self.raw[self.payload_ofs : self.payload_ofs + self.payload_len]


@dataclass(slots=True)
class SplitStats:
    """Counters of what the splitter accepted and what it dropped (and why)."""

    frames: int = 0
    junk_bytes: int = 0
    bad_crc: int = 0
    truncated: int = 0
    unknown_msgid: int = 0

    @property
    def dropped_frames(self) -> int:
        """Frames seen but not accepted (junk bytes are counted apart, in bytes)."""
        return self.bad_crc + self.truncated + self.unknown_msgid

    def as_dict(self) -> dict[str, int]:
        return {
            "frames": self.frames,
            "junk_bytes": self.junk_bytes,
            "bad_crc": self.bad_crc,
            "truncated": self.truncated,
            "unknown_msgid": self.unknown_msgid,
        }


def _next_stx(buf: bytes, start: int) -> int:
    """Index of the next MAVLink start byte at or after ``start``, or len(buf)."""
    a = buf.find(b"\xfd", start)
    b = buf.find(b"\xfe", start)
    if a < 0:
        return b if b >= 0 else len(buf)
    if b < 0:
        return a
    return min(a, b)


class FrameSplitter:
    """Split bytes into checked frames. ``split`` for datagrams, ``feed`` for byte streams.

    A datagram's trailing partial frame is counted as truncated and dropped; a stream keeps it
    until more bytes arrive.
    """

    def __init__(self, table: dict[int, MsgInfo] | None = None) -> None:
        self.table = MSG_TABLE if table is None else table
        self.stats = SplitStats()
        self._carry = b""

    def split(self, data: bytes) -> list[Frame]:
        frames, _ = self._scan(data, final=True)
        return frames

    def feed(self, data: bytes) -> list[Frame]:
        buf = self._carry + data if self._carry else data
        frames, rest = self._scan(buf, final=False)
        self._carry = buf[rest:]
        return frames

    def _scan(self, buf: bytes, final: bool) -> tuple[list[Frame], int]:
        out: list[Frame] = []
        stats = self.stats
        table = self.table
        n = len(buf)
        i = 0
        while i < n:
            stx = buf[i]
            if stx not in (STX_V2, STX_V1):
                j = _next_stx(buf, i + 1)
                stats.junk_bytes += j - i
                i = j
                continue
            if stx == STX_V2:
                if n - i < HEADER_LEN_V2:
                    break
                plen = buf[i + 1]
                signed = bool(buf[i + 2] & INCOMPAT_SIGNED)
                hdr = HEADER_LEN_V2
                total = hdr + plen + 2 + (SIGNATURE_LEN if signed else 0)
                sysid = buf[i + 5]
                compid = buf[i + 6]
                msgid = buf[i + 7] | (buf[i + 8] << 8) | (buf[i + 9] << 16)
            else:
                if n - i < HEADER_LEN_V1:
                    break
                plen = buf[i + 1]
                signed = False
                hdr = HEADER_LEN_V1
                total = hdr + plen + 2
                sysid = buf[i + 3]
                compid = buf[i + 4]
                msgid = buf[i + 5]
            if n - i < total:
                break
            info = table.get(msgid)
            crc_end = i + hdr + plen
            if info is None:
                stats.unknown_msgid += 1
                i = _next_stx(buf, i + 1)
                continue
            crc = _crc16(bytes(buf[i + 1 : crc_end]) + bytes((info.crc_extra,)))
            if crc != buf[crc_end] | (buf[crc_end + 1] << 8):
                stats.bad_crc += 1
                i = _next_stx(buf, i + 1)
                continue
            ts_ofs = info.target_system_ofs
            tc_ofs = info.target_component_ofs
            tsys = buf[i + hdr + ts_ofs] if 0 <= ts_ofs < plen else 0
            tcomp = buf[i + hdr + tc_ofs] if 0 <= tc_ofs < plen else 0
            raw = buf if (i == 0 and total == n and isinstance(buf, bytes)) else bytes(buf[i : i + total])
            out.append(Frame(sysid, compid, msgid, tsys, tcomp, raw, hdr, plen, signed))
            stats.frames += 1
            i += total
        if i < n and final:
            stats.truncated += 1
            i = n
        return out, i


def frame_crc(raw: bytes | bytearray, header_len: int, payload_len: int, crc_extra: int) -> int:
    """The X.25 CRC of a frame as it would be stored after its payload."""
    return _crc16(bytes(raw[1 : header_len + payload_len]) + bytes((crc_extra,)))
