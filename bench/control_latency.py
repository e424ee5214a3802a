#!/usr/bin/env python3
"""Rolling-loop latency of the companion: leading HIGHRES_IMU sent -> both motor commands received.

    .venv/bin/python bench/control_latency.py [--seconds 10] [--segments 4] [--motor-echo-hz 25]

The bench plays both Cobots (docked, armed, batteries fine) and the GCS over loopback UDP against
real ``shapeshifter companion`` processes. Once a companion has adopted the docked pair and the
GCS has it ROLLING (SET_CONFIGURATION ROLLING, a ROLL_SETPOINT stream), Cobot 1 (the leading IMU)
streams HIGHRES_IMU at 500 Hz while both links stay busy (Cobot 2 also streams HIGHRES_IMU at
500 Hz, both send ATTITUDE at 100 Hz, GLOBAL_POSITION_INT at 50 Hz and LOCAL_POSITION_NED at
30 Hz). ``p50_ms``/``p99_ms``: the issue's definition, IMU message received -> both motor commands
sent, timed inside the companion (``--stats``: from the read of the datagram batch that holds the
leading HIGHRES_IMU to the end of that frame's handling, i.e. both motor commands sent, then the
motor command copies for the GCS when due and the IMU's copy to the GCS). ``loopback_*``: from
just before the bench's ``sendto`` of the IMU to the arrival of the later of the two
SHAPESHIFTER_MOTOR_COMMANDs stamped with its time_usec (both ways through the kernel and the
scheduler).

Peers measured in the same run: the same companion with ``--motor-echo-hz 0`` (``no_echo_*``),
in segments alternating with the measured one (``--segments`` each, so that both see the same
load on a shared machine; a segment starts after the companion's safety stop, since its links
were quiet meanwhile), and, the loopback way, a bare Python relay that answers each IMU datagram
with two datagrams (``relay_*``). ``gcs_motor_echo_hz``: the copies of its motor commands the
measured companion sent the GCS, per Cobot sysid. Prints one JSON object last.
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

from companion.bridge.framing import FrameSplitter  # noqa: E402
from mavlink_dialect.generated import shapeshifter as d  # noqa: E402
from mavlink_dialect.loader import CMD_SET_CONFIGURATION, new_codec  # noqa: E402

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
    seconds: float,
    v1: Vehicle,
    v2: Vehicle,
    gcs: socket.socket,
    gcs_dest: tuple[str, int] | None,
    warm_s: float = 1.0,
    t_us: int = 10_000_000,
) -> tuple[list[float], int, dict[int, int], int]:
    """Stream for ``seconds`` (the first ``warm_s`` not counted in the loopback figures); returns
    the latencies [ms] of matched samples, the unmatched count and the companion's motor command
    copies the GCS got stamped with one of this stream's IMU times, per target sysid, and the last
    IMU time (``t_us``: where the vehicle clock starts). 0.1 s in, the GCS asks for ROLLING (a
    segment may start after a safety stop: the links were quiet while the other was measured)."""
    period = 0.002
    sent: dict[int, float] = {}
    got: dict[int, list[float]] = {}
    echoes: dict[int, int] = {}
    splitters = {id(v1.sock): FrameSplitter(), id(v2.sock): FrameSplitter(), id(gcs): FrameSplitter()}
    gmav = new_codec(255, 190)
    t0 = time.perf_counter()
    k = 0
    warm = int(warm_s / period)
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
            if k == 50 and gcs_dest is not None:
                cmd = gmav.command_long_encode(191, 191, CMD_SET_CONFIGURATION, 0, 3, 0, 0, 0, 0, 0, 0)
                gcs.sendto(bytes(cmd.pack(gmav)), gcs_dest)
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
                    for f in splitters[id(gcs)].split(data):
                        echo = f.msgid == d.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND and len(f.payload) > 28
                        if echo and int.from_bytes(f.payload[:8], "little") in sent:  # of this stream
                            echoes[f.payload[28]] = echoes.get(f.payload[28], 0) + 1  # target_system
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
    return lat, unmatched, echoes, t_us


class Side:
    """One companion process under test, with its own two vehicles and GCS socket."""

    def __init__(self, name: str, echo_hz: float, tmp: Path) -> None:
        self.name = name
        self.echo_hz = echo_hz
        p0, p1 = free_port(), free_port()
        self.gcs = udp()
        gport = int(self.gcs.getsockname()[1])
        self.stats = tmp / f"companion_{name}.json"
        self.proc = subprocess.Popen(
            [str(PY), "-m", "shapeshifter.cli", "companion", "--cobot0", f"udpin:127.0.0.1:{p0}",
             "--cobot1", f"udpin:127.0.0.1:{p1}", "--gcs", f"udpout:127.0.0.1:{gport}",
             "--stats", str(self.stats), "--motor-echo-hz", str(echo_hz)],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )  # fmt: skip
        self.v1, self.v2 = Vehicle(1, ("127.0.0.1", p0)), Vehicle(2, ("127.0.0.1", p1))
        self.gcs_dest: tuple[str, int] | None = None
        self.lat: list[float] = []
        self.unmatched = 0
        self.echoes: dict[int, int] = {}
        self.seconds = 0.0
        self.t_us = 10_000_000  # the vehicles' clock, continued across segments

    def connect(self) -> None:
        """Announce, let the companion adopt the docked pair, learn its GCS address."""
        end = time.monotonic() + 5.0
        while time.monotonic() < end and self.gcs_dest is None:
            for v in (self.v1, self.v2):
                v.status(1)
                v.imu(1000)
            time.sleep(0.05)
            with contextlib.suppress(BlockingIOError):
                _, self.gcs_dest = self.gcs.recvfrom(65535)
        if self.gcs_dest is None:
            raise SystemExit(f"the {self.name} companion did not talk to its GCS socket")

    def segment(self, seconds: float, warm_s: float) -> None:
        lat, unmatched, echoes, self.t_us = run(
            seconds, self.v1, self.v2, self.gcs, self.gcs_dest, warm_s, self.t_us
        )
        self.lat += lat
        self.unmatched += unmatched
        for k, n in echoes.items():
            self.echoes[k] = self.echoes.get(k, 0) + n
        self.seconds += seconds

    def stop(self) -> dict[str, float]:
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(5)
        stats = json.loads(self.stats.read_text())
        inside: dict[str, float] = stats["imu_to_motor_commands_us"]
        inside["pi_steps"] = stats["controller"]["imu_steps"]  # IMU samples the PI ran on (ROLLING)
        return inside


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="measured time of each companion")
    ap.add_argument("--segments", type=int, default=4, help="alternating segments per companion")
    ap.add_argument("--motor-echo-hz", type=float, default=25.0, help="the measured companion's echo rate")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    sides = [Side("echo", args.motor_echo_hz, tmp), Side("no_echo", 0.0, tmp)]
    result: dict[str, object] = {}
    try:
        time.sleep(1.5)
        for side in sides:
            side.connect()
        seg_s = (args.seconds + 1.0) / args.segments
        for k in range(args.segments):
            for side in sides:
                side.segment(seg_s, 1.0 if k == 0 else 0.2)
        ours, peer = sides
        v1, v2, gcs = ours.v1, ours.v2, ours.gcs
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
            base_lat, base_unmatched, _, _ = run(args.seconds + 1.0, v1, v2, gcs, None)
        finally:
            relay.terminate()
            relay.wait(5)
        inside, inside_peer = ours.stop(), peer.stop()
        result = {
            "p50_ms": round(inside["p50"] / 1000.0, 4),
            "p99_ms": round(inside["p99"] / 1000.0, 4),
            "max_ms": round(inside["max"] / 1000.0, 4),
            "inside_samples": inside["n"],
            "pi_steps": inside["pi_steps"],
            "loopback_p50_ms": round(pct(ours.lat, 0.50), 4),
            "loopback_p99_ms": round(pct(ours.lat, 0.99), 4),
            "loopback_max_ms": round(max(ours.lat), 4) if ours.lat else None,
            "samples": len(ours.lat),
            "unmatched": ours.unmatched,
            "imu_rate_hz": 500,
            "motor_echo_hz": args.motor_echo_hz,
            "gcs_motor_echo_hz": {str(k): round(n / ours.seconds, 1) for k, n in sorted(ours.echoes.items())},
            "no_echo_p50_ms": round(inside_peer["p50"] / 1000.0, 4),
            "no_echo_p99_ms": round(inside_peer["p99"] / 1000.0, 4),
            "no_echo_loopback_p99_ms": round(pct(peer.lat, 0.99), 4),
            "no_echo_pi_steps": inside_peer["pi_steps"],
            "no_echo_gcs_motor_echoes": sum(peer.echoes.values()),
            "relay_p50_ms": round(pct(base_lat, 0.50), 4),
            "relay_p99_ms": round(pct(base_lat, 0.99), 4),
            "relay_samples": len(base_lat),
            "relay_unmatched": base_unmatched,
            "machine": f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}",
        }
    finally:
        for side in sides:
            if side.proc.poll() is None:
                side.proc.terminate()
                side.proc.wait(5)
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
