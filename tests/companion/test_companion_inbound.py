"""The hot messages decoded from checked frames equal pymavlink's decode of the same bytes.

Frames packed by pymavlink (MAVLink 2: trailing zero bytes trimmed), with random values, all-zero
payloads (one byte left), NaN and infinities, the extension fields set, and a payload longer than
this dialect's format (an extension it does not know: pymavlink cuts it, and so does the decoder).
The TIMESYNC the companion packs by hand equals pymavlink's pack byte for byte.
"""

from __future__ import annotations

import math
import struct
from typing import Any

import fastcrc
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.bridge.framing import FrameSplitter
from companion.px4.inbound import HOT_MSGIDS, decode_hot
from companion.px4.messages import Encoder
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

VEH = new_codec(1, 1)
_SAMPLE_ARGS: dict[int, Any] = {
    d.MAVLINK_MSG_ID_HIGHRES_IMU: lambda v: VEH.highres_imu_encode(v.q, *v.floats(13), v.u16, v.u8),
    d.MAVLINK_MSG_ID_TIMESYNC: lambda v: VEH.timesync_encode(v.i64, v.i64b),
    d.MAVLINK_MSG_ID_ATTITUDE: lambda v: VEH.attitude_encode(v.u32, *v.floats(6)),
    d.MAVLINK_MSG_ID_LOCAL_POSITION_NED: lambda v: VEH.local_position_ned_encode(v.u32, *v.floats(6)),
    d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: lambda v: VEH.global_position_int_encode(
        v.u32, v.i32, -v.i32, v.i32 // 3, v.i32 // 7, v.i16, -v.i16, v.i16 // 2, v.u16
    ),
}


class _Values:
    def __init__(self, draw: Any) -> None:
        self._draw = draw
        self.q = draw(st.integers(0, 2**64 - 1))
        self.i64 = draw(st.integers(-(2**63), 2**63 - 1))
        self.i64b = draw(st.integers(-(2**63), 2**63 - 1))
        self.u32 = draw(st.integers(0, 2**32 - 1))
        self.i32 = draw(st.integers(-(2**31) + 1, 2**31 - 1))  # negated too: -i32 fits
        self.i16 = draw(st.integers(-(2**15) + 1, 2**15 - 1))
        self.u16 = draw(st.integers(0, 2**16 - 1))
        self.u8 = draw(st.integers(0, 255))

    def floats(self, n: int) -> list[float]:
        f32 = st.floats(width=32, allow_nan=True, allow_infinity=True) | st.just(0.0)
        return [float(self._draw(f32)) for _ in range(n)]


def _frame(raw: bytes) -> Any:
    frames = FrameSplitter().split(raw)
    assert len(frames) == 1
    return frames[0]


def _same(ours: Any, theirs: Any) -> None:
    assert ours.get_type() == theirs.get_type()
    assert ours.get_msgId() == theirs.get_msgId()
    for name in theirs.get_fieldnames():
        a, b = getattr(ours, name), getattr(theirs, name)
        assert type(a) is type(b), name
        assert a == b or (math.isnan(a) and math.isnan(b)), (name, a, b)


@settings(max_examples=60, deadline=None)
@given(st.data(), st.sampled_from(sorted(HOT_MSGIDS)))
def test_hot_messages_decode_as_pymavlink_does(data: Any, msgid: int) -> None:
    msg = _SAMPLE_ARGS[msgid](_Values(data.draw))
    raw = bytes(msg.pack(VEH))
    theirs = new_codec(0, 0).decode(bytearray(raw))
    _same(decode_hot(_frame(raw)), theirs)


def test_truncated_zero_payloads_and_an_unknown_extension() -> None:
    for build in _SAMPLE_ARGS.values():
        raw = bytes(build(_Values(lambda _strategy: 0)).pack(VEH))
        assert raw[1] == 1  # MAVLink 2 trimmed the payload to one byte
        _same(decode_hot(_frame(raw)), new_codec(0, 0).decode(bytearray(raw)))
    # HIGHRES_IMU with four bytes more than this dialect's format: cut, as pymavlink cuts them.
    cls = d.MAVLink_highres_imu_message
    payload = cls.unpacker.pack(7, *[1.5] * 13, 3, 9) + b"\x01\x02\x03\x04"
    body = bytes((0xFD, len(payload), 0, 0, 5, 1, 1)) + cls.id.to_bytes(3, "little") + payload
    crc = fastcrc.crc16.mcrf4xx(body[1:] + bytes((cls.crc_extra,)))
    raw = body + struct.pack("<H", crc)
    ours = decode_hot(_frame(raw))
    _same(ours, new_codec(0, 0).decode(bytearray(raw)))
    assert (ours.time_usec, ours.id, ours.fields_updated) == (7, 9, 3)


def test_other_messages_are_left_to_pymavlink() -> None:
    assert decode_hot(_frame(bytes(VEH.heartbeat_encode(2, 12, 0, 0, 4).pack(VEH)))) is None


@given(st.integers(0, 2**63 - 1), st.integers(-(2**63), 2**63 - 1))
def test_timesync_packed_by_hand_matches_pymavlink(tc1: int, ts1: int) -> None:
    enc = Encoder(191, 191)
    ref = new_codec(191, 191)
    for _ in range(2):
        theirs = bytes(ref.timesync_encode(tc1, ts1).pack(ref))
        ref.seq = (ref.seq + 1) % 256
        assert enc.timesync(tc1, ts1) == theirs
