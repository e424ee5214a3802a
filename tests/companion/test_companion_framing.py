"""The lean frame splitter: ids and targets from the header, CRC checked, bad input counted."""

from __future__ import annotations

import os
import random
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from companion.bridge.framing import FrameSplitter
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning, SigningState, Verdict

GCS = new_codec(255, 190)


def _cmd(target: int, comp: int = 1) -> bytes:
    return bytes(GCS.command_long_encode(target, comp, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(GCS))


def _attitude(codec: Any = None) -> bytes:
    mav = codec or new_codec(1, 1)
    return bytes(mav.attitude_encode(1000, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0).pack(mav))


def test_header_ids_and_targets() -> None:
    s = FrameSplitter()
    frames = s.split(_cmd(2, 1))
    assert len(frames) == 1
    f = frames[0]
    assert (f.sysid, f.compid, f.msgid, f.target_system, f.target_component) == (255, 190, 76, 2, 1)
    assert f.seq == 0
    assert not f.signed


def test_truncated_payload_targets_read_zero() -> None:
    """MAVLink 2 trims trailing zeros: COMMAND_LONG to (0, 0) loses its target bytes on the wire."""
    raw = _cmd(0, 0)
    f = FrameSplitter().split(raw)[0]
    assert f.payload_len < 33
    assert (f.target_system, f.target_component) == (0, 0)


def test_dialect_message_targets() -> None:
    mav = new_codec(191, 191)
    raw = bytes(mav.shapeshifter_motor_command_encode(2, 1, 123, 7, [1.0, 2.0, 3.0, 4.0], 1).pack(mav))
    f = FrameSplitter().split(raw)[0]
    assert (f.msgid, f.target_system, f.target_component) == (
        d.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND,
        2,
        1,
    )


def test_several_frames_junk_bad_crc_truncated_and_unknown() -> None:
    good = [_attitude(), _cmd(1), _attitude()]
    bad_crc = bytearray(_cmd(2))
    bad_crc[-1] ^= 0xFF
    unknown = bytearray(_attitude())
    unknown[7:10] = (54199).to_bytes(3, "little")
    data = b"\x00junk" + good[0] + bytes(bad_crc) + good[1] + bytes(unknown) + good[2] + good[0][:9]
    s = FrameSplitter()
    frames = s.split(data)
    assert [f.raw for f in frames] == good
    assert s.stats.junk_bytes == 5
    assert s.stats.bad_crc == 1
    assert s.stats.unknown_msgid == 1
    assert s.stats.truncated == 1
    assert s.stats.frames == 3


def test_mavlink1_frames() -> None:
    from pymavlink.dialects.v10 import common as v10

    mav = v10.MAVLink(None, srcSystem=3, srcComponent=1)
    raw = bytes(mav.heartbeat_encode(2, 12, 0, 0, 4).pack(mav))
    assert raw[0] == 0xFE
    f = FrameSplitter().split(raw)[0]
    assert (f.sysid, f.compid, f.msgid) == (3, 1, 0)


def test_signed_frames_split_with_their_signature() -> None:
    key = os.urandom(32)
    raw = LinkSigning(key, 0, SigningState()).sign(_cmd(2))
    assert raw is not None
    f = FrameSplitter().split(raw)[0]
    assert f.signed
    assert f.raw == raw
    assert LinkSigning(key, 1, SigningState()).check(f.raw) is Verdict.SIGNED


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=600))
def test_random_bytes_never_raise(data: bytes) -> None:
    s = FrameSplitter()
    s.split(data)
    s.feed(data)
    s.feed(data[::-1])


@settings(max_examples=100, deadline=None)
@given(st.lists(st.binary(max_size=30), min_size=1, max_size=6), st.integers(0, 2**31))
def test_stream_recovers_every_frame_between_junk(junks: list[bytes], seed: int) -> None:
    """Frames interleaved with junk, fed in random chunks, come out whole and in order."""
    rng = random.Random(seed)
    mav = new_codec(1, 1)
    frames = [_attitude(mav) for _ in junks]
    # Junk must not contain a start byte that swallows the next frame's beginning.
    clean = [j.replace(b"\xfd", b"").replace(b"\xfe", b"") for j in junks]
    stream = b"".join(j + f for j, f in zip(clean, frames, strict=True))
    s = FrameSplitter()
    got = []
    i = 0
    while i < len(stream):
        n = rng.randint(1, 40)
        got += [f.raw for f in s.feed(stream[i : i + n])]
        i += n
    assert got == frames
    assert s.stats.bad_crc == 0
