"""Python-side round trips of the dialect through the parts the processes use: pymavlink's mavutil
over real UDP sockets (free ports), MAVLink 2 signing, and a .tlog read back by mavutil."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from vectors import Vector, f32, field_mismatches, load_vectors, pack_pymavlink

from mavlink_dialect import loader

VECTORS = load_vectors()
KEY = bytes(range(32))


def _on_wire(v: Vector) -> dict[str, Any]:
    return {k: ([f32(x) for x in val] if isinstance(val, list) and val and isinstance(val[0], float)
                else f32(val) if isinstance(val, float) else val) for k, val in v.fields.items()}


def _fields(msg: Any, v: Vector) -> dict[str, Any]:
    return {name: getattr(msg, name) for name in v.fields}


@pytest.fixture
def udp_pair() -> Iterator[tuple[Any, Any]]:
    """(receiver bound to a free port with udpin, sender with udpout to it)."""
    rx = loader.mavlink_connection("udpin:127.0.0.1:0", source_system=200, source_component=1)
    port = rx.port.getsockname()[1]
    tx = loader.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=1, source_component=1)
    try:
        yield rx, tx
    finally:
        tx.close()
        rx.close()


def test_every_vector_crosses_a_udp_link_unchanged(udp_pair: tuple[Any, Any]) -> None:
    rx, tx = udp_pair
    for v in VECTORS:
        frame = pack_pymavlink(v)
        tx.write(frame)
        msg = rx.recv_match(type=v.message, blocking=True, timeout=2.0)
        assert msg is not None, v.id
        assert bytes(msg.get_msgbuf()) == frame, v.id
        assert (msg.get_srcSystem(), msg.get_srcComponent(), msg.get_seq()) == (v.sysid, v.compid, v.seq)
        assert field_mismatches(_on_wire(v), _fields(msg, v)) == [], v.id


def test_signed_dialect_frames_pass_with_the_key_and_are_rejected_without(udp_pair: tuple[Any, Any]) -> None:
    rx, tx = udp_pair
    tx.setup_signing(KEY, sign_outgoing=True, link_id=3)
    rx.setup_signing(KEY, sign_outgoing=False)
    v = next(v for v in VECTORS if v.message == "SHAPESHIFTER_MOTOR_COMMAND")
    tx.mav.shapeshifter_motor_command_send(**v.fields)
    msg = rx.recv_match(type=v.message, blocking=True, timeout=2.0)
    assert msg is not None
    assert msg.get_signed()
    assert msg.get_link_id() == 3
    assert field_mismatches(_on_wire(v), _fields(msg, v)) == []
    assert rx.mav.signing.goodsig_count == 1

    rx.setup_signing(bytes(32), sign_outgoing=False)  # a different key
    tx.mav.shapeshifter_motor_command_send(**v.fields)
    assert rx.recv_match(type=v.message, blocking=True, timeout=0.5) is None
    assert rx.mav.signing.badsig_count == 1

    tx.disable_signing()  # unsigned frames are refused once signing is on (no allow callback)
    tx.mav.shapeshifter_motor_command_send(**v.fields)
    assert rx.recv_match(type=v.message, blocking=True, timeout=0.5) is None
    assert rx.mav.signing.goodsig_count == 1


def test_tlog_of_every_vector_reads_back_with_timestamps(tmp_path: Path) -> None:
    """.tlog = 8-byte big-endian microsecond timestamp + raw frame, as QGC and mavlogdump use."""
    path = tmp_path / "vectors.tlog"
    t0_us = 1_700_000_000_000_000
    with path.open("wb") as f:
        for i, v in enumerate(VECTORS):
            f.write(struct.pack(">Q", t0_us + 4000 * i) + pack_pymavlink(v))
    log = loader.mavlink_connection(str(path))
    got = []
    while (msg := log.recv_match(blocking=False)) is not None:
        if msg.get_type() != "BAD_DATA":
            got.append(msg)
    log.close()
    assert [m.get_type() for m in got] == [v.message for v in VECTORS]
    for i, (v, m) in enumerate(zip(VECTORS, got, strict=True)):
        assert m._timestamp == pytest.approx((t0_us + 4000 * i) * 1e-6, abs=1e-6)
        assert field_mismatches(_on_wire(v), _fields(m, v)) == [], v.id
