"""``shapeshifter gcs``: the operator console with the rerun live view and the recordings.

shapeshifter gcs                                  # udpin:0.0.0.0:14550, native viewer, console
shapeshifter gcs --save run.rrd --tlog run.tlog   # headless: records, console on stdin
shapeshifter gcs --serve-web                      # web viewer on 127.0.0.1 (URL printed)
shapeshifter gcs --mission hop.toml --save run.rrd  # run a mission file, exit 0 if it completed
shapeshifter gcs --duration 60 --save run.rrd     # record for 60 s, no console

SIGINT (Ctrl-C), SIGTERM or SIGHUP stop it: the first ends the console, the recording or the
mission; any later one is only recorded while it closes the tlog and the ``.rrd`` and stops its
viewer. Exit code 0 for a recording or console session stopped so (stopping is how it ends), 128 +
the first signal for an interrupted ``--mission``, 1 for a failed mission or start. Its viewer is
SIGKILLed by the kernel if the GCS dies (Linux; :mod:`gcs.viz.viewer`).
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as dt
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path

from companion.airframe import ConfigError, load_airframe
from companion.airframe.cli import add_config_arguments, console_main
from gcs.link.signing import default_gcs_state_path, load_key
from gcs.link.udp import LinkError
from gcs.operator.mission_file import MissionError, load_mission, run_mission
from gcs.session.session import GcsSession
from gcs.viz.viewer import ViewerError, ViewerProcess, serve_web, spawn_native
from shapeshifter import children as launcher
from shapeshifter.stop_signals import StopSignals

from .app import GcsOptions, open_gcs

TERRAINS = ("flat", "slope", "sotra", "sotra-flank")


def _cobot_list(text: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected sysids like 1,2 -- got {text!r}") from None


def add_view_arguments(parser: argparse.ArgumentParser) -> None:
    """Where the rerun recording goes (shared by ``gcs`` and ``replay``)."""
    parser.add_argument(
        "--save", type=Path, default=None, metavar="FILE.rrd", help="record into an .rrd file"
    )
    parser.add_argument("--serve-web", action="store_true", help="serve rerun's web viewer on 127.0.0.1")
    parser.add_argument(
        "--spawn", action="store_true", help="start the native rerun viewer (default without --save)"
    )
    parser.add_argument("--web-port", type=int, default=9090, help="web viewer HTTP port (0: free port)")
    parser.add_argument("--grpc-port", type=int, default=0, help="viewer gRPC port (0: free port)")
    parser.add_argument(
        "--terrain", choices=TERRAINS, default="flat", help="ground drawn in the scene (as the SITL)"
    )
    parser.add_argument("--slope-deg", type=float, default=5.0, help="slope of --terrain slope")
    parser.add_argument(
        "--cobots", type=_cobot_list, default=[1, 2], help="sysids laid out in the blueprint (1,2)"
    )


def viewer_mode(args: argparse.Namespace) -> str:
    if args.serve_web:
        return "web"
    if args.spawn or args.save is None:
        return "spawn"
    return "none"


def viewer_from_args(args: argparse.Namespace) -> ViewerProcess | None:
    mode = viewer_mode(args)
    if mode == "web":
        return serve_web(args.grpc_port, args.web_port)
    if mode == "spawn":
        return spawn_native(args.grpc_port)
    return None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument(
        "--connect",
        default="udpin:0.0.0.0:14550",
        help="udpin:HOST:PORT (listen, as QGC) or udpout:HOST:PORT (default udpin:0.0.0.0:14550)",
    )
    parser.add_argument(
        "--tlog",
        default="auto",
        metavar="FILE.tlog",
        help="record every MAVLink message (auto: gcs-<UTC time>.tlog here; none: off)",
    )
    add_view_arguments(parser)
    parser.add_argument(
        "--key",
        type=Path,
        default=None,
        metavar="FILE",
        help="MAVLink 2 signing key, 32 bytes or 64 hex (shapeshifter keygen): as sitl and companion --key",
    )
    parser.add_argument(
        "--accept-unsigned",
        action="store_true",
        help="with --key: take unsigned frames too (counted); default: rejected and counted",
    )
    parser.add_argument(
        "--signing-state",
        type=Path,
        default=None,
        metavar="FILE",
        help="signing timestamps kept across restarts (default KEY.gcs.state)",
    )
    parser.add_argument("--mission", type=Path, default=None, help="run this mission file (TOML), then exit")
    parser.add_argument(
        "--crr-map",
        type=Path,
        default=None,
        metavar="FILE",
        help="on exit, write the C_rr learnt along the track as a ground map (shapeshifter plan --crr-map)",
    )
    parser.add_argument(
        "--duration", type=float, default=None, help="record for this many seconds, no console"
    )
    parser.add_argument(
        "--wait-cobots",
        type=float,
        default=10.0,
        help="before a mission, wait this long (s) for the --cobots heartbeats",
    )


def _tlog_path(text: str) -> Path | None:
    if text == "none":
        return None
    if text == "auto":
        return Path(f"gcs-{dt.datetime.now(dt.UTC).strftime('%Y%m%dT%H%M%SZ')}.tlog")
    return Path(text)


def _say(text: str, *, err: bool = False) -> None:
    """A line on stdout (stderr) that never raises: after SIGHUP the terminal may be gone."""
    with contextlib.suppress(OSError, ValueError):
        print(text, file=sys.stderr if err else sys.stdout, flush=True)


def run(args: argparse.Namespace) -> int:
    try:
        cfg = load_airframe(args.world, args.overrides)
    except ConfigError as exc:
        print(f"gcs: {exc}", file=sys.stderr)
        return 2
    mission = None
    if args.mission is not None:
        try:
            mission = load_mission(args.mission)
        except MissionError as exc:
            print(f"gcs: {exc}", file=sys.stderr)
            return 2
    key = None
    if args.key is not None:
        try:
            key = load_key(args.key)
        except (OSError, ValueError) as exc:
            print(f"gcs: {exc}", file=sys.stderr)
            return 2
    elif args.accept_unsigned or args.signing_state is not None:
        print("gcs: --accept-unsigned and --signing-state need --key", file=sys.stderr)
        return 2
    options = GcsOptions(
        connect=args.connect,
        save_rrd=args.save,
        tlog=_tlog_path(args.tlog),
        viewer=viewer_mode(args),
        web_port=args.web_port,
        grpc_port=args.grpc_port,
        terrain=args.terrain,
        slope_deg=args.slope_deg,
        cobots=tuple(args.cobots),
        signing_key=key,
        signing_state=args.signing_state or (default_gcs_state_path(args.key) if args.key else None),
        accept_unsigned=args.accept_unsigned,
    )
    # Installed for good: once the clean-up began, every signal is only recorded (never raised).
    stops = StopSignals().install()
    session: GcsSession | None = None
    outcome: BaseException | None = None
    code = 0
    try:
        session = open_gcs(cfg, options)
        _say(
            f"gcs: listening on {options.connect} (local {session.link.local_address[0]}:"
            f"{session.link.local_address[1]})"
        )
        if options.tlog is not None:
            _say(f"gcs: tlog {options.tlog}")
        if session.viewer is not None and session.viewer.web_url:
            _say(f"gcs: web viewer {session.viewer.web_url}")
        if mission is not None:
            code = 1  # until it has run to its end
            session.wait_for_cobots(tuple(args.cobots), args.wait_cobots)
            result = run_mission(session, mission, on_step=lambda r: _say(r.line()))
            _say(f"mission {mission.name}: {'completed' if result.ok else 'FAILED'}")
            code = 0 if result.ok else 1
        elif args.duration is not None:
            time.sleep(args.duration)
        else:
            from gcs.operator.console import run_console

            run_console(session)
    except BaseException as exc:  # classified below, where no signal can raise any more
        outcome = exc
    finally:
        stops.shielded = True  # first: a plain store, no call before it where a handler could raise
    if isinstance(outcome, KeyboardInterrupt) or stops.received:
        how = f" ({', '.join(stops.names())})" if stops.received else ""
        _say(f"\ngcs: stopping{how}")
        if mission is not None and stops.received:  # an interrupted mission: 130, 143, 129
            code = 128 + stops.received[0]
    elif isinstance(outcome, LinkError | ViewerError | ValueError) and session is None:  # SigningError too
        _say(f"gcs: {outcome}", err=True)
        code = 1
    elif outcome is not None:
        _say("".join(traceback.format_exception(outcome)), err=True)
        code = 1
    if session is not None:
        try:
            session.close()
        except Exception as exc:
            _say(f"gcs: closing the session: {type(exc).__name__}: {exc}", err=True)
            code = code or 1
        if args.crr_map is not None:
            ground = session.fleet.ground
            try:
                ground.write(args.crr_map)
                _say(f"gcs: ground map {args.crr_map}: {len(ground.points)} C_rr estimates")
            except OSError as exc:
                _say(f"gcs: cannot write the ground map {args.crr_map}: {exc}", err=True)
                code = code or 1
        c = session.decoder.counters
        _say(
            f"gcs: {c.messages} messages received, {c.rejected} rejected ({c.malformed} malformed, "
            f"{c.truncated} truncated, {c.unknown_id} unknown ids, {c.signature_rejected} bad signatures)"
        )
        if session.signing is not None:
            s = session.signing.stats
            _say(
                f"gcs: signing: {s.signed_out} signed out, {s.accepted} accepted; rejected: "
                f"{s.unsigned_rejected} unsigned, {s.bad_signature} bad signature, {s.replayed} replayed, "
                f"{s.stale} stale; {s.unsigned_accepted} unsigned accepted"
            )
    launcher.stop_all()  # a viewer started before a signal ended open_gcs
    stops.ignore()  # all done: a signal while the interpreter exits must not turn `code` into -15
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """``shapeshifter-gcs``: the GCS's own console script (the same as ``shapeshifter gcs``)."""
    return console_main("shapeshifter-gcs", __doc__ or "", add_arguments, run, argv)


if __name__ == "__main__":
    sys.exit(main())
