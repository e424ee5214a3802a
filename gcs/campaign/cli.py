"""``shapeshifter campaign``: many docking attempts (or runs of any mission file) with randomised
inputs, each an isolated SITL + companion + headless GCS on free ports, in parallel on Ray.

    shapeshifter campaign docking --runs 50 --workers 2 --out campaign_out
    shapeshifter campaign docking --mission gcs/missions/titan_demo.toml --runs 4
    shapeshifter campaign docking --runs 500 --address auto       # an existing Ray cluster

Writes ``runs.csv`` (``runs.parquet`` with pyarrow), ``summary.json``, ``success_vs_offset.png``
and ``campaign.rrd`` into ``--out``, each run's logs under ``--out/runs/run_NNNN/``
(docs/campaigns.md). Exit code 0 when every run produced a row (failed runs included), 2 for bad
options.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from .inputs import FAULTS, Ranges, draw


def _fault(text: str) -> tuple[int, str]:
    k, sep, fault = text.partition("=")
    kind, colon, cap = fault.partition(":")
    try:
        ok = bool(sep) and k.strip().isdigit() and kind in FAULTS[1:] and (not colon or float(cap) > 0)
    except ValueError:
        ok = False
    if not ok:
        raise argparse.ArgumentTypeError(f"expected RUN=crash, RUN=hang or RUN=hang:SECONDS, got {text!r}")
    return int(k), fault


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from companion.airframe.cli import add_config_arguments

    add_config_arguments(parser)
    parser.add_argument("kind", choices=("docking",), help="what to attempt (docking)")
    parser.add_argument("--runs", type=int, default=20, help="number of runs (default 20)")
    parser.add_argument("--workers", type=int, default=2, help="runs at a time on a local Ray (default 2)")
    parser.add_argument("--address", default=None, help="an existing Ray cluster ('auto', ray://host:10001)")
    parser.add_argument("--seed", type=int, default=0, help="campaign seed: run k draws from (seed, k)")
    parser.add_argument(
        "--mission", type=Path, default=None, help="a GCS mission file instead of a docking attempt"
    )
    parser.add_argument("--max-offset-m", type=float, default=2.0, help="largest approach offset drawn (2 m)")
    parser.add_argument(
        "--descent-rate",
        type=float,
        nargs=2,
        default=(0.1, 0.4),
        metavar=("LO", "HI"),
        help="the top's descent rate onto the base is drawn from [LO, HI] m/s (0.1 0.4)",
    )
    parser.add_argument(
        "--vehicle-timeout-s",
        type=float,
        default=150.0,
        help="a run's vehicle-time limit: the SITL stops after it (150 s)",
    )
    parser.add_argument(
        "--wall-cap-s",
        type=float,
        default=900.0,
        help="a run still going after this wall time is killed, a failure (900 s)",
    )
    parser.add_argument("--bin-m", type=float, default=0.5, help="offset bin of the summary (0.5 m)")
    parser.add_argument(
        "--out", type=Path, default=Path("campaign_out"), help="output folder (./campaign_out)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument(
        "--fault", type=_fault, action="append", default=[], metavar="RUN=FAULT", help=argparse.SUPPRESS
    )  # tests: run RUN gets an impossible setting or freezes (hang:S: stopped after S s of wall time)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from .runner import run_on_ray
    from .summary import plot, summarise, write_rrd, write_table

    try:
        if not 1 <= args.runs <= 100_000:
            raise ValueError(f"--runs must be in 1..100000, got {args.runs}")
        if not 1 <= args.workers <= 1024:
            raise ValueError(f"--workers must be in 1..1024, got {args.workers}")
        if args.mission is not None and not args.mission.is_file():
            raise ValueError(f"--mission {args.mission}: no such file")
        if not (args.wall_cap_s > 0 and args.vehicle_timeout_s > 0 and args.bin_m > 0):
            raise ValueError("--wall-cap-s, --vehicle-timeout-s and --bin-m must be > 0")
        ranges = Ranges(args.max_offset_m, tuple(args.descent_rate))
    except ValueError as exc:
        print(f"shapeshifter campaign: {exc}", file=sys.stderr)
        return 2
    mission = args.mission.resolve() if args.mission is not None else None
    specs = draw(args.runs, args.seed, ranges, mission, args.vehicle_timeout_s, dict(args.fault))
    out: Path = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    wall0 = time.monotonic()
    bar = tqdm(total=len(specs), desc="campaign runs", unit="run", disable=args.no_progress, file=sys.stderr)
    counts = {"ok": 0, "failed": 0}

    def on_row(row: dict[str, Any]) -> None:
        counts["ok" if row["outcome"] == "success" else "failed"] += 1
        bar.set_postfix(counts, refresh=False)
        bar.update(1)
        if row["outcome"] != "success":
            bar.write(f"run {row['run']}: failed: {row['reason']}")

    try:
        rows = run_on_ray(
            specs,
            out,
            workers=args.workers,
            wall_cap_s=args.wall_cap_s,
            address=args.address,
            world=args.world,
            overrides=tuple(args.overrides),
            on_row=on_row,
        )
    finally:
        bar.close()
    wall_s = time.monotonic() - wall0
    summary = summarise(rows, wall_s, args.workers, args.bin_m)
    summary["seed"] = args.seed
    summary["kind"] = args.kind if mission is None else f"mission {mission}"
    paths = write_table(rows, out)
    paths.append(plot(rows, summary, out / "success_vs_offset.png"))
    paths.append(write_rrd(rows, summary, out / "campaign.rrd"))
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    print(
        f"campaign: {summary['runs']} runs, {summary['successes']} succeeded "
        f"({summary['success_rate']:.0%}) in {wall_s:.0f} s wall on {args.workers} workers; "
        f"{', '.join(p.name for p in paths)} and summary.json in {out}/"
    )
    return 0 if len(rows) == len(specs) else 1
