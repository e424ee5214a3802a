"""Lean decoding equals pymavlink's decode, for every message of the dialect it takes.

Each message type packed by pymavlink with random values of its field types (arrays, extensions,
NaN and infinities included), with all-zero values (MAVLink 2 trims the payload to one byte) and
signed; then a payload longer than the format (an extension this dialect does not know). The
splitter takes only runs of good frames and refuses everything else whole.
"""

from __future__ import annotations

import math
import random
import struct
from typing import Any

import fastcrc
import pytest

from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.lean_decode import LEAN_MSGIDS, lean, split_frames
from mavlink_dialect.loader import new_codec

_INT_RANGE = {
    "int8_t": (-(2**7), 2**7 - 1),
    "uint8_t": (0, 2**8 - 1),
    "int16_t": (-(2**15), 2**15 - 1),
    "uint16_t": (0, 2**16 - 1),
    "int32_t": (-(2**31), 2**31 - 1),
    "uint32_t": (0, 2**32 - 1),
    "int64_t": (-(2**63), 2**63 - 1),
    "uint64_t": (0, 2**64 - 1),
}
_SPECIAL = (0.0, -0.0, math.nan, math.inf, -math.inf, 1e-40, 3.4e38)


def _value(ftype: str, rng: random.Random, zero: bool) -> Any:
    if ftype in ("float", "double"):
        if zero:
            return 0.0
        x = rng.choice(_SPECIAL) if rng.random() < 0.2 else rng.uniform(-1e6, 1e6)
        return struct.unpack("<f", struct.pack("<f", x))[0] if ftype == "float" else x
    lo, hi = _INT_RANGE[ftype]
    return 0 if zero else rng.randint(lo, hi)


def _args(cls: Any, rng: random.Random, zero: bool = False) -> list[Any]:
    out = []
    for name, ftype in zip(cls.fieldnames, cls.fieldtypes, strict=True):
        n = cls.array_lengths[cls.ordered_fieldnames.index(name)]
        out.append([_value(ftype, rng, zero) for _ in range(n)] if n else _value(ftype, rng, zero))
    return out


def _eq(a: Any, b: Any) -> bool:
    """Equal, NaN equal to NaN (pymavlink's value is what the bytes hold)."""
    return bool(a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b)))


def _same(ours: Any, theirs: Any) -> None:
    assert ours is not None
    assert ours.get_type() == theirs.get_type()
    assert ours.get_msgId() == theirs.get_msgId()
    for k in ("srcSystem", "srcComponent", "seq", "msgId", "mlen", "incompat_flags", "compat_flags"):
        assert getattr(ours._header, k) == getattr(theirs._header, k), k
    assert (ours.get_srcSystem(), ours.get_srcComponent(), ours.get_seq()) == (
        theirs.get_srcSystem(),
        theirs.get_srcComponent(),
        theirs.get_seq(),
    )
    assert bytes(ours.get_msgbuf()) == bytes(theirs.get_msgbuf())
    assert ours.get_fieldnames() == theirs.get_fieldnames()
    for name in theirs.get_fieldnames():
        a, b = getattr(ours, name), getattr(theirs, name)
        assert type(a) is type(b), (theirs.get_type(), name, a, b)
        if isinstance(b, list):
            assert len(a) == len(b)
            assert all(_eq(x, y) for x, y in zip(a, b, strict=True)), (theirs.get_type(), name, a, b)
        else:
            assert _eq(a, b), (theirs.get_type(), name, a, b)


def test_the_lean_set_is_every_message_without_text() -> None:
    with_text = {m for m, c in d.mavlink_map.items() if any("char" in t for t in c.fieldtypes)}
    assert set(LEAN_MSGIDS) == set(d.mavlink_map) - with_text
    assert d.MAVLINK_MSG_ID_HIGHRES_IMU in LEAN_MSGIDS
    assert d.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND in LEAN_MSGIDS
    assert d.MAVLINK_MSG_ID_STATUSTEXT not in LEAN_MSGIDS


