"""The hot messages from PX4 decoded straight from their checked frames, without pymavlink's codec.

The splitter (:mod:`companion.bridge.framing`) has already checked a frame's start byte, length and
CRC (with the message's CRC_EXTRA, as pymavlink's ``MAVLink.decode`` does); what is left of a
decode is the payload. For the messages the companion reads at the IMU rate (HIGHRES_IMU and
TIMESYNC: 250 Hz per Cobot) and the telemetry its views keep (ATTITUDE, LOCAL_POSITION_NED,
GLOBAL_POSITION_INT) :func:`decode_hot` unpacks the payload with the dialect's own
``struct.Struct`` (zero-padded when MAVLink 2 truncated its trailing zeros, cut at the format's
size when it carries extensions this dialect does not know, as pymavlink does) into a
:class:`HotMessage`: a named tuple of every field in wire order, the values exactly those of
pymavlink's message object, with its ``get_type()`` and the sender's ids. Every other message is
left to pymavlink (``None``). ~1 us instead of pymavlink's ~15-45 us per message (object,
header, CRC again).
"""

from __future__ import annotations

import struct
from collections import namedtuple
from typing import Any

from companion.bridge.framing import Frame
from mavlink_dialect.generated import shapeshifter as d

HOT_MSGIDS = frozenset(
    {
        d.MAVLINK_MSG_ID_HIGHRES_IMU,
        d.MAVLINK_MSG_ID_TIMESYNC,
        d.MAVLINK_MSG_ID_ATTITUDE,
        d.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
    }
)


class _HotBase:
    """What a decoded hot message answers besides its fields (pymavlink's names)."""

    __slots__ = ()
    _type = ""
    _msgid = 0

    def get_type(self) -> str:
        return self._type

    def get_msgId(self) -> int:
        return self._msgid


HotMessage = Any  # a per-message named tuple (fields in wire order) on _HotBase


class _Decoder:
    """One message type: its struct, and the named tuple its fields go in."""

    __slots__ = ("cls", "size", "unpack", "unpack_from")

    def __init__(self, msgid: int) -> None:
        mcls = d.mavlink_map[msgid]
        if sum(mcls.lengths) != len(mcls.lengths):
            raise ValueError(f"{mcls.msgname}: arrays are not decoded here")
        fields = namedtuple(f"{mcls.msgname}_fields", mcls.ordered_fieldnames)  # type: ignore[misc]
        self.cls = type(
            mcls.msgname.lower(),
            (fields, _HotBase),
            {"__slots__": (), "_type": mcls.msgname, "_msgid": msgid},
        )
        u: struct.Struct = mcls.unpacker
        self.size = u.size
        self.unpack = u.unpack
        self.unpack_from = u.unpack_from


_DECODERS: dict[int, _Decoder] = {m: _Decoder(m) for m in HOT_MSGIDS}


def decode_hot(frame: Frame) -> HotMessage | None:
    """The fields of ``frame`` (a checked frame) if it is one of :data:`HOT_MSGIDS`, else None."""
    dec = _DECODERS.get(frame.msgid)
    if dec is None:
        return None
    raw, ofs, plen = frame.raw, frame.payload_ofs, frame.payload_len
    if plen >= dec.size:
        values = dec.unpack_from(raw, ofs)
    else:  # MAVLink 2 trimmed the trailing zero bytes: pad them back, as pymavlink does
        values = dec.unpack(raw[ofs : ofs + plen] + bytes(dec.size - plen))
    return tuple.__new__(dec.cls, values)
