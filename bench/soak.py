"""Soak: repeated dock, roll, undock cycles against the real SITL and companion, bounded in time.

    python bench/soak.py                 # 10 minutes of wall time
    python bench/soak.py --minutes 4 --roll-m 1.5

Starts the SITL and the companion as the demo does (``gcs.demo.launch.start_children``: lockstep,
free ports, the demo's terrain, each child in its own process group) and a GCS session in this
process that records all telemetry (``gcs.app.open_gcs``: ``soak.tlog``, ``soak.rrd``); the
top takes off once, then each cycle is a mission (``gcs.operator.mission_file``: the operator's
own commands and conditions): dock, rest 2 s, roll ``--roll-m`` (the sign alternates, so the pair
stays near the Home-base), undock, hover 2 s. A new cycle starts while time is left (one at
least); the first step that fails ends the soak (counted in ``failures`` with its reason).

Last line, one JSON object: ``cycles``; ``messages_lost`` per link and direction (each Cobot to
the companion and the companion's motor commands to each Cobot from sequence gaps, the companion
to the GCS and back from datagrams sent and received: see ``_losses``); ``messages_lost_total``;
``rss_growth_mb`` per process (sitl, companion, gcs: this process) from the end of the first
cycle to the end of the last, ``rss_growth_mb_second_half`` from the end of the middle cycle to
the end of the last (three cycles at least), ``rss_mb_per_cycle``; ``failures``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from companion.airframe.loader import load_airframe  # noqa: E402
from gcs.app import GcsOptions, open_gcs  # noqa: E402
from gcs.demo.launch import SYSIDS, TERRAIN, start_children  # noqa: E402
from gcs.demo.processes import ChildProcesses  # noqa: E402
from gcs.operator.mission_file import MissionResult, parse_mission, run_mission  # noqa: E402
from gcs.session.session import GcsSession  # noqa: E402

SETUP = """
[mission]
name = "soak setup"
[[step]]
name = "both Cobots and the companion heard"
until = "heard(1) and heard(2) and config() == 'SINGLE_FLIGHT'"
timeout_s = 30
[[step]]
name = "arm the top"
command = "arm"
args = [1]
until = "armed(1)"
timeout_s = 5
retry_s = 0.5
[[step]]
name = "take off the top"
command = "takeoff"
args = [1]
kwargs = { alt_m = 3.0 }
until = "alt(1) > 2.7"
timeout_s = 30
"""

CYCLE = """
[mission]
name = "soak cycle"
[[step]]
name = "dock"
command = "dock"
kwargs = {{ base = 2, top = 1, imu = 1 }}
until = "config() == 'DOCKED' and docked(1) and docked(2)"
timeout_s = 120
retry_s = 1.0
[[step]]
name = "rest (the companion learns the gyro bias)"
until = "elapsed() > 2 and config() == 'DOCKED'"
timeout_s = 5
[[step]]
name = "roll {distance:+.2f} m"
command = "roll"
args = ["distance", {distance}]
kwargs = {{ rate_rad_s = {rate} }}
until = "config() == 'ROLLING'"
timeout_s = 10
[[step]]
name = "roll done"
until = "config() == 'DOCKED'"
timeout_s = 120
[[step]]
name = "undock"
command = "undock"
until = "config() == 'SINGLE_FLIGHT' and not docked(1) and not docked(2)"
timeout_s = 90
retry_s = 1.0
[[step]]
name = "hover"
until = "elapsed() > 2"
timeout_s = 5
"""


def rss_mb(pid: int) -> float:
    """Resident set size of a process (VmRSS), MB; NaN once it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


def _failure(result: MissionResult, session: GcsSession) -> str:
    bad = next((r for r in result.steps if not r.ok), None)
    why = bad.line() if bad is not None else "not all steps ran"
    with session.locked():
        texts = [t for (_w, s, sev, t) in session.fleet.texts if sev <= 4 and s == 191]
    return why + (" | companion: " + "; ".join(texts[-3:]) if texts else "")


def _losses(children: ChildProcesses, out: Path, gcs_in: int, gcs_out: int) -> dict[str, int]:
    """Frames lost per link and direction, each where it can be counted exactly:

    * a Cobot to the companion: gaps in that Cobot's MAVLink sequence, at the companion;
    * the companion to a Cobot: gaps in SHAPESHIFTER_MOTOR_COMMAND.seq, at the vehicle (the
      companion's MAVLink sequence is one counter for all its links, so its gaps are not loss);
    * the companion to the GCS and back: datagrams sent less datagrams received (the GCS's own
      sequence gaps per system are not loss either: the companion answers the vehicles'
      TIMESYNC and keeps what targets it, and those frames use sequence numbers too).
    """
    lost: dict[str, int] = {}
    try:
        stats = json.loads((out / "logs" / "companion_stats.json").read_text())
        for link in stats["controller"]["links"]:
            lost[f"cobot{link['sysid']}->companion"] = int(link["lost"])
        gcs_link = stats["links"]["gcs"]
        lost["companion->gcs"] = max(0, int(gcs_link["tx_frames"]) - gcs_in)
        lost["gcs->companion"] = max(0, gcs_out - int(gcs_link["rx_packets"]))
    except (OSError, ValueError, KeyError) as exc:
        lost["companion_counters_missing"] = 1
        print(f"soak: no companion counters ({exc})", file=sys.stderr)
    sitl = next((c for c in children.children if c.name == "sitl"), None)
    stopped = [ln for ln in (sitl.lines if sitl else []) if '"event": "stopped"' in ln]
    if stopped:
        for v in json.loads(stopped[-1])["vehicles"]:
            lost[f"companion->cobot{v['sysid']} (motor commands)"] = int(v["motors"]["lost"])
    else:
        lost["sitl_counters_missing"] = 1
    return lost


