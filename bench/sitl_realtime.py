"""Real-time factor of the SITL physics (``World``) at 1 kHz: two Cobots flying, the pair rolling.

    .venv/bin/python bench/sitl_realtime.py [--seconds 60] [--peer-seconds 0.5]

Measures, on one core, simulated seconds per wall-clock second for
* ``fly``: two Cobots in flight, new rotor commands for both every 1 ms step (lockstep at 1 kHz,
  the worst case for a vehicle face), and the same with commands every 4 ms (``fly_250hz``);
* ``roll``: the docked pair rolling under a pure torque, commands every 1 ms;
* ``kernel``: one ``step`` call integrating many 1 ms steps (no per-step Python at all);
* the peer: the same World with the step uncompiled (``SHAPESHIFTER_NO_JIT=1``, pure CPython
  scalar code), in a subprocess, over a shorter run.

Bounded: about (3 x seconds / factor) + a few seconds. Prints ONE JSON object as its last line.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from companion.airframe import load_airframe
from sitl_models.world import World


def _fly(sim_s: float, command_every_steps: int) -> tuple[float, float]:
    cfg = load_airframe("titan")
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    w = World(
        cfg,
        initial_positions_ned_m=[(0.0, 0.0, -50.0), (0.0, 5.0, -50.0)],
        initial_rotor_speed_rad_s=[(n,) * 4] * 2,
    )
    dt = 0.001 * command_every_steps
    steps = int(sim_s / dt)
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        d = 0.02 * n * ((k % 200) / 200.0 - 0.5)
        w.set_rotor_speed_cmd(0, (n + d, n - d, n + d, n - d))
        w.set_rotor_speed_cmd(1, (n - d, n + d, n, n))
        w.step(dt)
    return w.t_s / (time.perf_counter() - t0), w.t_s / (time.process_time() - c0)


def _roll(sim_s: float) -> tuple[float, float]:
    cfg = load_airframe("titan")
    w = World(cfg, start_docked=True, initial_pair_roll_rate_rad_s=1.0)
    n = 0.3 * cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    steps = int(sim_s / 0.001)
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(steps):
        s = n * (1.0 + 0.1 * ((k % 100) / 100.0))
        w.set_rotor_speed_cmd(0, (s, 0.0, s, 0.0))  # pair rotors 1 and 2 of the top: a torque about y_P
        w.set_rotor_speed_cmd(1, (0.0, s, 0.0, s))
        w.step(0.001)
    return w.t_s / (time.perf_counter() - t0), w.t_s / (time.process_time() - c0)


def _kernel(sim_s: float) -> tuple[float, float]:
    cfg = load_airframe("titan")
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    w = World(
        cfg,
        initial_positions_ned_m=[(0.0, 0.0, -50.0), (0.0, 5.0, -50.0)],
        initial_rotor_speed_rad_s=[(n,) * 4] * 2,
    )
    t0, c0 = time.perf_counter(), time.process_time()
    w.step(sim_s)
    return sim_s / (time.perf_counter() - t0), sim_s / (time.process_time() - c0)


def _peer(sim_s: float) -> tuple[float, float]:
    env = dict(os.environ, SHAPESHIFTER_NO_JIT="1")
    out = subprocess.run(
        [sys.executable, __file__, "--peer-only", "--seconds", str(sim_s)],
        env=env, capture_output=True, text=True, timeout=300, check=True,
    )  # fmt: skip
    last = json.loads(out.stdout.strip().splitlines()[-1])
    return float(last["realtime_factor_fly"]), float(last["realtime_factor_fly_cpu"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per measurement")
    parser.add_argument("--peer-seconds", type=float, default=0.5, help="simulated seconds for the peer")
    parser.add_argument("--peer-only", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.peer_only:
        wall, cpu = _fly(args.seconds, 1)
        print(json.dumps({"realtime_factor_fly": wall, "realtime_factor_fly_cpu": cpu}))
        return 0
    _fly(0.05, 1)  # compile / load the cache outside the timing
    _roll(0.05)
    fly, fly_cpu = _fly(args.seconds, 1)
    fly4, fly4_cpu = _fly(args.seconds, 4)
    roll, roll_cpu = _roll(args.seconds)
    kern, kern_cpu = _kernel(args.seconds)
    peer, peer_cpu = _peer(args.peer_seconds)
    result: dict[str, object] = {
        "realtime_factor_fly": fly,
        "realtime_factor_roll": roll,
        "realtime_factor_fly_250hz_commands": fly4,
        "realtime_factor_kernel_only": kern,
        "realtime_factor_fly_uncompiled_peer": peer,
        "speedup_vs_uncompiled": fly / peer,
        "us_per_step_fly": 1e6 / (1000.0 * fly),
        # the same per CPU second of this process (what one free core would give on a shared box)
        "realtime_factor_fly_cpu": fly_cpu,
        "realtime_factor_roll_cpu": roll_cpu,
        "realtime_factor_fly_250hz_commands_cpu": fly4_cpu,
        "realtime_factor_kernel_only_cpu": kern_cpu,
        "realtime_factor_fly_uncompiled_peer_cpu": peer_cpu,
        "physics_rate_hz": 1000,
        "cobots": 2,
        "machine": f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}",
        "python": platform.python_version(),
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
