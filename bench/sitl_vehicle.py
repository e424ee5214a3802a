"""How fast the whole SITL runs: two PX4-like vehicles (commander, cascade, mixer, telemetry over
real UDP at the default rates) on top of the physics, against the physics alone in the same run.

    .venv/bin/python bench/sitl_vehicle.py [--seconds 20]

Both Cobots are armed and hovering at 2.5 m (the controller fully engaged). The SIM loop runs at
``--speed 0`` (as fast as the CPU allows); a thread on the client sockets drains what the vehicles
send, as MAVSDK or the companion would. Prints one JSON object last: ``realtime_factor_sitl``
(wall), ``realtime_factor_physics`` (the same world stepping with fixed rotor commands),
``vehicle_us_per_tick`` (per Cobot, control + sampling + telemetry), ``msgs_per_sim_s``.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import threading
import time

from companion.airframe import load_airframe
from sitl_models.sim_loop import LoopOptions, SimLoop
from sitl_models.vehicle.mavlink.link import UdpMavLink
from sitl_models.vehicle.vehicle import Vehicle
from sitl_models.world import World


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
    s.bind(("127.0.0.1", 0))
    return s


def _drain(socks: list[socket.socket], stop: threading.Event, count: list[int]) -> None:
    for s in socks:
        s.settimeout(0.05)
    while not stop.is_set():
        for s in socks:
            try:
                while True:
                    s.recv(65535)
                    count[0] += 1
            except (TimeoutError, BlockingIOError):
                pass


def sitl_rtf(seconds: float) -> tuple[float, float, int]:
    cfg = load_airframe("titan")
    world = World(cfg, cobot_count=2, seed=1)
    clients = [_udp() for _ in range(4)]
    vehicles = []
    for i in range(2):
        api = UdpMavLink(_udp(), clients[2 * i].getsockname(), i + 1, 1, f"api{i}")
        gcs = UdpMavLink(_udp(), clients[2 * i + 1].getsockname(), i + 1, 1, f"gcs{i}")
        vehicles.append(Vehicle(world, i, cfg, api, gcs, reversed_spin=i == world.base_index))
    loop = SimLoop(world, vehicles, LoopOptions(speed=0.0))
    for v in vehicles:
        v.commander.arm(v.sensed)
        v.commander.takeoff(v.sensed, None)
    loop.run(8.0)  # climb and settle, not timed
    stop = threading.Event()
    count = [0]
    th = threading.Thread(target=_drain, args=(clients, stop, count), daemon=True)
    th.start()
    sent0 = sum(lk.counters["tx_messages"] for v in vehicles for lk in v.links)
    cpu0, t0 = time.process_time(), time.perf_counter()
    stats = loop.run(seconds)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    stop.set()
    th.join()
    sent = sum(lk.counters["tx_messages"] for v in vehicles for lk in v.links) - sent0
    assert all(v.commander.armed and not v.commander.landed for v in vehicles)
    return stats.sim_s / wall, stats.sim_s / cpu, sent


def physics_rtf(seconds: float) -> float:
    cfg = load_airframe("titan")
    world = World(cfg, cobot_count=2, seed=1)
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    ticks = round(seconds / 0.004)
    t0 = time.perf_counter()
    for _ in range(ticks):
        world.set_rotor_speed_cmd(0, (n, n, n, n))
        world.set_rotor_speed_cmd(1, (n, n, n, n))
        world.step(0.004)
    return seconds / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds timed")
    a = ap.parse_args()
    rtf, rtf_cpu, sent = sitl_rtf(a.seconds)
    phys = physics_rtf(a.seconds)
    tick_s = 0.004
    us_per_tick = (tick_s / rtf - tick_s / phys) / 2 * 1e6
    print(
        json.dumps(
            {
                "realtime_factor_sitl": round(rtf, 2),
                "realtime_factor_sitl_cpu": round(rtf_cpu, 2),
                "realtime_factor_physics": round(phys, 1),
                "vehicle_us_per_tick": round(us_per_tick, 1),
                "msgs_per_sim_s": round(sent / a.seconds),
                "load_avg_1min": round(os.getloadavg()[0], 2),
            }
        )
    )


if __name__ == "__main__":
    main()
