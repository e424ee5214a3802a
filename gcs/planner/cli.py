"""``shapeshifter plan``: roll or fly, and how fast, along a straight leg over a terrain.

    shapeshifter plan --terrain slope --slope-deg 3 --crr 0.05 --from 0,0 --to 1000,0 --json
    shapeshifter plan --terrain sotra-flank --crr-map ground.json --from 0,0 --to 2000,0 --max-time 3000

The ground's C_rr comes from ``--crr`` (uniform) or ``--crr-map FILE`` (sitl_models/ground.py),
never from the simulator's own field. Bad input: one line on stderr naming it, exit 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

from companion.airframe.cli import add_config_arguments
from companion.airframe.loader import ConfigError, load_airframe
from sitl_models.api import (
    TERRAIN_NAMES,
    CrrField,
    GroundError,
    ModelError,
    build_model,
    load_crr_field,
    terrain_by_name,
    uniform_field,
)

from .plan import Plan, PlanError, plan_route
from .route import MAX_SEGMENT_M, SAMPLE_M, RouteError, split_route

DEFAULT_CRR = 0.02


def _point(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        n, e = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected N,E in metres (e.g. 0,0), got {text!r}") from None
    if not (math.isfinite(n) and math.isfinite(e)):
        raise argparse.ArgumentTypeError(f"N,E must be finite numbers, got {text!r}")
    return n, e


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--terrain", required=True, help=f"one of {', '.join(TERRAIN_NAMES)}")
    parser.add_argument(
        "--slope-deg", type=float, default=5.0, help="for --terrain slope: uphill to the north"
    )
    parser.add_argument("--from", dest="from_ne", type=_point, required=True, metavar="N,E")
    parser.add_argument("--to", dest="to_ne", type=_point, required=True, metavar="N,E")
    ground = parser.add_mutually_exclusive_group()
    ground.add_argument("--crr", type=float, default=None, help=f"uniform C_rr (default {DEFAULT_CRR})")
    ground.add_argument(
        "--crr-map", default=None, metavar="FILE", help="C_rr map JSON (sitl_models/ground.py)"
    )
    parser.add_argument("--max-time", type=float, default=None, metavar="S", help="time budget, s")
    parser.add_argument(
        "--start",
        choices=["roll", "fly", "any"],
        default="roll",
        help="mode at the start (default roll: docked)",
    )
    parser.add_argument("--max-segment-m", type=float, default=MAX_SEGMENT_M)
    parser.add_argument("--sample-m", type=float, default=SAMPLE_M)
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    add_config_arguments(parser)


def _num(x: float) -> float | None:
    return x if math.isfinite(x) else None  # JSON has no inf: an infeasible always-mode is null


def plan_to_dict(plan: Plan) -> dict[str, Any]:
    return {
        "segments": [
            {
                "start_ne": list(s.start_ne),
                "end_ne": list(s.end_ne),
                "mode": s.mode,
                "speed_m_s": s.speed_m_s,
                "distance_m": s.distance_m,
                "slope_deg": s.slope_deg,
                "crr": s.crr,
                "energy_J": s.energy_J,
                "time_s": s.time_s,
            }
            for s in plan.segments
        ],
        "transitions": [
            {"before_segment": i, "kind": t.kind, "energy_J": t.energy_J, "time_s": t.time_s}
            for i, t in plan.transitions
        ],
        "total_energy_J": plan.total_energy_J,
        "total_time_s": plan.total_time_s,
        "always_roll_J": _num(plan.always_roll_J),
        "always_fly_J": _num(plan.always_fly_J),
        "time_price_J_s": plan.time_price_J_s,
        "undock": {"energy_J": plan.undock.energy_J, "time_s": plan.undock.time_s},
        "dock": {"energy_J": plan.dock.energy_J, "time_s": plan.dock.time_s},
    }


def _print_table(plan: Plan) -> None:
    print(
        f"{'start N,E':>16} {'end N,E':>16} mode {'v m/s':>6} {'d m':>7}"
        f" {'slope':>6} {'C_rr':>6} {'E kJ':>8} {'t s':>7}"
    )
    for s in plan.segments:
        a = f"{s.start_ne[0]:.0f},{s.start_ne[1]:.0f}"
        b = f"{s.end_ne[0]:.0f},{s.end_ne[1]:.0f}"
        print(
            f"{a:>16} {b:>16} {s.mode:<4} {s.speed_m_s:6.2f} {s.distance_m:7.1f} {s.slope_deg:6.2f}"
            f" {s.crr:6.3f} {s.energy_J / 1e3:8.2f} {s.time_s:7.0f}"
        )
    for i, t in plan.transitions:  # ramps are a few J: in J, not kJ
        where = "at the end" if i == len(plan.segments) else f"before segment {i}"
        print(f"{t.kind} {where}: {t.energy_J:.1f} J, {t.time_s:.1f} s")
    roll = "infeasible" if not math.isfinite(plan.always_roll_J) else f"{plan.always_roll_J / 1e3:.1f} kJ"
    fly = "infeasible" if not math.isfinite(plan.always_fly_J) else f"{plan.always_fly_J / 1e3:.1f} kJ"
    print(
        f"total {plan.total_energy_J / 1e3:.1f} kJ in {plan.total_time_s:.0f} s;"
        f" always roll {roll}, always fly {fly}"
    )


def _ground(args: argparse.Namespace) -> CrrField:
    if args.crr_map is not None:
        return load_crr_field(args.crr_map)
    crr = DEFAULT_CRR if args.crr is None else args.crr
    if not math.isfinite(crr):
        raise GroundError(f"--crr must be finite, got {crr}")
    return uniform_field(crr)


def run(args: argparse.Namespace) -> int:
    try:
        if args.terrain not in TERRAIN_NAMES:
            raise PlanError(f"unknown terrain {args.terrain!r}; choose {', '.join(TERRAIN_NAMES)}")
        if not math.isfinite(args.slope_deg):
            raise PlanError(f"--slope-deg must be finite, got {args.slope_deg}")
        terrain = terrain_by_name(args.terrain, args.slope_deg)
        ground = _ground(args)
        model = build_model(load_airframe(args.world, args.overrides))
        segs = split_route(terrain, ground, args.from_ne, args.to_ne, args.sample_m, args.max_segment_m)
        plan = plan_route(model, segs, None if args.start == "any" else args.start, args.max_time)
    except (ConfigError, ModelError, GroundError, RouteError, PlanError, ValueError) as exc:
        print(f"shapeshifter plan: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(plan_to_dict(plan)))
    else:
        _print_table(plan)
    return 0
