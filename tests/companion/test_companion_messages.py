"""The companion's frames: the hand-packed motor command equals pymavlink's, seq advances."""

from __future__ import annotations

import pytest

from companion.px4.messages import Encoder
from mavlink_dialect.loader import new_codec


@pytest.mark.parametrize(
    ("speeds", "zero"),
    [((0.0, 0.0, 0.0, 0.0), True), ((0.0, 0.0, 0.0, 0.0), False), ((12.5, 0.0, 800.25, 3.0), False)],
)
def test_motor_command_matches_pymavlink_byte_for_byte(speeds: tuple[float, ...], zero: bool) -> None:
    enc = Encoder(191, 191)
    ref = new_codec(191, 191)
    for k in range(3):
        ours = enc.motor_command(2, 1, 123456789 + k, 40 + k, speeds, zero)
        msg = ref.shapeshifter_motor_command_encode(
            2, 1, 123456789 + k, 40 + k, list(speeds), 1 if zero else 0
        )
        theirs = bytes(msg.pack(ref))
        ref.seq = (ref.seq + 1) % 256
        assert ours == theirs
        back = new_codec(0, 0).decode(bytearray(ours))
        assert list(back.rotor_speed) == pytest.approx(list(speeds))
        assert back.get_seq() == k


def test_sequence_numbers_advance_across_messages() -> None:
    enc = Encoder(191, 191)
    dec = new_codec(0, 0)
    seqs = [dec.decode(bytearray(enc.heartbeat())).get_seq() for _ in range(3)]
    seqs.append(dec.decode(bytearray(enc.motor_command(1, 1, 0, 0, (0.0,) * 4, False))).get_seq())
    seqs += [dec.decode(bytearray(f)).get_seq() for f in enc.statustext("x" * 120, 6)]
    assert seqs == list(range(len(seqs)))
    texts = [dec.decode(bytearray(f)).text for f in enc.statustext("y" * 100, 6)]
    assert "".join(texts) == "y" * 100
