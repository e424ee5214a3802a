"""``shapeshifter demo``: the full simulated Titan mission from one command (docs/demo.md).

Starts ``shapeshifter sitl`` (two Cobots at the Home-base on the ``sotra-flank`` terrain, lockstep,
no GCS link) and ``shapeshifter companion`` (lockstep, on the SITL's API links) as subprocesses on
free UDP ports, each in its own process group, plus a headless GCS in this process
(:class:`~gcs.session.session.GcsSession` recording ``mission.rrd`` and ``mission.tlog``); then flies the
mission file ``gcs/missions/titan_demo.toml`` phase by phase (survey, dock, roll, undock, return),
measures each phase (:mod:`gcs.demo.meter`) and writes ``mission_report.json`` and
``mission_report.md`` (:mod:`gcs.demo.report`) into ``--out``, with the children's output in
``--out/logs``. Every process it started is stopped at the end: on success, on a failed phase, on
Ctrl-C (SIGINT), SIGTERM or SIGHUP. Exit code 0 when every phase passed, 1 when one failed, 2 for
bad options or a start-up failure, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as dt
import math
import signal
import sys
import time
import traceback
from pathlib import Path
from types import FrameType
from typing import Any

from gcs.app import GcsOptions, open_gcs
from gcs.fleet.events import Kind, Level
from gcs.fleet.fleet import Fleet
from gcs.link.udp import LinkError
from gcs.operator.mission_file import MissionError, StepResult, run_mission
from gcs.session.session import GcsSession
from sitl_models.config.cli import add_config_arguments
from sitl_models.config.loader import ConfigError, load_config

from .energy import model_figures
from .launch import ROOT, SYSIDS, TERRAIN, process_info, start_children
from .meter import PhaseMeter
from .mission import estimate_vehicle_s, fit_mission, load_demo_mission, phase_info, phases
from .processes import ChildError, ChildProcesses
from .progress import Progress
from .report import MissionMeta, PhaseRecord, build_report, summarise, write_report


class _TerminatedError(Exception):
    """SIGTERM or SIGHUP: stop like on Ctrl-C."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("mission_out"), help="output folder (./mission_out)")
    parser.add_argument(
        "--roll-distance-m", type=float, default=100.0, help="distance the pair rolls (default 100 m)"
    )
    parser.add_argument(
        "--roll-rate-rad-s", type=float, default=2.5, help="roll rate the companion holds (2.5 rad/s)"
    )
    parser.add_argument("--seed", type=int, default=0, help="sensor noise seed of the SITL (default 0)")
    parser.add_argument("--mission", type=Path, default=None, help="another mission file (default: shipped)")
    parser.add_argument(
        "--wall-limit-s", type=float, default=900.0, help="give up after this much wall time (900 s)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar (phase lines only)")


def _failure(results: tuple[StepResult, ...], n_steps: int, session: GcsSession, wall0: float) -> str:
    bad = [r for r in results if not r.ok and not r.step.optional]
    if not bad and len(results) == n_steps:
        return ""
    if not bad:
        return "not all steps ran"
    why = bad[0].line()
    with session.locked():
        texts = [t for (w, _s, sev, t) in session.fleet.texts if w >= wall0 and sev <= 4]
    if texts:
        why += " | last warnings: " + "; ".join(texts[-3:])
    return why


def _energy_known(fleet: Fleet) -> bool:
    return all(s in fleet.cobots and math.isfinite(fleet.cobots[s].energy_used_J) for s in SYSIDS)


