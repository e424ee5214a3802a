"""One run of a campaign, in a process of its own: the demo's SITL + companion on free ports and a
headless ``GcsSession``, the run's mission, one JSON result.

    python -m gcs.campaign.attempt SPEC.json OUT_DIR

Started by :mod:`gcs.campaign.isolate` (through ``shapeshifter.children``), which enforces the wall
cap; the vehicle-time limit is the SITL's ``--duration`` and each step's own timeout. Writes
``OUT_DIR/pids.json`` (the children's process groups, so a killed attempt's SITL and companion can
be stopped by whoever killed it) as soon as they run, and ``OUT_DIR/result.json`` at the end.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
import traceback
from pathlib import Path
from typing import Any

from companion.airframe.loader import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.demo.launch import ROOT, SYSIDS, TERRAIN, start_children
from gcs.demo.processes import ChildError, ChildProcesses
from gcs.link.udp import LinkError
from gcs.operator.mission_file import MissionError, MissionResult, load_mission, parse_mission, run_mission
from gcs.session.session import GcsSession

from .inputs import RunSpec, docking_mission_text


def _energy_J(session: GcsSession) -> float:
    with session.locked():
        used = [session.fleet.cobots[s].energy_used_J for s in SYSIDS if s in session.fleet.cobots]
    return float(sum(used)) if used and all(math.isfinite(x) for x in used) else math.nan


def _dock_s(result: MissionResult) -> float:
    """Vehicle time from the dock command to DOCKED (NaN if there was no dock step or it failed)."""
    for r in result.steps:
        if r.step.command == "dock":
            return r.waited_s if r.ok else math.nan
    return math.nan


def _reason(result: MissionResult) -> str:
    bad = [r for r in result.steps if not r.ok and not r.step.optional]
    if bad:
        return bad[0].line()
    return "" if result.ok else "not all steps ran"


def attempt(
    spec: RunSpec, out: Path, world: str = "titan", overrides: tuple[str, ...] = ()
) -> dict[str, Any]:
    """Run ``spec``; the outcome as a dict (never raises for a failure of the run itself)."""
    wall0 = time.monotonic()
    row: dict[str, Any] = {
        "outcome": "failure",
        "reason": "",
        "energy_J": math.nan,
        "vehicle_s": 0.0,
        "dock_s": math.nan,
        "startup_wall_s": math.nan,
    }
    children = ChildProcesses(log_dir=out / "logs", cwd=ROOT)
    session: GcsSession | None = None
    try:
        cfg = load_airframe(world, list(overrides))
        mission = load_mission(spec.mission) if spec.mission else parse_mission(docking_mission_text(spec))
        session = open_gcs(
            cfg, GcsOptions(connect="udpin:127.0.0.1:0", viewer="none", terrain=TERRAIN, cobots=SYSIDS)
        )
        rate = -1.0 if spec.fault == "crash" else spec.descent_rate_m_s  # crash: the companion refuses
        args = argparse.Namespace(
            world=world, overrides=list(overrides), seed=spec.noise_seed, wall_limit_s=3600.0
        )
        start_children(
            children,
            args,
            session.link.local_address[1],
            out,
            sim_limit_s=spec.vehicle_timeout_s,
            companion_args=["--dock-descent-rate", str(rate)],
        )
        (out / "pids.json").write_text(json.dumps({c.name: c.pid for c in children.children}))
        if not session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0):
            raise ChildError("the SITL's clock did not start within 240 s (see logs/sitl.log)")
        row["startup_wall_s"] = time.monotonic() - wall0
        if spec.fault == "hang":
            os.kill(os.getpid(), signal.SIGSTOP)  # this run freezes with its SITL and companion up
        result = run_mission(session, mission)
        row["reason"] = _reason(result)
        dead = children.check_alive()
        if not row["reason"] and dead is not None:
            row["reason"] = f"{dead.name} exited with code {dead.returncode()}"
        row["outcome"] = "success" if not row["reason"] else "failure"
        row["dock_s"] = _dock_s(result)
        row["steps"] = [r.line() for r in result.steps]
    except (ChildError, LinkError, MissionError, OSError, ValueError) as exc:
        lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
        row["reason"] = (
            f"{type(exc).__name__}: " + " | ".join(lines[:1] + lines[-1:] if len(lines) > 1 else lines)[:400]
        )
        row["detail"] = str(exc)[-2000:]
    except Exception as exc:  # a bug: still a row with the reason
        row["reason"] = f"{type(exc).__name__}: {exc}"
        row["detail"] = traceback.format_exc()[-4000:]
    finally:
        if session is not None:
            row["energy_J"] = _energy_J(session)
            row["vehicle_s"] = session.fleet.t_vehicle_s
        children.stop_all(grace_s=3.0)
        if session is not None:
            session.close()
    row["wall_s"] = time.monotonic() - wall0
    return row


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="one run of a campaign (started by shapeshifter campaign)")
    ap.add_argument("spec", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--world", default="titan")
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args(argv)
    spec = RunSpec.from_json(json.loads(a.spec.read_text()))
    a.out.mkdir(parents=True, exist_ok=True)

    def _stop(signum: int, _frame: object) -> None:
        raise SystemExit(128 + signum)  # through attempt()'s finally: its children are stopped

    signal.signal(signal.SIGTERM, _stop)
    row = attempt(spec, a.out, a.world, tuple(a.overrides))
    tmp = a.out / "result.json.tmp"
    tmp.write_text(json.dumps(row))
    tmp.replace(a.out / "result.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
