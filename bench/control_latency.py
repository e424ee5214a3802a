#!/usr/bin/env python3
"""Rolling-loop latency of the companion: leading HIGHRES_IMU sent -> both motor commands received.

    .venv/bin/python bench/control_latency.py [--seconds 10]

The bench plays both Cobots (docked, armed, batteries fine) and the GCS over loopback UDP against
a real ``shapeshifter companion`` process. Once the companion has adopted the docked pair and a
ROLL_SETPOINT stream has it ROLLING, Cobot 1 (the leading IMU) streams HIGHRES_IMU at 500 Hz while
both links stay busy (Cobot 2 also streams HIGHRES_IMU at 500 Hz, both send ATTITUDE at 100 Hz,
GLOBAL_POSITION_INT at 50 Hz and LOCAL_POSITION_NED at 30 Hz). ``p50_ms``/``p99_ms``: the
issue's definition, IMU message received -> both motor commands sent, timed inside the companion
(from the read of the datagram batch that holds the leading HIGHRES_IMU to the return of the second
motor command's ``sendto``; ``--stats``). ``loopback_*``: from just before the bench's ``sendto`` of
the IMU to the arrival of the later of the two SHAPESHIFTER_MOTOR_COMMANDs stamped with its
time_usec (both ways through the kernel and the scheduler). The peer, measured the loopback way in
the same run: a bare Python relay that answers each IMU datagram with two datagrams.
Prints one JSON object last.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import platform
import select
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from companion.framing import FrameSplitter  # noqa: E402
from mavlink_dialect.generated import shapeshifter as d  # noqa: E402
from mavlink_dialect.loader import new_codec  # noqa: E402

PY = ROOT / ".venv" / "bin" / "python"
RELAY = r"""
import socket, sys
a = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); a.bind(("127.0.0.1", int(sys.argv[1])))
v1 = ("127.0.0.1", int(sys.argv[2])); v2 = ("127.0.0.1", int(sys.argv[3]))
while True:
    data, _ = a.recvfrom(65535)
    if data[7] == 105:  # HIGHRES_IMU: answer with two datagrams carrying the same bytes
        a.sendto(data, v1); a.sendto(data, v2)
