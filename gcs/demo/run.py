"""``shapeshifter demo``: the full simulated Titan mission from one command (docs/demo.md).

Starts ``shapeshifter sitl`` (two Cobots at the Home-base on the ``sotra-flank`` terrain or the
mission file's ``[mission] terrain``, lockstep,
no GCS link) and ``shapeshifter companion`` (lockstep, on the SITL's API links) as subprocesses on
free UDP ports, each in its own process group, plus a headless GCS in this process
(:class:`~gcs.session.session.GcsSession` recording ``mission.rrd`` and ``mission.tlog``); then flies the
mission file ``gcs/missions/titan_demo.toml`` phase by phase (survey, dock, roll, undock, return),
measures each phase (:mod:`gcs.demo.meter`) and writes ``mission_report.json`` and
``mission_report.md`` (:mod:`gcs.demo.report`; a planned route's energy per run beside the
measurement: :mod:`gcs.demo.planned`) into ``--out``, with the children's output in
``--out/logs``. Every process it started is stopped at the end and the report written: on success,
on a failed phase, on SIGINT (Ctrl-C), SIGTERM or SIGHUP at any moment once it has started a
process -- also a second or third signal during the clean-up, which is recorded, never raised
(:mod:`shapeshifter.stop_signals`, :mod:`gcs.demo.ending`). If the demo itself is SIGKILLed, its
children end on their own within 2 s (:mod:`shapeshifter.children`). Exit code 0 when every phase
passed, 1 when one failed (or the watchdog stopped it), 2 for bad options or a start-up failure,
128 + the first stop signal when one arrived: 130 SIGINT, 143 SIGTERM, 129 SIGHUP.
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import sys
import time
from pathlib import Path
from typing import Any

from companion.airframe import Airframe
from companion.airframe.cli import add_config_arguments
from companion.airframe.loader import ConfigError, load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.fleet.events import Kind, Level
from gcs.fleet.fleet import Fleet
from gcs.operator.mission_file import Mission, MissionError, Step, StepResult, run_mission
from gcs.operator.route_commands import route_planned
from gcs.session.session import GcsSession
from mavlink_dialect.signing_key import load_key
from shapeshifter.stop_signals import StopSignals, signal_name

from .ending import RunState, clean_up, outcome_of
from .energy import model_figures
from .launch import ROOT, SYSIDS, TERRAIN, process_info, start_children
from .meter import PhaseMeter
from .mission import estimate_vehicle_s, find_roll_step, fit_mission, load_demo_mission, phase_info, phases
from .planned import route_figures
from .processes import ChildError, ChildProcesses
from .progress import Progress
from .report import MissionMeta, PhaseRecord, build_report, summarise, write_report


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
    parser.add_argument(
        "--key",
        type=Path,
        metavar="FILE",
        help="MAVLink 2 signing on every link (SITL, companion, GCS) with this key (shapeshifter keygen)",
    )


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
        cfg = load_airframe(args.world, args.overrides)
        mission = fit_mission(load_demo_mission(args.mission), args.roll_distance_m, args.roll_rate_rad_s)
        if args.key is not None:
            load_key(args.key)  # a bad key file is refused before anything starts
        out.mkdir(parents=True, exist_ok=True)
    except (ConfigError, MissionError, ValueError, OSError) as exc:
        print(f"shapeshifter demo: {exc}", file=sys.stderr)
        return 2
    plan = phases(mission)
    terrain = mission.terrain or TERRAIN
    # the roll distance applies to a mission with a 'roll distance' step (a planned route rolls its runs)
    roll_m = args.roll_distance_m if find_roll_step(mission) is not None else math.nan
    total_s = estimate_vehicle_s(args.roll_distance_m, args.roll_rate_rad_s, cfg.pair.cylinder_radius_m)
    # Installed for good: after the clean-up began, every signal is recorded, also once the report
    # is written (a handler put back then would turn a late SIGTERM into exit code -15).
    stops = StopSignals().install()
    st = RunState(out, ChildProcesses(log_dir=out / "logs", cwd=ROOT), stops)
    outcome: BaseException | None = None
    try:
        _fly(st, args, cfg, mission, plan, total_s, wall0, terrain)
    except BaseException as exc:  # classified below, where no signal can raise any more
        outcome = exc
    finally:
        stops.shielded = True  # first: a plain store, no call before it where a handler could raise
    code, reason = outcome_of(st, outcome)
    clean_up(st, reason)
    vehicle_s = st.session.fleet.t_vehicle_s if st.session is not None else 0.0
    if stops.received:  # a stop signal at any moment, also during the clean-up, sets the exit code
        code = 128 + stops.received[0]
        first = signal_name(stops.received[0])
        if not reason:
            reason = f"{first} during the clean-up (all phases had ended)"
        elif first not in reason:
            reason += f" (then {first})"
    if reason:
        st.say(f"demo: {reason}", err=True)
    if len(stops.received) > 1:
        st.say(f"demo: signals during the clean-up (recorded, not raised): {', '.join(stops.names()[1:])}")
    records = st.records
    done = {r.key for r in records}
    stopped_before = bool(reason) and (not records or records[-1].ok)  # between two phases
    for key, _steps in plan:
        if key not in done:
            info = phase_info(key)
            why = f"not run ({reason})" if stopped_before else "not run"
            stopped_before = False
            records.append(PhaseRecord(key, info.title, info.kind, False, why, ran=False))
    meta = MissionMeta(
        mission=mission.name,
        world=args.world,
        terrain=terrain,
        seed=args.seed,
        roll_distance_m=roll_m,
        roll_rate_rad_s=args.roll_rate_rad_s,
        started_utc=started,
        wall_s=time.monotonic() - wall0,
        vehicle_s=vehicle_s,
        outputs={
            "recording": str(out / "mission.rrd"),
            "tlog": str(out / "mission.tlog"),
            "logs": str(out / "logs"),
        },
        processes=process_info(st.children, out),
        interrupted=isinstance(outcome, KeyboardInterrupt) or bool(stops.received),
        stop_reason=reason,
        signals=tuple(stops.names()),
        exit_code=code,
        cleanup_errors=tuple(st.cleanup_errors),
    )
    roll = next((r for r in records if r.kind == "roll" and r.ran), None)
    model = model_figures(cfg, summarise(records, roll_m), roll, terrain)
    route = route_planned(st.session) if st.session is not None else None
    report = build_report(meta, records, model, route_figures(route, plan, records) if route else None)
    paths = write_report(out, report)
    s = report["summary"]
    st.say(
        f"demo: {'completed' if s['ok'] else 'FAILED'} in {meta.wall_s:.0f} s wall "
        f"({meta.vehicle_s:.0f} s vehicle); rolled {_num(s['rolled_m'])} m of {roll_m:g}; "
        f"J/m per Cobot rolling {_num(s['rolling_J_per_m_per_cobot'])}, flying "
        f"{_num(s['flying_J_per_m_per_cobot'])}; report {paths[1]}"
    )
    stops.ignore()  # all done: a signal while the interpreter exits must not turn `code` into -15
    return code


def _fly(
    st: RunState,
    args: argparse.Namespace,
    cfg: Airframe,
    mission: Mission,
    plan: list[tuple[str, tuple[Step, ...]]],
    total_s: float,
    wall0: float,
    terrain: str,
) -> None:
    """Start the GCS and the children, then fly the phases; raises whatever stops the run."""
    children, say = st.children, st.say
    signing_key = load_key(args.key) if args.key is not None else None
    st.session = session = open_gcs(
        cfg,
        GcsOptions(
            connect="udpin:127.0.0.1:0",
            save_rrd=st.out / "mission.rrd",
            tlog=st.out / "mission.tlog",
            viewer="none",
            terrain=terrain,
            cobots=SYSIDS,
            signing_key=signing_key,
            signing_state=st.out / "gcs.signing.state" if signing_key is not None else None,
        ),
    )
    say(f"demo: GCS on udp 127.0.0.1:{session.link.local_address[1]}, recording into {st.out}/")
    limit_s = 4.0 * total_s + 300.0
    start_children(children, args, session.link.local_address[1], st.out, limit_s, terrain=terrain)
    for child in children.children:
        say(f"demo: started {child.name} (pid {child.pid}, own process group)")
    if not session.wait_for_cobots(SYSIDS, timeout_s=60.0):
        raise ChildError("no heartbeat from both Cobots within 60 s (see logs/sitl.log)")
    # Heartbeats come before the first tick; with a cold numba cache the first tick compiles
    # the physics (10-40 s on this machine), and commands sent meanwhile would time out.
    say("demo: waiting for the SITL's clock to run (the first run after a physics change "
        "compiles it with numba: 10-40 s)")  # fmt: skip
    if not session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0):
        raise ChildError("the SITL's clock did not start within 240 s (see logs/sitl.log)")
    say(f"demo: SITL clock running {time.monotonic() - wall0:.1f} s after the start")
    if not session.wait_until(_energy_known, 5.0, wall_timeout_s=20.0):
        say("demo: no SHAPESHIFTER_ENERGY_STATUS yet; energy from BATTERY_STATUS", err=True)

    def check() -> str | None:
        dead = children.check_alive()
        if dead is not None:
            return f"{dead.name} exited with code {dead.returncode()}:\n{dead.tail(8)}"
        return None

    progress = Progress(
        session, total_s, not args.no_progress, check, args.wall_limit_s, on_abort=st.stops.interrupt
    )
    st.progress = progress.start()
    st.meter = meter = PhaseMeter(session, SYSIDS).start()
    for i, (key, steps) in enumerate(plan):
        if st.stops.raised is not None:  # a stop that some library code swallowed
            raise st.stops.raised
        info = phase_info(key)
        progress.phase = f"{i + 1}/{len(plan)} {key}"
        st.current = (key, time.time())
        session.operator_event(Kind.OPERATOR, Level.INFO, f"demo phase {i + 1}/{len(plan)} {key}: begin")
        session.mission_phase(f"{i + 1} {key}")
        meter.begin(key)
        result = run_mission(session, mission, steps=steps)
        why = _failure(result.steps, len(steps), session, st.current[1])
        rec = meter.finish(
            info.title,
            info.kind,
            not why,
            why,
            [r.line() for r in result.steps],
            args.roll_distance_m if info.kind == "roll" else math.nan,
        )
        st.current = None
        st.records.append(rec)
        session.operator_event(
            Kind.OPERATOR,
            Level.INFO if rec.ok else Level.ERROR,
            f"demo phase {i + 1}/{len(plan)} {key}: {'ok' if rec.ok else 'FAILED: ' + rec.reason}",
        )
        session.mission_phase("")
        progress.line(_phase_line(i + 1, len(plan), rec))
        if why:
            st.failed = True
            return
    progress.finished = True


def _num(x: Any) -> str:
    return f"{x:.2f}" if isinstance(x, float) else "–"


def _phase_line(i: int, n: int, rec: PhaseRecord) -> str:
    parts = [f"phase {i}/{n} {rec.key}: {'ok' if rec.ok else 'FAILED'} in {rec.duration_s:.1f} s vehicle"]
    for c in rec.cobots:
        battery = f"battery {c.battery_end_pct:.1f}%"
        parts.append(f"Cobot {c.sysid} {c.distance_m:.1f} m {c.energy_J:.0f} J {battery}")
    line = "; ".join(parts)
    return line + (f"\n    why: {rec.reason}" if rec.reason else "")
