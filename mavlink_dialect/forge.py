"""MAVLink frames forged byte by byte, and the mutations a fuzzer applies to them (pure, seeded).

:func:`frame` builds a MAVLink 1 or 2 frame of any message id, header and payload, with the CRC
the dialect expects (``crc_ok``) or a wrong one, signed or not: the valid frames every receiving
endpoint must take and the near-valid ones it must reject. :func:`random_frame` draws one from a
:class:`random.Random` (any message of the dialect, random payload bytes: every field value,
NaN and infinities included); :func:`mutate` applies one of the :data:`MUTATIONS` (bit flips,
truncation, a length field that lies, a bad CRC, a wrong magic byte, the signed flag set or
cleared, a huge datagram, frames glued to garbage, a payload changed and its CRC redone so that it
reaches the message handlers). Used by ``bench/fuzz.py`` and the tests' fuzz properties; no I/O.

Wire layout (MAVLink 2): ``FD len incompat compat seq sysid compid msgid[3] payload crc[2]
[signature 13]``; MAVLink 1: ``FE len seq sysid compid msgid payload crc[2]``. The CRC (X.25)
covers everything after the magic byte up to the payload's end, then the message's CRC_EXTRA.
"""

from __future__ import annotations

import random
import struct
from collections.abc import Callable
from typing import Any

from pymavlink.generator.mavcrc import x25crc

from .generated import shapeshifter as mavlink

STX_V2 = 0xFD
STX_V1 = 0xFE
INCOMPAT_SIGNED = 0x01
MESSAGE_IDS: tuple[int, ...] = tuple(sorted(mavlink.mavlink_map))
V1_MESSAGE_IDS: tuple[int, ...] = tuple(i for i in MESSAGE_IDS if i < 256)
SYSIDS = (1, 2, 191, 255)  # the Cobots, the companion, the GCS: most traffic comes from these


def crc_extra(msgid: int) -> int:
    """The message's CRC_EXTRA (0 for an id the dialect does not know)."""
    cls = mavlink.mavlink_map.get(msgid)
    return int(cls.crc_extra) if cls is not None else 0


def payload_len(msgid: int) -> int:
    """Full payload length of a message (extensions included)."""
    return int(mavlink.mavlink_map[msgid].unpacker.size)


def _crc(body: bytes, extra: int) -> int:
    c = x25crc(body)
    c.accumulate(bytes((extra,)))
    return int(c.crc)


def frame(
    msgid: int,
    payload: bytes,
    *,
    v1: bool = False,
    seq: int = 0,
    sysid: int = 1,
    compid: int = 1,
    signed: bool = False,
    crc_ok: bool = True,
    incompat: int = 0,
    compat: int = 0,
) -> bytes:
    """One frame as on the wire. ``signed`` appends a 13-byte signature block (link id, timestamp,
    zero signature: right in shape, wrong in value) and sets the incompat flag."""
    if v1:
        body = bytes((len(payload) & 0xFF, seq & 0xFF, sysid & 0xFF, compid & 0xFF, msgid & 0xFF)) + payload
        stx = STX_V1
        sig = b""
    else:
        flags = (incompat | (INCOMPAT_SIGNED if signed else 0)) & 0xFF
        head = bytes((len(payload) & 0xFF, flags, compat & 0xFF, seq & 0xFF, sysid & 0xFF, compid & 0xFF))
        body = head + struct.pack("<I", msgid & 0xFFFFFF)[:3] + payload
        stx = STX_V2
        sig = bytes((0,)) + struct.pack("<Q", 1)[:6] + bytes(6) if flags & INCOMPAT_SIGNED else b""
    crc = _crc(body, crc_extra(msgid))
    if not crc_ok:
        crc ^= 0x5A5A
    return bytes((stx,)) + body + struct.pack("<H", crc) + sig


def message_frame(msg: Any, seq: int = 0, sysid: int = 1, compid: int = 1) -> bytes:
    """A pymavlink message object packed as MAVLink 2 with these ids (a valid frame)."""
    mav = mavlink.MAVLink(None, srcSystem=sysid, srcComponent=compid)
    mav.seq = seq & 0xFF
    return bytes(msg.pack(mav))


def random_frame(rng: random.Random, *, v1: bool | None = None, sysid: int | None = None) -> bytes:
    """A frame of a random message of the dialect with a random payload and a valid CRC (MAVLink 2
    payloads cut to a random length, as trailing zeros are; ids and seq random unless given)."""
    use_v1 = rng.random() < 0.15 if v1 is None else v1
    msgid = rng.choice(V1_MESSAGE_IDS if use_v1 else MESSAGE_IDS)
    n = payload_len(msgid)
    payload = rng.randbytes(n)
    if not use_v1 and rng.random() < 0.3:
        payload = payload[: rng.randint(0, n)]
    return frame(
        msgid,
        payload,
        v1=use_v1,
        seq=rng.randrange(256),
        sysid=rng.randrange(256) if sysid is None else sysid,
        compid=rng.randrange(256),
    )


def _body_span(data: bytes) -> tuple[int, int] | None:
    """(payload start, payload length) of a frame at the start of ``data``, if it has a header."""
    if len(data) >= 12 and data[0] == STX_V2:
        return 10, min(data[1], len(data) - 12)
    if len(data) >= 8 and data[0] == STX_V1:
        return 6, min(data[1], len(data) - 8)
    return None


