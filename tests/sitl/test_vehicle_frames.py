"""The vehicle's struct-packed frames equal pymavlink's byte for byte (for every message it streams
or answers with, on random field values) and use the link's sequence number."""

from __future__ import annotations

import struct
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from sitl_models.vehicle.mavlink.frames import packer
from sitl_models.vehicle.mavlink.telemetry import BUILDERS

IDS = sorted(
    {
        *BUILDERS,
        mavlink.MAVLINK_MSG_ID_TIMESYNC,
        mavlink.MAVLINK_MSG_ID_STATUSTEXT,
        mavlink.MAVLINK_MSG_ID_COMMAND_ACK,
        mavlink.MAVLINK_MSG_ID_PARAM_VALUE,
    }
)
_INTS = {
    "uint8_t": (0, 2**8 - 1), "int8_t": (-(2**7), 2**7 - 1), "uint16_t": (0, 2**16 - 1),
    "int16_t": (-(2**15), 2**15 - 1), "uint32_t": (0, 2**32 - 1), "int32_t": (-(2**31), 2**31 - 1),
    "uint64_t": (0, 2**64 - 1), "int64_t": (-(2**63), 2**63 - 1),
}  # fmt: skip


def _f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


def _field(ftype: str, n: int) -> st.SearchStrategy[Any]:
    if ftype == "char":
        return st.binary(max_size=n)
    if ftype in ("float", "double"):
        one = st.one_of(st.just(0.0), st.floats(allow_infinity=True, allow_nan=True, width=32))
        if ftype == "float":
            one = one.map(_f32)
    else:
        lo, hi = _INTS[ftype]
        one = st.one_of(st.just(0), st.integers(lo, hi))
    return st.lists(one, min_size=n, max_size=n) if n else one


def _values(cls: Any) -> st.SearchStrategy[tuple[Any, ...]]:
    types = dict(zip(cls.fieldnames, cls.fieldtypes, strict=True))  # constructor order
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))  # wire order
    return st.tuples(*(_field(types[name], lengths[name]) for name in cls.fieldnames))


@pytest.mark.parametrize("msgid", IDS, ids=[mavlink.mavlink_map[i].msgname for i in IDS])
def test_frame_equals_pymavlink(msgid: int) -> None:
    cls = mavlink.mavlink_map[msgid]
    fast, ref = new_codec(7, 1), new_codec(7, 1)
    p = packer(msgid)

    @settings(max_examples=60, deadline=None)
    @given(_values(cls), st.integers(0, 255))
    def check(values: tuple[Any, ...], seq: int) -> None:
        fast.seq = ref.seq = seq
        ours = p.pack(fast, values)
        theirs = bytes(cls(*values).pack(ref))
        assert ours == theirs

    check()


def test_all_zero_payload_keeps_one_byte() -> None:
    mav, ref = new_codec(7, 1), new_codec(7, 1)
    ours = packer(mavlink.MAVLINK_MSG_ID_TIMESYNC).pack(mav, (0, 0))
    assert ours == bytes(mavlink.MAVLink_timesync_message(0, 0).pack(ref))
    assert ours[1] == 1  # payload length
