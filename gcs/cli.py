"""``shapeshifter gcs``: the operator console with the rerun live view and the recordings.

shapeshifter gcs                                  # udpin:0.0.0.0:14550, native viewer, console
shapeshifter gcs --save run.rrd --tlog run.tlog   # headless: records, console on stdin
shapeshifter gcs --serve-web                      # web viewer on 127.0.0.1 (URL printed)
shapeshifter gcs --mission hop.toml --save run.rrd  # run a mission file, exit 0 if it completed
shapeshifter gcs --duration 60 --save run.rrd     # record for 60 s, no console
"""

from __future__ import annotations

import argparse
import datetime as dt
import signal
import sys
import threading
from pathlib import Path
from typing import Any

from gcs.link.signing import default_gcs_state_path, load_key
from gcs.link.udp import LinkError
from gcs.operator.mission_file import MissionError, load_mission, run_mission
from gcs.viz.viewer import ViewerError, ViewerProcess, serve_web, spawn_native
from sitl_models.config import ConfigError, load_config
from sitl_models.config.cli import add_config_arguments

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


def run(args: argparse.Namespace) -> int:
    try:
        cfg = load_config(args.world, args.overrides)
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
    try:
        session = open_gcs(cfg, options)
    except (LinkError, ViewerError, ValueError) as exc:  # SigningError is a ValueError
        print(f"gcs: {exc}", file=sys.stderr)
        return 1
    stop = threading.Event()

    def on_signal(_signum: int, _frame: Any) -> None:
        stop.set()
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_signal)
    code = 0
    try:
        print(
            f"gcs: listening on {options.connect} (local {session.link.local_address[0]}:"
            f"{session.link.local_address[1]})",
            flush=True,
        )
        if options.tlog is not None:
            print(f"gcs: tlog {options.tlog}", flush=True)
        if session.viewer is not None and session.viewer.web_url:
            print(f"gcs: web viewer {session.viewer.web_url}", flush=True)
        if mission is not None:
            session.wait_for_cobots(tuple(args.cobots), args.wait_cobots)
            result = run_mission(session, mission, on_step=lambda r: print(r.line(), flush=True))
            print(f"mission {mission.name}: {'completed' if result.ok else 'FAILED'}", flush=True)
            code = 0 if result.ok else 1
        elif args.duration is not None:
            stop.wait(args.duration)
        else:
            from gcs.operator.console import run_console

            run_console(session)
    except KeyboardInterrupt:
        print("\ngcs: stopping", flush=True)
    finally:
        signal.signal(signal.SIGTERM, old)
        session.close()
        c = session.decoder.counters
        print(
            f"gcs: {c.messages} messages received, {c.rejected} rejected ({c.malformed} malformed, "
            f"{c.truncated} truncated, {c.unknown_id} unknown ids, {c.signature_rejected} bad signatures)",
            flush=True,
        )
        if session.signing is not None:
            s = session.signing.stats
            print(
                f"gcs: signing: {s.signed_out} signed out, {s.accepted} accepted; rejected: "
                f"{s.unsigned_rejected} unsigned, {s.bad_signature} bad signature, {s.replayed} replayed, "
                f"{s.stale} stale; {s.unsigned_accepted} unsigned accepted",
                flush=True,
            )
    return code