"""


def free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = int(s.getsockname()[1])
    s.close()
    return port


def udp(port: int = 0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
    s.bind(("127.0.0.1", port))
    s.setblocking(False)
    return s


def pct(xs: list[float], q: float) -> float:
    ys = sorted(xs)
    return ys[min(len(ys) - 1, int(q * len(ys)))] if ys else float("nan")


class Vehicle:
    def __init__(self, sysid: int, dest: tuple[str, int]) -> None:
        self.sysid = sysid
        self.sock = udp()
        self.dest = dest
        self.mav = new_codec(sysid, 1)

    def send(self, name: str, *args: object) -> None:
        msg = getattr(self.mav, f"{name}_encode")(*args)
        self.sock.sendto(bytes(msg.pack(self.mav)), self.dest)

    def status(self, t_us: int) -> None:
        armed = d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | d.MAV_MODE_FLAG_SAFETY_ARMED
        self.send("heartbeat", d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4, armed, 6 << 16, d.MAV_STATE_ACTIVE)
        self.send("sys_status", 0, 0, 0, 0, 11000, 0, 80, 0, 0, 0, 0, 0, 0)
        self.send("extended_sys_state", 0, d.MAV_LANDED_STATE_ON_GROUND)
        self.send("shapeshifter_dock_status", t_us, [1, 1], [1, 1], [90.0, 90.0], 3 - self.sysid, 1,
                  1 if self.sysid == 2 else 0)  # fmt: skip

    def imu(self, t_us: int) -> float:
        msg = self.mav.highres_imu_encode(
            t_us, 0.0, 0.0, -1.35, 0.01, -0.5, 0.0, 0, 0, 0, 0, 0, 0, 0, 0x3F, 0
        )
        raw = bytes(msg.pack(self.mav))
        t = time.perf_counter()
        self.sock.sendto(raw, self.dest)
        return t


def run(
    seconds: float, v1: Vehicle, v2: Vehicle, gcs: socket.socket, gcs_dest: tuple[str, int] | None
) -> tuple[list[float], int]:
    """Stream for ``seconds``; returns the latencies [ms] of matched samples and the unmatched count."""
    period = 0.002
    sent: dict[int, float] = {}
    got: dict[int, list[float]] = {}
    splitters = {id(v1.sock): FrameSplitter(), id(v2.sock): FrameSplitter()}
    gmav = new_codec(255, 190)
    t0 = time.perf_counter()
    k = 0
    t_us = 10_000_000
    warm = int(1.0 / period)
    while True:
        now = time.perf_counter()
        if now - t0 >= seconds:
            break
        due = t0 + k * period
        if now >= due:
            t_us += 2000
            k += 1
            sent[t_us] = v1.imu(t_us)
            v2.imu(t_us)
            if k % 5 == 0:
                v1.send("attitude", t_us // 1000, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0)
                v2.send("attitude", t_us // 1000, 0.0, 0.1, 0.2, 0.0, 0.0, 0.0)
            if k % 10 == 0:
                for v in (v1, v2):
                    v.send("global_position_int", t_us // 1000, -145000000, -400000000, 200, 200, 0, 0, 0, 0)
            if k % 17 == 0:
                for v in (v1, v2):
                    v.send("local_position_ned", t_us // 1000, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0)
            if k % 50 == 0:
                v1.status(t_us)
                v2.status(t_us)
            if k % 100 == 0 and gcs_dest is not None:
                sp = gmav.shapeshifter_roll_setpoint_encode(191, 191, 0, 0.0, 1.0, 0.0)
                gcs.sendto(bytes(sp.pack(gmav)), gcs_dest)
            continue
        r, _, _ = select.select([v1.sock, v2.sock, gcs], [], [], max(0.0, due - time.perf_counter()))
        for s in r:
            while True:
                try:
                    data = s.recv(65535)
                except BlockingIOError:
                    break
                t = time.perf_counter()
                if s is gcs:
                    continue
                for f in splitters[id(s)].split(data):
                    if f.msgid in (d.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND, d.MAVLINK_MSG_ID_HIGHRES_IMU):
                        stamp = int.from_bytes(f.payload[:8].ljust(8, b"\0"), "little")
                        got.setdefault(stamp, []).append(t)
    lat = []
    unmatched = 0
    for i, (stamp, ts) in enumerate(sent.items()):
        if i < warm:
            continue
        arr = got.get(stamp, [])
        if len(arr) >= 2:
            lat.append((max(arr[:2]) - ts) * 1000.0)
        else:
            unmatched += 1
    return lat, unmatched


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    p0, p1 = free_port(), free_port()
    gcs = udp()
    gport = int(gcs.getsockname()[1])
    stats = Path(tempfile.mkdtemp()) / "companion_stats.json"
    comp = subprocess.Popen(
        [str(PY), "-m", "companion.cli", "companion", "--cobot0", f"udpin:127.0.0.1:{p0}",
         "--cobot1", f"udpin:127.0.0.1:{p1}", "--gcs", f"udpout:127.0.0.1:{gport}", "--stats", str(stats)],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    result: dict[str, object] = {}
    try:
        time.sleep(1.5)
        v1, v2 = Vehicle(1, ("127.0.0.1", p0)), Vehicle(2, ("127.0.0.1", p1))
        # Announce, let the companion adopt the docked pair, learn its GCS address.
        gcs_dest = None
        end = time.monotonic() + 5.0
        while time.monotonic() < end and gcs_dest is None:
            for v in (v1, v2):
                v.status(1)
                v.imu(1000)
            time.sleep(0.05)
            with contextlib.suppress(BlockingIOError):
                _, gcs_dest = gcs.recvfrom(65535)
        if gcs_dest is None:
            raise SystemExit("the companion did not talk to the GCS socket")
        lat, unmatched = run(args.seconds + 1.0, v1, v2, gcs, gcs_dest)
        relay_port = free_port()
        relay = subprocess.Popen(
            [
                str(PY),
                "-c",
                RELAY,
                str(relay_port),
                str(v1.sock.getsockname()[1]),
                str(v2.sock.getsockname()[1]),
            ]
        )
        try:
            time.sleep(0.5)
            v1.dest = ("127.0.0.1", relay_port)
            v2.dest = ("127.0.0.1", free_port())  # Cobot 2's stream goes nowhere for the relay
            base_lat, base_unmatched = run(args.seconds + 1.0, v1, v2, gcs, None)
        finally:
            relay.terminate()
            relay.wait(5)
        comp.terminate()
        comp.wait(5)
        inside = json.loads(stats.read_text())["imu_to_motor_commands_us"]
        result = {
            "p50_ms": round(inside["p50"] / 1000.0, 4),
            "p99_ms": round(inside["p99"] / 1000.0, 4),
            "max_ms": round(inside["max"] / 1000.0, 4),
            "inside_samples": inside["n"],
            "loopback_p50_ms": round(pct(lat, 0.50), 4),
            "loopback_p99_ms": round(pct(lat, 0.99), 4),
            "loopback_max_ms": round(max(lat), 4) if lat else None,
            "samples": len(lat),
            "unmatched": unmatched,
            "imu_rate_hz": 500,
            "relay_p50_ms": round(pct(base_lat, 0.50), 4),
            "relay_p99_ms": round(pct(base_lat, 0.99), 4),
            "relay_samples": len(base_lat),
            "relay_unmatched": base_unmatched,
            "machine": f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}",
        }
    finally:
        if comp.poll() is None:
            comp.terminate()
            comp.wait(5)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
