"""Datagram to MAVLink messages, with every rejected byte counted (never fatal).

A datagram of good MAVLink 2 frames only (start byte, length, known id, CRC) is decoded lean
(:mod:`mavlink_dialect.lean_decode`: tuples with pymavlink's fields and header, ~5 us instead of
pymavlink's ~20-45 us a message), its text messages by pymavlink's frame decoder; any other
datagram goes through pymavlink's stream parser, which sorts out what is wrong with it.

Each UDP datagram holds whole frames (MAVLink over UDP never splits one across datagrams), so a
frame cut short at the end of a datagram is counted as ``truncated`` and the parser is reset
instead of gluing the rest onto the next datagram. Frames whose message id this dialect does not
know are counted as ``unknown_id`` (by id), frames with a bad CRC or garbage between frames as
``malformed``. With ``signing`` each decoded frame must pass its policy (raw frame checked:
signature, stream timestamp); a frame it rejects counts as ``signature_rejected`` (the reasons are
in ``signing.stats``).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.lean_decode import lean, split_frames
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning


@dataclass(slots=True)
class DecodeCounters:
    """What the decoder accepted and rejected since it started."""

    datagrams: int = 0
    messages: int = 0
    malformed: int = 0
    truncated: int = 0
    unknown_id: int = 0
    signature_rejected: int = 0  # unsigned, bad signature, replayed or stale while a key is set
    unknown_ids: Counter[int] = field(default_factory=Counter)

    @property
    def rejected(self) -> int:
        return self.malformed + self.truncated + self.unknown_id + self.signature_rejected


class FrameDecoder:
    """Turns raw datagrams (or tlog frames) into pymavlink message objects."""

    def __init__(self, signing: LinkSigning | None = None) -> None:
        self._codec: Any = new_codec()  # no key: signatures are checked on the raw frames
        self.signing = signing
        self.counters = DecodeCounters()

    def decode(self, datagram: bytes) -> list[Any]:
        """Valid messages in ``datagram``, in order; rejects are counted in ``counters``."""
        c = self.counters
        c.datagrams += 1
        codec = self._codec
        check = self.signing.check if self.signing is not None else None
        # Fast path: a datagram of good MAVLink 2 frames only (what PX4, the SITL and the
        # companion send): each frame decoded lean, text messages by the codec's frame decoder.
        frames = split_frames(datagram)
        if frames is not None:
            out: list[Any] = []
            for _, a, b in frames:
                if check is not None and not check(datagram[a:b]):
                    c.signature_rejected += 1
                    continue
                m = lean(datagram, a, b)
                if m is None:
                    try:
                        m = codec.decode(bytearray(datagram[a:b]))
                    except Exception:  # MAVError: a payload it cannot unpack
                        c.malformed += 1
                        continue
                out.append(m)
            c.messages += len(out)
            return out
        try:
            msgs = codec.parse_buffer(datagram)
        except Exception:  # pymavlink raises on some malformed input even in robust mode
            msgs = None
            c.malformed += 1
        out = []
        if msgs:
            for m in msgs:
                if isinstance(m, mavlink.MAVLink_unknown):
                    c.unknown_id += 1
                    c.unknown_ids[_frame_msgid(bytes(m.get_msgbuf()))] += 1
                elif isinstance(m, mavlink.MAVLink_bad_data):
                    c.malformed += 1
                elif check is not None and not check(m.get_msgbuf()):
                    c.signature_rejected += 1
                else:
                    out.append(m)
        if codec.buf_len() > 0:
            c.truncated += 1
            codec.buf = bytearray()
            codec.buf_index = 0
            codec.expected_length = mavlink.HEADER_LEN_V1 + 2
        c.messages += len(out)
        return out


def _frame_msgid(frame: bytes) -> int:
    """Message id from a raw frame's header (v2: 24 bits at bytes 7..9; v1: byte 5)."""
    if len(frame) >= 10 and frame[0] == mavlink.PROTOCOL_MARKER_V2:
        return frame[7] | frame[8] << 8 | frame[9] << 16
    if len(frame) >= 6:
        return frame[5]
    return -1