def _bit_flips(rng: random.Random, data: bytes) -> bytes:
    b = bytearray(data or b"\x00")
    for _ in range(rng.randint(1, 8)):
        i = rng.randrange(len(b))
        b[i] ^= 1 << rng.randrange(8)
    return bytes(b)


def _truncate(rng: random.Random, data: bytes) -> bytes:
    return data[: rng.randrange(len(data))] if data else data


def _length_lie(rng: random.Random, data: bytes) -> bytes:
    if len(data) < 2:
        return data
    b = bytearray(data)
    b[1] = rng.randrange(256)
    return bytes(b)


def _bad_crc(rng: random.Random, data: bytes) -> bytes:
    span = _body_span(data)
    if span is None:
        return _bit_flips(rng, data)
    start, n = span
    b = bytearray(data)
    i = start + n + rng.randrange(2)
    if i < len(b):
        b[i] ^= rng.randrange(1, 256)
    return bytes(b)


def _wrong_magic(rng: random.Random, data: bytes) -> bytes:
    if not data:
        return data
    magic = rng.choice((STX_V1, STX_V2, 0x55, 0x00, 0xFF, rng.randrange(256)))
    return bytes((magic,)) + data[1:]


def _signed_flag(rng: random.Random, data: bytes) -> bytes:
    if len(data) < 3 or data[0] != STX_V2:
        return _bit_flips(rng, data)
    b = bytearray(data)
    b[2] ^= INCOMPAT_SIGNED if rng.random() < 0.7 else rng.randrange(256)
    if rng.random() < 0.5:
        b += rng.randbytes(13)  # a signature block, or garbage where one would be
    return bytes(b)


def _huge(rng: random.Random, data: bytes) -> bytes:
    size = rng.choice((300, 4096, 65000))
    if rng.random() < 0.5:
        return rng.randbytes(size)
    reps = size // max(1, len(data)) + 1
    return (data * reps)[:size]


def _glued(rng: random.Random, data: bytes) -> bytes:
    parts = [data]
    for _ in range(rng.randint(1, 6)):
        r = rng.random()
        if r < 0.4:
            parts.append(random_frame(rng, sysid=rng.choice(SYSIDS)))
        elif r < 0.7:
            parts.append(rng.randbytes(rng.randint(1, 40)))
        else:
            parts.append(bytes((rng.choice((STX_V1, STX_V2)),)) + rng.randbytes(rng.randint(0, 20)))
    rng.shuffle(parts)
    return b"".join(parts)


def _payload_recrc(rng: random.Random, data: bytes) -> bytes:
    """Change payload bytes and redo the CRC: the frame passes every check and is decoded."""
    span = _body_span(data)
    if span is None:
        return random_frame(rng)
    start, n = span
    b = bytearray(data[: start + n])
    for _ in range(rng.randint(1, 6)):
        if n:
            i = start + rng.randrange(n)
            b[i] = rng.choice((0x00, 0xFF, 0x7F, 0x80, 0xC0, rng.randrange(256)))
    msgid = data[7] | data[8] << 8 | data[9] << 16 if data[0] == STX_V2 else data[5]
    crc = _crc(bytes(b[1:]), crc_extra(msgid))
    return bytes(b) + struct.pack("<H", crc) + data[start + n + 2 :]


def _random_bytes(rng: random.Random, data: bytes) -> bytes:
    return rng.randbytes(rng.randint(0, 300))


Mutation = Callable[[random.Random, bytes], bytes]
MUTATIONS: dict[str, Mutation] = {
    "bit_flips": _bit_flips,
    "truncate": _truncate,
    "length_lie": _length_lie,
    "bad_crc": _bad_crc,
    "wrong_magic": _wrong_magic,
    "signed_flag": _signed_flag,
    "huge": _huge,
    "glued": _glued,
    "payload_recrc": _payload_recrc,
    "random_bytes": _random_bytes,
}
# How often each is drawn: a CRC-valid payload change reaches the handlers, the rest the parsers.
WEIGHTS: dict[str, float] = {
    "bit_flips": 1.0,
    "truncate": 1.0,
    "length_lie": 1.0,
    "bad_crc": 0.5,
    "wrong_magic": 0.5,
    "signed_flag": 0.7,
    "huge": 0.05,
    "glued": 1.0,
    "payload_recrc": 4.0,
    "random_bytes": 0.3,
}
_NAMES = tuple(MUTATIONS)
_W = tuple(WEIGHTS[n] for n in _NAMES)


def mutate(rng: random.Random, data: bytes, name: str | None = None) -> bytes:
    """``data`` changed by one mutation (drawn by weight unless named)."""
    return MUTATIONS[name or rng.choices(_NAMES, _W)[0]](rng, data)


def fuzz_input(rng: random.Random, seeds: list[bytes] | None = None) -> bytes:
    """One datagram: a seed or a random valid frame (from one of :data:`SYSIDS` mostly), unchanged
    (10%) or mutated once or twice."""
    if seeds and rng.random() < 0.5:
        base = rng.choice(seeds)
    else:
        base = random_frame(rng, sysid=rng.choice(SYSIDS) if rng.random() < 0.8 else None)
    r = rng.random()
    if r < 0.1:
        return base
    out = mutate(rng, base)
    if r > 0.8:
        out = mutate(rng, out)
    return out
