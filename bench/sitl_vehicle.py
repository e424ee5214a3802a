"""How fast the whole SITL runs: PX4-like vehicles (commander, cascade, mixer, telemetry over real
UDP at the default rates) on top of the physics, against the physics alone in the same run.

    .venv/bin/python bench/sitl_vehicle.py [--seconds 20] [--seconds-12 10] [--cases 2,12,physics]

* ``2``: two Cobots armed and hovering at 2.5 m (the controller fully engaged);
* ``12``: twelve Cobots flying: they take off together and fly to a ring of radius 3 m at 3 m,
  the timed part starting with the repositioning (every cascade level busy);
* ``physics``: the same world of two Cobots stepping with fixed rotor commands, 4 ms ticks.

The loop runs at ``--speed 0`` (as fast as the CPU allows). A separate process drains the client
sockets, as MAVSDK or the companion would (in this process it would compete for the GIL and
make the SITL look slower than it is). The factors are vehicle seconds per wall second (and per
CPU second of this process). The script uses only the SITL's public constructors, so the same
harness measures an older tree (``PYTHONPATH=that tree``) in the same session: docs/benchmarks.md.
Prints one JSON object last: ``realtime_factor_sitl`` (two Cobots), ``realtime_factor_sitl_12``,
``realtime_factor_physics``, their ``*_cpu`` twins, ``vehicle_us_per_tick`` (per Cobot and tick,
from the two-Cobot case less the physics), ``msgs_per_sim_s`` and ``datagrams_per_sim_s``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import socket
import subprocess
import sys
import time
from typing import Any

from companion.airframe import load_airframe
from sitl_models.sim_loop import LoopOptions, SimLoop
from sitl_models.vehicle.mavlink.link import UdpMavLink
from sitl_models.vehicle.vehicle import Vehicle
from sitl_models.world import World

_DRAIN = """
import os, select, socket, sys
socks = [socket.socket(fileno=int(fd)) for fd in sys.argv[1:]]
for s in socks:
    s.setblocking(False)
sys.stdout.write("ready\\n"); sys.stdout.flush()
while True:
    ready, _, _ = select.select([*socks, sys.stdin], [], [], 1.0)
    if sys.stdin in ready:
        break
    for s in ready:
        try:
            while True:
                s.recv(65535)
        except BlockingIOError:
            pass
"""


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
    s.bind(("127.0.0.1", 0))
    return s


class Drain:
    """A child process that reads (and drops) everything sent to ``socks``."""

    def __init__(self, socks: list[socket.socket]) -> None:
        fds = [s.fileno() for s in socks]
        self.proc = subprocess.Popen(
            [sys.executable, "-c", _DRAIN, *map(str, fds)],
            pass_fds=fds,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert self.proc.stdout is not None
        self.proc.stdout.readline()

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=10)


def _fleet(count: int) -> tuple[World, list[Vehicle], list[socket.socket]]:
    cfg = load_airframe("titan")
    world = World(cfg, cobot_count=count, seed=1)
    clients = [_udp() for _ in range(2 * count)]
    vehicles = []
    for i in range(count):
        api = UdpMavLink(_udp(), clients[2 * i].getsockname(), i + 1, 1, f"api{i}")
        gcs = UdpMavLink(_udp(), clients[2 * i + 1].getsockname(), i + 1, 1, f"gcs{i}")
        vehicles.append(Vehicle(world, i, cfg, api, gcs, reversed_spin=i == world.base_index))
    return world, vehicles, clients


def _sent(vehicles: list[Vehicle], key: str) -> int:
    return sum(lk.counters[key] for v in vehicles for lk in v.links)


def sitl_rtf(count: int, seconds: float) -> dict[str, float]:
    """Real-time factors of ``count`` vehicles: hovering (2) or flying to a ring (more)."""
    world, vehicles, clients = _fleet(count)
    loop = SimLoop(world, vehicles, LoopOptions(speed=0.0))
    drain = Drain(clients)
    try:
        for v in vehicles:
            v.commander.arm(v.sensed)
            v.commander.takeoff(v.sensed, None)
        loop.run(8.0)  # spool-up, climb and settle, not timed
        if count > 2:
            for k, v in enumerate(vehicles):
                a = 2.0 * math.pi * k / count
                v.commander.reposition(v.sensed, (3.0 * math.cos(a), 3.0 * math.sin(a), -3.0))
        msgs0, dgrams0 = _sent(vehicles, "tx_messages"), _sent(vehicles, "tx_datagrams")
        cpu0, t0 = time.process_time(), time.perf_counter()
        stats = loop.run(seconds)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - cpu0
    finally:
        drain.close()
    assert all(v.commander.armed and not v.commander.landed for v in vehicles)
    dgrams = _sent(vehicles, "tx_datagrams") - dgrams0
    return {
        "rtf": stats.sim_s / wall,
        "rtf_cpu": stats.sim_s / cpu,
        "msgs_per_sim_s": (_sent(vehicles, "tx_messages") - msgs0) / stats.sim_s,
        # a tree without per-tick datagrams counts none: one message each
        "dgrams_per_sim_s": (dgrams or _sent(vehicles, "tx_messages") - msgs0) / stats.sim_s,
    }


def physics_rtf(seconds: float) -> tuple[float, float]:
    cfg = load_airframe("titan")
    world = World(cfg, cobot_count=2, seed=1)
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    ticks = round(seconds / 0.004)
    cpu0, t0 = time.process_time(), time.perf_counter()
    for _ in range(ticks):
        world.set_rotor_speed_cmd(0, (n, n, n, n))
        world.set_rotor_speed_cmd(1, (n, n, n, n))
        world.step(0.004)
    return seconds / (time.perf_counter() - t0), seconds / (time.process_time() - cpu0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="vehicle seconds timed, two Cobots")
    ap.add_argument("--seconds-12", type=float, default=10.0, help="vehicle seconds timed, twelve Cobots")
    ap.add_argument("--cases", default="2,12,physics", help="which cases, comma-separated")
    a = ap.parse_args()
    cases = set(a.cases.split(","))
    out: dict[str, Any] = {}
    two = sitl_rtf(2, a.seconds) if "2" in cases else None
    twelve = sitl_rtf(12, a.seconds_12) if "12" in cases else None
    phys = physics_rtf(a.seconds) if "physics" in cases else None
    if two is not None:
        out |= {
            "realtime_factor_sitl": round(two["rtf"], 2),
            "realtime_factor_sitl_cpu": round(two["rtf_cpu"], 2),
            "msgs_per_sim_s": round(two["msgs_per_sim_s"]),
            "datagrams_per_sim_s": round(two["dgrams_per_sim_s"]),
        }
    if twelve is not None:
        out |= {
            "realtime_factor_sitl_12": round(twelve["rtf"], 2),
            "realtime_factor_sitl_12_cpu": round(twelve["rtf_cpu"], 2),
            "msgs_per_sim_s_12": round(twelve["msgs_per_sim_s"]),
        }
    if phys is not None:
        out |= {
            "realtime_factor_physics": round(phys[0], 1),
            "realtime_factor_physics_cpu": round(phys[1], 1),
        }
    if two is not None and phys is not None:
        tick_s = 0.004
        out["vehicle_us_per_tick"] = round((tick_s / two["rtf"] - tick_s / phys[0]) / 2 * 1e6, 1)
    out["load_avg_1min"] = round(os.getloadavg()[0], 2)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