def soak(args: argparse.Namespace) -> dict[str, Any]:
    out = Path(args.out)
    (out / "logs").mkdir(parents=True, exist_ok=True)
    cfg = load_airframe(args.world, args.overrides)
    wall0 = time.monotonic()
    limit_s = args.minutes * 60.0
    launch = argparse.Namespace(world=args.world, overrides=args.overrides, seed=args.seed,
                                wall_limit_s=limit_s + 300.0)  # fmt: skip
    children = ChildProcesses(log_dir=out / "logs", cwd=ROOT)
    session = open_gcs(
        cfg,
        GcsOptions(connect="udpin:127.0.0.1:0", save_rrd=out / "soak.rrd", tlog=out / "soak.tlog",
                   terrain=TERRAIN, cobots=SYSIDS),
    )  # fmt: skip
    cycles: list[dict[str, Any]] = []
    failures: list[str] = []
    rss0: dict[str, float] = {}
    rss1: dict[str, float] = {}
    per_cycle: list[dict[str, float]] = []  # RSS of each process at the end of each cycle
    try:
        start_children(
            children, launch, session.link.local_address[1], out, sim_limit_s=8.0 * limit_s + 600.0
        )
        pids = {c.name: c.pid for c in children.children}
        pids["gcs"] = os.getpid()  # the GCS session runs in this process

        def rss() -> dict[str, float]:
            return {n: round(rss_mb(p), 1) for n, p in pids.items()}

        if not session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0):
            raise RuntimeError("the SITL's clock did not start within 240 s")
        setup = run_mission(session, parse_mission(SETUP, "soak setup"))
        if not setup.ok:
            failures.append("setup: " + _failure(setup, session))
        sign = 1.0
        while not failures and (not cycles or time.monotonic() - wall0 < limit_s):  # one at least
            c0, v0 = time.monotonic(), session.fleet.t_vehicle_s
            text = CYCLE.format(distance=sign * args.roll_m, rate=args.rate)
            res = run_mission(session, parse_mission(text, "soak cycle"))
            if not res.ok:
                failures.append(f"cycle {len(cycles) + 1}: " + _failure(res, session))
                break
            sign = -sign
            cycles.append({"wall_s": round(time.monotonic() - c0, 1),
                           "vehicle_s": round(session.fleet.t_vehicle_s - v0, 1)})  # fmt: skip
            if len(cycles) == 1:
                rss0 = rss()
            rss1 = rss()
            per_cycle.append(rss1)
            done = cycles[-1]
            print(f"soak: cycle {len(cycles)}: {done['wall_s']} s wall, {done['vehicle_s']} s vehicle; "
                  f"RSS MB {rss1}", file=sys.stderr, flush=True)  # fmt: skip
    except Exception as exc:  # a start-up failure, or the SITL gone: reported, never hidden
        failures.append(f"{type(exc).__name__}: {exc}")
    finally:
        gcs_out = session.link.datagrams_out  # before the companion stops: all of these reached it
        children.stop_all()
        time.sleep(0.5)  # the session's I/O thread takes what the companion sent last
        gcs_in = session.link.datagrams_in
        session.close()
    losses = _losses(children, out, gcs_in, gcs_out)
    growth = {n: round(rss1[n] - rss0[n], 1) for n in rss0 if n in rss1}
    # The second half alone: buffers that fill up and then stay (a trail of the last 600 points,
    # histories that are bounded deques, allocator pools) grow in the first cycles; a leak grows
    # in the last ones as well.
    mid = per_cycle[(len(per_cycle) - 1) // 2] if len(per_cycle) >= 3 else None
    growth_late = {n: round(rss1[n] - mid[n], 1) for n in mid} if mid is not None else None
    return {
        "cycles": len(cycles),
        "messages_lost": losses,
        "messages_lost_total": sum(losses.values()),
        "rss_growth_mb": growth,
        "rss_growth_mb_second_half": growth_late,
        "rss_mb_per_cycle": {n: [c[n] for c in per_cycle] for n in rss0},
        "rss_mb_after_first_cycle": rss0,
        "rss_mb_end": rss1,
        "failures": len(failures),
        "failure_reasons": failures,
        "cycle_wall_s_mean": round(sum(c["wall_s"] for c in cycles) / len(cycles), 1) if cycles else None,
        "vehicle_s": round(sum(c["vehicle_s"] for c in cycles), 1),
        "wall_s": round(time.monotonic() - wall0, 1),
        "roll_m": args.roll_m,
        "rate_rad_s": args.rate,
        "terrain": TERRAIN,
        "out": str(out),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--minutes", type=float, default=10.0, help="wall time to soak (10 min)")
    p.add_argument("--roll-m", type=float, default=1.5, help="distance of each roll, m (1.5)")
    p.add_argument("--rate", type=float, default=1.5, help="roll rate, rad/s (1.5)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--world", default="titan")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    p.add_argument("--out", default="soak_out", help="recordings and logs (./soak_out)")
    args = p.parse_args(argv)
    if not args.minutes > 0 or not args.roll_m > 0:
        p.error("--minutes and --roll-m must be > 0")
    result = soak(args)
    print(json.dumps(result))
    return 0 if result["failures"] == 0 and result["messages_lost_total"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
