"""MAVLink messages decoded from raw frames without pymavlink's per-message codec overhead.

pymavlink's ``MAVLink.decode`` costs ~15-45 us a message in Python (header unpacked from slices,
the CRC again, a message object of ~20 attributes). The processes' hot paths read 250 Hz
HIGHRES_IMU, TIMESYNC and motor commands from two Cobots; for those a message is a tuple:

* :func:`split_frames`: a datagram that is exactly a run of well-formed MAVLink 2 frames (start
  byte, length, a known message id, the CRC with its CRC_EXTRA as pymavlink checks it) gives
  their ``(msgid, start, end)``; anything else (MAVLink 1, junk, a bad CRC, a cut frame, an
  unknown id) gives None, and the caller parses that datagram the slow way, which counts each
  reject by its reason exactly as before.
* :func:`lean` decodes one frame's payload with the dialect's own ``struct.Struct`` (zero-padded
  where MAVLink 2 trimmed trailing zeros, cut at the format's size when it carries extensions
  this dialect does not know; arrays grouped into lists as pymavlink groups them) into a
  :class:`LeanMessage`: the fields by their names, with the values pymavlink's message object
  holds, and pymavlink's ``get_type``, ``get_msgId``, ``get_srcSystem``, ``get_srcComponent``,
  ``get_seq``, ``get_msgbuf`` and ``_header``. Messages with text (char) fields
  are left to pymavlink (:data:`LEAN_MSGIDS` has every other message of the dialect).

``tests/dialect/test_lean_decode.py`` checks every message of the dialect against pymavlink.
"""

from __future__ import annotations

import struct
from collections.abc import Callable
from operator import itemgetter
from typing import Any, ClassVar, NamedTuple

import fastcrc

from mavlink_dialect.generated import shapeshifter as d

_crc16 = fastcrc.crc16.mcrf4xx
_STX_V2 = 0xFD
_SIGNED = 0x01


class LeanHeader(NamedTuple):
    """pymavlink's ``MAVLink_header`` fields, as ``msg._header`` holds them."""

    msgId: int
    incompat_flags: int
    compat_flags: int
    mlen: int
    seq: int
    srcSystem: int
    srcComponent: int


class LeanMessage(tuple):  # type: ignore[type-arg]
    """A decoded message: its fields (pymavlink's order) then its header and raw frame."""

    __slots__ = ()
    _type = ""
    _msgid = 0
    fieldnames: ClassVar[list[str]] = []

    @property
    def _header(self) -> LeanHeader:
        return self[-2]  # type: ignore[no-any-return]

    def get_type(self) -> str:
        return self._type

    def get_msgId(self) -> int:
        return self._msgid

    def get_srcSystem(self) -> int:
        return self[-2].srcSystem  # type: ignore[no-any-return]

    def get_srcComponent(self) -> int:
        return self[-2].srcComponent  # type: ignore[no-any-return]

    def get_seq(self) -> int:
        return self[-2].seq  # type: ignore[no-any-return]

    def get_msgbuf(self) -> bytes:
        return self[-1]  # type: ignore[no-any-return]

    def get_fieldnames(self) -> list[str]:
        return self.fieldnames

    def to_dict(self) -> dict[str, Any]:
        return {"mavpackettype": self._type, **{k: getattr(self, k) for k in self.fieldnames}}

    def __repr__(self) -> str:
        return f"{self._type} {{{', '.join(f'{k} : {getattr(self, k)}' for k in self.fieldnames)}}}"


class _Kind:
    """One message type: its struct, how its wire-order values become pymavlink's fields."""

    __slots__ = ("arrange", "cls", "size", "unpack", "unpack_from")

    def __init__(self, mcls: Any) -> None:
        names: list[str] = list(mcls.fieldnames)
        ns: dict[str, Any] = {n: property(itemgetter(i)) for i, n in enumerate(names)}
        ns.update(__slots__=(), _type=mcls.msgname, _msgid=mcls.id, fieldnames=names)
        self.cls: type[LeanMessage] = type(mcls.msgname.lower(), (LeanMessage,), ns)
        u: struct.Struct = mcls.unpacker
        self.size = u.size
        self.unpack = u.unpack
        self.unpack_from = u.unpack_from
        self.arrange = _arrangement(list(mcls.orders), list(mcls.lengths))


def _arrangement(
    orders: list[int], lengths: list[int]
) -> Callable[[tuple[Any, ...]], tuple[Any, ...]] | None:
    """Wire-order values -> field order, as pymavlink's decode builds its ``tlist`` (None: as is)."""
    if sum(lengths) == len(lengths):  # no arrays
        if orders == list(range(len(orders))):
            return None
        get = itemgetter(*orders)
        return (lambda t: (get(t),)) if len(orders) == 1 else get  # type: ignore[no-any-return]
    starts = [sum(lengths[:k]) for k in range(len(lengths))]
    spans = [(starts[o], lengths[o]) for o in orders]

    def arrange(t: tuple[Any, ...]) -> tuple[Any, ...]:
        return tuple(t[s] if n == 1 else list(t[s : s + n]) for s, n in spans)

    return arrange


def _leanable(mcls: Any) -> bool:
    return not any("char" in ft for ft in mcls.fieldtypes)


_KINDS: dict[int, _Kind] = {m: _Kind(c) for m, c in d.mavlink_map.items() if _leanable(c)}
LEAN_MSGIDS = frozenset(_KINDS)
_CRC_EXTRA: dict[int, bytes] = {m: bytes((c.crc_extra,)) for m, c in d.mavlink_map.items()}


def lean(raw: bytes, start: int = 0, end: int | None = None) -> LeanMessage | None:
    """The message of the checked MAVLink 2 frame ``raw[start:end]`` (None: not in LEAN_MSGIDS)."""
    msgid = raw[start + 7] | raw[start + 8] << 8 | raw[start + 9] << 16
    kind = _KINDS.get(msgid)
    if kind is None:
        return None
    frame = raw if start == 0 and (end is None or end == len(raw)) else raw[start:end]
    plen = frame[1]
    if plen >= kind.size:
        values = kind.unpack_from(frame, 10)
    else:  # MAVLink 2 trimmed the trailing zero bytes: pad them back, as pymavlink does
        values = kind.unpack(frame[10 : 10 + plen] + bytes(kind.size - plen))
    if kind.arrange is not None:
        values = kind.arrange(values)
    header = LeanHeader(msgid, frame[2], frame[3], plen, frame[4], frame[5], frame[6])
    return tuple.__new__(kind.cls, (*values, header, frame))


def split_frames(data: bytes) -> list[tuple[int, int, int]] | None:
    """``(msgid, start, end)`` of each frame if ``data`` is only well-formed MAVLink 2 frames of
    known ids with good CRCs (signed ones included: the signature is the caller's to check)."""
    out: list[tuple[int, int, int]] = []
    n = len(data)
    i = 0
    crc_extra = _CRC_EXTRA
    while i < n:
        if data[i] != _STX_V2 or n - i < 12:
            return None
        plen = data[i + 1]
        crc_end = i + 10 + plen
        end = crc_end + 2 + (13 if data[i + 2] & _SIGNED else 0)
        if end > n:
            return None
        msgid = data[i + 7] | data[i + 8] << 8 | data[i + 9] << 16
        extra = crc_extra.get(msgid)
        if extra is None or _crc16(data[i + 1 : crc_end] + extra) != data[crc_end] | data[crc_end + 1] << 8:
            return None
        out.append((msgid, i, end))
        i = end
    return out
