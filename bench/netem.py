#!/usr/bin/env python3
"""What the fault-injection proxy itself adds: one-way latency and loss with no impairment.

    .venv/bin/python bench/netem.py [--rate-hz 1000] [--seconds 4] [--segments 4]

A sender thread sends 64-byte datagrams at ``--rate-hz`` (a Cobot link's order: 250 Hz IMU plus
telemetry and TIMESYNC) stamped with ``time.monotonic_ns``; a receiver thread stamps their
arrival. ``proxy_*``: through a ``shapeshifter netem`` process (no impairment); the peer in the
same run, ``direct_*``: the same sender to the same receiver without the proxy, in segments
alternating with the proxy's (``--segments`` each) so both see the same load.
``added_p50_ms``/``added_p99_ms``: proxy minus direct. ``proxy_lost``: datagrams sent that never
arrived (expected 0). Prints one JSON object last.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _segment(
    to: tuple[str, int], rx: socket.socket, rate_hz: float, seconds: float
) -> tuple[list[float], int]:
    """Latencies (ms) of the datagrams that arrived, and how many were sent."""
    n = int(rate_hz * seconds)
    arrived: dict[int, int] = {}
    done = threading.Event()

    def receive() -> None:
        rx.settimeout(0.05)
        while not done.is_set() or len(arrived) < n:
            try:
                data = rx.recv(2048)
            except TimeoutError:
                if done.is_set():
                    return
                continue
            arrived[int.from_bytes(data[:4], "big")] = time.monotonic_ns() - int.from_bytes(data[4:12], "big")

    t = threading.Thread(target=receive)
    t.start()
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    t0 = time.monotonic()
    for k in range(n):
        due = t0 + k / rate_hz
        while (now := time.monotonic()) < due:
            time.sleep(min(0.001, due - now))
        tx.sendto(k.to_bytes(4, "big") + time.monotonic_ns().to_bytes(8, "big") + bytes(52), to)
    time.sleep(0.2)  # the last datagrams' way (not a measurement: the receiver counts what came)
    done.set()
    t.join()
    tx.close()
    return [v * 1e-6 for v in arrived.values()], n


def _pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return round(s[min(len(s) - 1, int(q * len(s)))], 4) if s else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rate-hz", type=float, default=1000.0)
    ap.add_argument("--seconds", type=float, default=4.0, help="per segment")
    ap.add_argument("--segments", type=int, default=4)
    args = ap.parse_args()
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    rx.bind(("127.0.0.1", 0))
    target = rx.getsockname()
    proc = subprocess.Popen(
        [sys.executable, "-m", "shapeshifter.cli", "netem", "--listen", "127.0.0.1:0",
         "--target", f"{target[0]}:{target[1]}"],
        stdout=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline()
    host, _, port = line.split()[3].rpartition(":")
    listen = (host, int(port))
    proxy: list[float] = []
    direct: list[float] = []
    sent = {"proxy": 0, "direct": 0}
    try:
        for _ in range(args.segments):
            lat, n = _segment(listen, rx, args.rate_hz, args.seconds)
            proxy += lat
            sent["proxy"] += n
            lat, n = _segment(target, rx, args.rate_hz, args.seconds)
            direct += lat
            sent["direct"] += n
    finally:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=20)
    counters = json.loads(out.strip().splitlines()[-1])
    result = {
        "rate_hz": args.rate_hz,
        "seconds": args.seconds * args.segments,
        "load_1min": round(os.getloadavg()[0], 2),
        "proxy_p50_ms": _pct(proxy, 0.5),
        "proxy_p99_ms": _pct(proxy, 0.99),
        "proxy_mean_ms": round(statistics.fmean(proxy), 4),
        "direct_p50_ms": _pct(direct, 0.5),
        "direct_p99_ms": _pct(direct, 0.99),
        "added_p50_ms": round(_pct(proxy, 0.5) - _pct(direct, 0.5), 4),
        "added_p99_ms": round(_pct(proxy, 0.99) - _pct(direct, 0.99), 4),
        "proxy_lost": sent["proxy"] - len(proxy),
        "direct_lost": sent["direct"] - len(direct),
        "proxy_counters_up": counters["up"],
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
