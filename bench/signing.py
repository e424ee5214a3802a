#!/usr/bin/env python3
"""Cost of MAVLink 2 signing per frame: ours (mavlink_dialect.signing, raw frames) and pymavlink's
(the codec packing with ``sign_outgoing``, and decoding with a key), in the same run.

    .venv/bin/python bench/signing.py [--frames N]

Frames: HIGHRES_IMU (the companion's hot path) from sysid 1. ``sign_us``: an unsigned frame signed
(flag set, CRC again, SHA-256); ``resign_us``: a signed frame re-signed (what the companion does to
a forwarded frame); ``check_us``: a signed frame checked (signature and stream timestamp). The peer:
pymavlink packing the same message signed minus packing it unsigned (``pymavlink_sign_us``), and
decoding the signed frame with a key minus decoding it without (``pymavlink_check_us``). Best of 5
rounds each, microseconds per frame. Prints one JSON object as its last line.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mavlink_dialect.loader import new_codec  # noqa: E402
from mavlink_dialect.signing import LinkSigning, SigningState, Verdict  # noqa: E402
from mavlink_dialect.signing_key import unix_to_mavlink_ts  # noqa: E402

KEY = bytes(range(32))


def best_us(fn: Callable[[int], object], n: int, rounds: int = 5) -> float:
    best = float("inf")
    for _ in range(rounds):
        t0 = time.perf_counter()
        for i in range(n):
            fn(i)
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=20000, help="frames per round (default 20000)")
    n = ap.parse_args().frames

    tx = new_codec(1, 1)
    msg = tx.highres_imu_encode(
        123456, 0.1, 0.2, -9.8, 0.01, 0.02, 0.03, 0, 0, 0, 1000.0, 0, 0, 20.0, 0x1FF, 0
    )
    raw = bytes(msg.pack(tx))
    ours = LinkSigning(KEY, 1, SigningState())
    signed = ours.sign(raw)
    assert signed is not None
    frames = [ours.sign(raw) for _ in range(n)]
    sign_us = best_us(lambda _i: ours.sign(raw), n)
    resign_us = best_us(lambda _i: ours.sign(signed), n)

    def check_round() -> float:
        rx = LinkSigning(KEY, 0, SigningState())
        batch = [f for f in frames if f is not None]
        t0 = time.perf_counter()
        for f in batch:
            if rx.check(f) is not Verdict.SIGNED:
                raise SystemExit("a frame of ours was refused")
        return (time.perf_counter() - t0) / len(batch) * 1e6

    check_us = min(check_round() for _ in range(5))

    plain = new_codec(1, 1)
    keyed = new_codec(1, 1)
    keyed.signing.secret_key = KEY
    keyed.signing.sign_outgoing = True
    keyed.signing.timestamp = unix_to_mavlink_ts(time.time())
    pack_plain_us = best_us(lambda _i: msg.pack(plain), n)
    pack_signed_us = best_us(lambda _i: msg.pack(keyed), n)
    pm_frames = [bytes(msg.pack(keyed)) for _ in range(n)]

    def decode_round(with_key: bool) -> float:
        rx = new_codec(255, 190)
        if with_key:
            rx.signing.secret_key = KEY
            rx.signing.timestamp = unix_to_mavlink_ts(time.time())
        t0 = time.perf_counter()
        for f in pm_frames:
            rx.decode(bytearray(f))
        return (time.perf_counter() - t0) / len(pm_frames) * 1e6

    decode_plain_us = min(decode_round(False) for _ in range(5))
    decode_keyed_us = min(decode_round(True) for _ in range(5))
    out = {
        "frames": n,
        "frame_bytes": len(raw),
        "sign_us": round(sign_us, 3),
        "resign_us": round(resign_us, 3),
        "check_us": round(check_us, 3),
        "pymavlink_sign_us": round(pack_signed_us - pack_plain_us, 3),
        "pymavlink_check_us": round(decode_keyed_us - decode_plain_us, 3),
        "pymavlink_pack_us": round(pack_plain_us, 3),
        "pymavlink_decode_us": round(decode_plain_us, 3),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
