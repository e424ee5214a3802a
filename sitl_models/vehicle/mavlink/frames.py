"""MAVLink 2 frames packed with ``struct``, byte for byte what pymavlink's ``pack`` gives.

The vehicle streams ~400 telemetry messages per Cobot per second of vehicle time; building a
pymavlink message object and packing it costs ~12 us, the payload's ``struct`` and the frame
around it ~2 us (docs/benchmarks.md). A ``FramePacker`` knows one message type from the dialect's
generated class (its ``struct``, the wire order of its fields, CRC_EXTRA) and packs the field
values given in the class's constructor order, with the link's sequence number and ids, so the
link can mix these frames with pymavlink's
(``tests/sitl/test_vehicle_frames.py``); signing is the link's, on the packed frame
(``mavlink_dialect.signing``).

Wire layout: ``FD len incompat compat seq sysid compid msgid[3] payload crc[2]``; trailing zero
bytes of the payload are trimmed (at least one byte stays); the X.25 CRC covers the frame after
the start byte and then CRC_EXTRA.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from operator import itemgetter
from typing import Any

import fastcrc

from mavlink_dialect.generated import shapeshifter as mavlink

_crc16 = fastcrc.crc16.mcrf4xx
_HEADER = struct.Struct("<BBBBBBBHB")


class FramePacker:
    """Frames of one message type; ``pack(values, ...)`` with ``values`` in constructor order."""

    __slots__ = ("_arrays", "_crc_extra", "_getter", "_msgid_hi", "_msgid_lo", "_plan", "_struct", "msgid")

    def __init__(self, cls: Any) -> None:
        self.msgid = int(cls.id)
        self._msgid_lo, self._msgid_hi = self.msgid & 0xFFFF, self.msgid >> 16
        self._crc_extra = bytes((cls.crc_extra,))
        self._struct: struct.Struct = cls.unpacker
        names: list[str] = list(cls.fieldnames)  # constructor order; fieldtypes follow it
        types = dict(zip(names, cls.fieldtypes, strict=True))
        plan = []
        for name, n in zip(cls.ordered_fieldnames, cls.array_lengths, strict=True):  # wire order
            char = types[name] == "char"  # char[n] packs as one bytes value
            plan.append((names.index(name), 0 if char else int(n)))
        self._plan = tuple(plan)
        self._arrays = any(n for _, n in plan)
        self._getter = itemgetter(*(i for i, _ in plan)) if len(plan) > 1 else None

    def payload(self, values: Sequence[Any]) -> bytes:
        """The untrimmed payload of the values in constructor order."""
        if self._arrays:
            flat: list[Any] = []
            for i, n in self._plan:
                if n:
                    flat.extend(values[i])
                else:
                    flat.append(values[i])
            return self._struct.pack(*flat)
        if self._getter is None:
            return self._struct.pack(values[0])
        return self._struct.pack(*self._getter(values))

    def pack(self, values: Sequence[Any], seq: int, sysid: int, compid: int) -> bytes:
        """The frame of these values with this sequence number and sender."""
        return frame(
            seq, sysid, compid, self._msgid_lo, self._msgid_hi, self._crc_extra, self.payload(values)
        )


def frame(
    seq: int, sysid: int, compid: int, msgid_lo: int, msgid_hi: int, crc_extra: bytes, payload: bytes
) -> bytes:
    """Wrap a payload as pymavlink's ``MAVLink_message._pack`` does (MAVLink 2, unsigned)."""
    body = payload.rstrip(b"\x00") or payload[:1]
    head = _HEADER.pack(0xFD, len(body), 0, 0, seq, sysid, compid, msgid_lo, msgid_hi)
    msg = head + body
    crc: int = _crc16(msg[1:] + crc_extra)
    return msg + bytes((crc & 0xFF, crc >> 8))


_PACKERS: dict[int, FramePacker] = {}


def packer(msgid: int) -> FramePacker:
    """The packer of a dialect message id (built once)."""
    p = _PACKERS.get(msgid)
    if p is None:
        p = _PACKERS[msgid] = FramePacker(mavlink.mavlink_map[msgid])
    return p