def run(args: argparse.Namespace) -> int:
    wall0 = time.monotonic()
    started = dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    out: Path = args.out
    try:
        cfg = load_config(args.world, args.overrides)
        mission = fit_mission(load_demo_mission(args.mission), args.roll_distance_m, args.roll_rate_rad_s)
        out.mkdir(parents=True, exist_ok=True)
    except (ConfigError, MissionError, ValueError, OSError) as exc:
        print(f"shapeshifter demo: {exc}", file=sys.stderr)
        return 2
    plan = phases(mission)
    total_s = estimate_vehicle_s(args.roll_distance_m, args.roll_rate_rad_s, cfg.pair.cylinder_radius_m)
    children = ChildProcesses(log_dir=out / "logs", cwd=ROOT)
    session: GcsSession | None = None
    meter: PhaseMeter | None = None
    progress: Progress | None = None
    records: list[PhaseRecord] = []
    current: tuple[str, float] | None = None  # (phase key, wall time it began) while a phase runs
    code = 0
    interrupted = False
    setup_error = ""

    def _on_signal(signum: int, _frame: FrameType | None) -> None:
        raise _TerminatedError(signal.Signals(signum).name)

    old = {s: signal.signal(s, _on_signal) for s in (signal.SIGTERM, signal.SIGHUP)}
    old[signal.SIGINT] = signal.getsignal(signal.SIGINT)
    say = print
    try:
        session = open_gcs(
            cfg,
            GcsOptions(
                connect="udpin:127.0.0.1:0",
                save_rrd=out / "mission.rrd",
                tlog=out / "mission.tlog",
                viewer="none",
                terrain=TERRAIN,
                cobots=SYSIDS,
            ),
        )
        say(f"demo: GCS on udp 127.0.0.1:{session.link.local_address[1]}, recording into {out}/", flush=True)
        start_children(children, args, session.link.local_address[1], out, sim_limit_s=4.0 * total_s + 300.0)
        for child in children.children:
            say(f"demo: started {child.name} (pid {child.pid}, own process group)", flush=True)
        if not session.wait_for_cobots(SYSIDS, timeout_s=60.0):
            raise ChildError("no heartbeat from both Cobots within 60 s (see logs/sitl.log)")
        # Heartbeats come before the first tick; with a cold numba cache the first tick compiles
        # the physics (10-40 s on this machine), and commands sent meanwhile would time out.
        say("demo: waiting for the SITL's clock to run (the first run after a physics change "
            "compiles it with numba: 10-40 s)", flush=True)  # fmt: skip
        if not session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0):
            raise ChildError("the SITL's clock did not start within 240 s (see logs/sitl.log)")
        say(f"demo: SITL clock running {time.monotonic() - wall0:.1f} s after the start", flush=True)
        if not session.wait_until(_energy_known, 5.0, wall_timeout_s=20.0):
            say("demo: no SHAPESHIFTER_ENERGY_STATUS yet; energy from BATTERY_STATUS", file=sys.stderr)

        def check() -> str | None:
            dead = children.check_alive()
            if dead is not None:
                return f"{dead.name} exited with code {dead.proc.returncode}:\n{dead.tail(8)}"
            return None

        progress = Progress(session, total_s, not args.no_progress, check, args.wall_limit_s).start()
        meter = PhaseMeter(session, SYSIDS).start()
        for i, (key, steps) in enumerate(plan):
            info = phase_info(key)
            progress.phase = f"{i + 1}/{len(plan)} {key}"
            current = (key, time.time())
            session.operator_event(Kind.OPERATOR, Level.INFO, f"demo phase {i + 1}/{len(plan)} {key}: begin")
            meter.begin(key)
            result = run_mission(session, mission, steps=steps)
            why = _failure(result.steps, len(steps), session, current[1])
            rec = meter.finish(
                info.title,
                info.kind,
                not why,
                why,
                [r.line() for r in result.steps],
                args.roll_distance_m if info.kind == "roll" else math.nan,
            )
            current = None
            records.append(rec)
            session.operator_event(
                Kind.OPERATOR,
                Level.INFO if rec.ok else Level.ERROR,
                f"demo phase {i + 1}/{len(plan)} {key}: {'ok' if rec.ok else 'FAILED: ' + rec.reason}",
            )
            progress.line(_phase_line(i + 1, len(plan), rec))
            if why:
                code = 1
                break
        progress.finished = True
    except (KeyboardInterrupt, _TerminatedError) as exc:
        interrupted = True
        reason = (progress.abort_reason if progress is not None else "") or (
            "interrupted by SIGINT (Ctrl-C)" if isinstance(exc, KeyboardInterrupt) else f"stopped by {exc}"
        )
        code = 1 if progress is not None and progress.abort_reason else 130
        setup_error = reason
    except (ChildError, LinkError, OSError) as exc:
        code = 2
        setup_error = str(exc)
    except Exception as exc:  # a bug: still stop everything and write what was measured
        code = 1
        setup_error = f"{type(exc).__name__}: {exc} (traceback in logs/demo_error.txt)"
        with contextlib.suppress(OSError):
            (out / "logs").mkdir(parents=True, exist_ok=True)
            (out / "logs" / "demo_error.txt").write_text(traceback.format_exc())
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C must not skip the clean-up
        if progress is not None:
            progress.stop()
        if meter is not None and current is not None:
            info = phase_info(current[0])
            with contextlib.suppress(RuntimeError):  # interrupted inside finish: already closed
                records.append(meter.finish(info.title, info.kind, False, setup_error or "interrupted"))
        if meter is not None:
            meter.stop()
        children.stop_all()
        vehicle_s = session.fleet.t_vehicle_s if session is not None else 0.0
        if session is not None:
            session.close()
        for s, h in old.items():
            signal.signal(s, h)
    if setup_error:
        say(f"demo: {setup_error}", file=sys.stderr, flush=True)
    done = {r.key for r in records}
    stopped_before = bool(setup_error) and (not records or records[-1].ok)  # between two phases
    for key, _steps in plan:
        if key not in done:
            info = phase_info(key)
            why = f"not run ({setup_error})" if stopped_before else "not run"
            stopped_before = False
            records.append(PhaseRecord(key, info.title, info.kind, False, why, ran=False))
    meta = MissionMeta(
        mission=mission.name,
        world=args.world,
        terrain=TERRAIN,
        seed=args.seed,
        roll_distance_m=args.roll_distance_m,
        roll_rate_rad_s=args.roll_rate_rad_s,
        started_utc=started,
        wall_s=time.monotonic() - wall0,
        vehicle_s=vehicle_s,
        outputs={
            "recording": str(out / "mission.rrd"),
            "tlog": str(out / "mission.tlog"),
            "logs": str(out / "logs"),
        },
        processes=process_info(children, out),
        interrupted=interrupted,
    )
    roll = next((r for r in records if r.kind == "roll" and r.ran), None)
    model = model_figures(cfg, summarise(records, args.roll_distance_m), roll, TERRAIN)
    report = build_report(meta, records, model)
    paths = write_report(out, report)
    s = report["summary"]
    say(
        f"demo: {'completed' if s['ok'] else 'FAILED'} in {meta.wall_s:.0f} s wall "
        f"({meta.vehicle_s:.0f} s vehicle); rolled {_num(s['rolled_m'])} m of {args.roll_distance_m:g}; "
        f"J/m per Cobot rolling {_num(s['rolling_J_per_m_per_cobot'])}, flying "
        f"{_num(s['flying_J_per_m_per_cobot'])}; report {paths[1]}",
        flush=True,
    )
    return code


def _num(x: Any) -> str:
    return f"{x:.2f}" if isinstance(x, float) else "–"


def _phase_line(i: int, n: int, rec: PhaseRecord) -> str:
    parts = [f"phase {i}/{n} {rec.key}: {'ok' if rec.ok else 'FAILED'} in {rec.duration_s:.1f} s vehicle"]
    for c in rec.cobots:
        battery = f"battery {c.battery_end_pct:.1f}%"
        parts.append(f"Cobot {c.sysid} {c.distance_m:.1f} m {c.energy_J:.0f} J {battery}")
    line = "; ".join(parts)
    return line + (f"\n    why: {rec.reason}" if rec.reason else "")
