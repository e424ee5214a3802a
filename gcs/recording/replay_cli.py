"""``shapeshifter replay run.tlog --save run.rrd``: a tlog back into a rerun recording."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from companion.airframe import ConfigError, load_airframe
from companion.airframe.cli import add_config_arguments
from gcs.app import GcsOptions, new_recorder
from gcs.cli import add_view_arguments, viewer_from_args
from gcs.viz.batching import FILE
from gcs.viz.viewer import ViewerError

from .replay import replay_tlog
from .tlog import TlogError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_config_arguments(parser)
    parser.add_argument("tlog", type=Path, help="the .tlog to replay (MAVProxy format)")
    add_view_arguments(parser)
    parser.add_argument("--gcs-sysid", type=int, default=255, help="sysid the recording GCS sent with (255)")


def run(args: argparse.Namespace) -> int:
    try:
        cfg = load_airframe(args.world, args.overrides)
    except ConfigError as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 2
    if not args.tlog.is_file():
        print(f"replay: {args.tlog}: no such file", file=sys.stderr)
        return 2
    try:
        viewer = viewer_from_args(args)
    except ViewerError as exc:
        print(f"replay: {exc}", file=sys.stderr)
        return 1
    options = GcsOptions(
        save_rrd=args.save,
        terrain=args.terrain,
        slope_deg=args.slope_deg,
        cobots=tuple(args.cobots),
        gcs_sysid=args.gcs_sysid,
        batching=FILE,  # offline: large chunks whatever the sinks (the viewer is not watching live)
    )
    recorder = new_recorder(cfg, options, viewer)
    try:
        stats = replay_tlog(args.tlog, recorder)
    except TlogError as exc:
        print(f"replay: {args.tlog}: {exc}", file=sys.stderr)
        return 1
    finally:
        recorder.rec.flush(timeout_sec=30.0)
    c = stats.counters
    print(
        f"replayed {stats.records} records ({stats.messages} messages, {c.rejected} rejected: "
        f"{c.malformed} malformed, {c.truncated} truncated, {c.unknown_id} unknown ids"
        + (
            f"; {stats.bad_time} records with a timestamp that is not a time skipped"
            if stats.bad_time
            else ""
        )
        + ") "
        f"spanning {stats.last_wall_s - stats.first_wall_s:.1f} s"
        + (f" into {args.save}" if args.save else "")
    )
    if viewer is not None:
        if viewer.web_url:
            print(f"web viewer: {viewer.web_url}  (Ctrl-C to stop)")
        try:
            while viewer.running():
                time.sleep(0.5)
        except KeyboardInterrupt:
            pass
        finally:
            recorder.close()
            viewer.stop()
    else:
        recorder.close()
    return 0