@pytest.mark.parametrize("msgid", sorted(LEAN_MSGIDS))
def test_every_message_decodes_as_pymavlink_does(msgid: int) -> None:
    cls = d.mavlink_map[msgid]
    rng = random.Random(msgid)
    enc = new_codec(7, 42)
    for k in range(4):
        args = _args(cls, rng, zero=k == 0)
        raw = bytes(cls(*args).pack(enc))
        enc.seq = (enc.seq + 1) % 256
        if k == 0:
            assert raw[1] <= 1 or cls.unpacker.size == raw[1]  # trimmed to one byte if all zero
        got = split_frames(raw)
        assert got == [(msgid, 0, len(raw))]
        _same(lean(raw), new_codec(0, 0).decode(bytearray(raw)))


def test_signed_frames_and_runs_of_frames() -> None:
    enc = new_codec(1, 1)
    enc.signing.secret_key = bytes(range(32))
    enc.signing.sign_outgoing = True
    enc.signing.link_id = 3
    enc.signing.timestamp = 123456
    imu = bytes(enc.highres_imu_encode(5, *[0.5] * 13, 7, 1).pack(enc))
    assert imu[2] & 1
    assert len(imu) == 12 + imu[1] + 13
    plain = new_codec(1, 1)
    ts = bytes(plain.timesync_encode(0, 99).pack(plain))
    text = bytes(plain.statustext_encode(6, b"hello").pack(plain))
    data = imu + ts + text
    frames = split_frames(data)
    assert frames == [
        (d.MAVLINK_MSG_ID_HIGHRES_IMU, 0, len(imu)),
        (d.MAVLINK_MSG_ID_TIMESYNC, len(imu), len(imu) + len(ts)),
        (d.MAVLINK_MSG_ID_STATUSTEXT, len(imu) + len(ts), len(data)),
    ]
    _same(lean(data, 0, len(imu)), new_codec(0, 0).decode(bytearray(imu)))
    _same(lean(data, len(imu), len(imu) + len(ts)), new_codec(0, 0).decode(bytearray(ts)))
    assert lean(data, len(imu) + len(ts), len(data)) is None  # text: pymavlink's


def test_an_unknown_extension_is_cut_as_pymavlink_cuts_it() -> None:
    cls = d.MAVLink_highres_imu_message
    payload = cls.unpacker.pack(7, *[1.5] * 13, 3, 9) + b"\x01\x02\x03\x04"
    body = bytes((0xFD, len(payload), 0, 0, 5, 1, 1)) + cls.id.to_bytes(3, "little") + payload
    raw = body + struct.pack("<H", fastcrc.crc16.mcrf4xx(body[1:] + bytes((cls.crc_extra,))))
    assert split_frames(raw) == [(cls.id, 0, len(raw))]
    ours = lean(raw)
    _same(ours, new_codec(0, 0).decode(bytearray(raw)))
    assert ours is not None
    assert (ours.time_usec, ours.id, ours.fields_updated) == (7, 9, 3)


def test_anything_but_good_mavlink2_frames_is_refused_whole() -> None:
    mav = new_codec(1, 1)
    good = bytes(mav.attitude_encode(1, 0.1, 0.2, 0.3, 0, 0, 0).pack(mav))
    bad_crc = bytearray(good)
    bad_crc[12] ^= 0x55
    unknown = bytearray(good)
    unknown[7:10] = (0xFF, 0xFF, 0x00)
    cases = {
        "bad crc": good + bytes(bad_crc),
        "cut": good + good[:-3],
        "junk between": good + b"\x00" + good,
        "unknown id": bytes(unknown),
        "too short": good[:8],
        "mavlink 1": bytes(mav.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(mav, force_mavlink1=True)),
    }
    for name, data in cases.items():
        assert split_frames(data) is None, name
    assert split_frames(b"") == []
