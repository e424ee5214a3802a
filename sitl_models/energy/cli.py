"""``shapeshifter energy``: the optimal speed and range of one case, or the whole sweep.

    shapeshifter energy optimum --mode roll --slope-deg 0 --crr 0.01 --json
    shapeshifter energy sweep --out out/energy          # PNG + .rrd + CSV + JSON

Every subcommand takes --world/--set (config overrides) and the model options of
``EnergyOptions`` (--roll-area, --roll-inflow, ...). Bad input: a message on stderr and exit 2.
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from companion.airframe.cli import add_config_arguments
from companion.airframe.loader import ConfigError, dump_effective, load_airframe

from . import plots, report
from .model import (
    EnergyModel,
    EnergyOptions,
    EnergySource,
    FlyAreaAngle,
    ModelError,
    RollArea,
    RollInflow,
    build_model,
    static_resistance_N,
)
from .optimum import MODES, optimum
from .sweep import PAPER_CRR, PAPER_SLOPE_DEG, heatmap, range_curves, transition_slopes_deg, zero_crossings


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    """The model options (docs/energy_model.md derives each default)."""
    g = p.add_argument_group("model options (docs/energy_model.md)")
    g.add_argument("--roll-area", choices=[e.value for e in RollArea], default=RollArea.MEAN.value)
    g.add_argument("--roll-inflow", choices=[e.value for e in RollInflow], default=RollInflow.KINEMATIC.value)
    g.add_argument(
        "--fly-area-angle", choices=[e.value for e in FlyAreaAngle], default=FlyAreaAngle.TO_VELOCITY.value
    )
    g.add_argument("--alpha-sign", type=float, choices=[1.0, -1.0], default=1.0)
    g.add_argument("--lever-arm-m", type=float, default=None, help="default: c = a/sqrt(2) from config")
    g.add_argument(
        "--battery-energy",
        choices=[e.value for e in EnergySource],
        default=EnergySource.CAPACITY.value,
        help="capacity x voltage (default) or the paper's stated 870 kJ",
    )
    g.add_argument("--roll-batteries", type=int, default=2)
    g.add_argument("--fly-batteries", type=int, default=1)
    g.add_argument("--usable-fraction", type=float, default=1.0)
    g.add_argument("--phi-samples", type=int, default=16)


def options_from_args(args: argparse.Namespace) -> EnergyOptions:
    return EnergyOptions(
        lever_arm_m=args.lever_arm_m,
        roll_area=RollArea(args.roll_area),
        roll_inflow=RollInflow(args.roll_inflow),
        fly_area_angle=FlyAreaAngle(args.fly_area_angle),
        alpha_sign=args.alpha_sign,
        roll_batteries=args.roll_batteries,
        fly_batteries=args.fly_batteries,
        energy_source=EnergySource(args.battery_energy),
        usable_fraction=args.usable_fraction,
        phi_samples=args.phi_samples,
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="energy_command", metavar="{optimum,sweep}")
    po = sub.add_parser("optimum", help="optimal speed, its power and the maximum range for one case")
    add_config_arguments(po)
    add_model_arguments(po)
    po.add_argument("--mode", choices=MODES, required=True)
    po.add_argument("--slope-deg", type=float, default=0.0, help="uphill positive (default 0)")
    po.add_argument(
        "--crr", type=float, default=None, help="rolling resistance (default pair.rolling_resistance)"
    )
    po.add_argument("--json", action="store_true", help="print one JSON object")
    ps = sub.add_parser("sweep", help="range-vs-velocity, heat map, transition line: PNG, .rrd, CSV, JSON")
    add_config_arguments(ps)
    add_model_arguments(ps)
    ps.add_argument("--out", type=Path, required=True, help="output directory (created)")
    ps.add_argument("--n-slope", type=int, default=200)
    ps.add_argument("--n-crr", type=int, default=200)
    ps.add_argument("--slope-min-deg", type=float, default=PAPER_SLOPE_DEG[0])
    ps.add_argument("--slope-max-deg", type=float, default=PAPER_SLOPE_DEG[1])
    ps.add_argument("--crr-min", type=float, default=PAPER_CRR[0])
    ps.add_argument("--crr-max", type=float, default=PAPER_CRR[1])
    ps.add_argument(
        "--curve-slope-deg", type=float, default=0.0, help="terrain of the range-vs-velocity curve"
    )
    ps.add_argument("--curve-crr", type=float, default=None, help="default pair.rolling_resistance")
    ps.add_argument("--transition-points", type=int, default=21, help="C_rr values on the transition line")
    ps.add_argument("--no-rrd", action="store_true", help="skip the rerun recording")


def _inputs(args: argparse.Namespace, model: EnergyModel) -> dict[str, Any]:
    return {
        "world": args.world,
        "overrides": list(args.overrides),
        "options": report.options_dict(model),
        "battery": report.battery_dict(model),
    }


def _run_optimum(args: argparse.Namespace, model: EnergyModel, crr: float) -> int:
    opt = optimum(model, args.mode, args.slope_deg, crr)
    doc = report.optimum_dict(model, opt)
    doc["inputs"].update(_inputs(args, model))
    if args.json:
        print(json.dumps(report.clean(doc)))
        return 0
    print(
        f"{opt.mode} on {args.world}, slope {opt.slope_deg:g} deg, C_rr {opt.crr:g}: optimal speed "
        f"{opt.speed_m_s:.4f} m/s, electrical power {opt.power_W:.4f} W, max range {opt.range_km:.2f} km "
        f"(energy {opt.energy_J / 1e3:.2f} kJ; with the paper's {model.paper_energy_J / 1e3:.0f} kJ per "
        f"battery: {doc['max_range_km_with_paper_energy']:.1f} km)"
    )
    return 0


def _check_window(args: argparse.Namespace) -> None:
    for name in ("n_slope", "n_crr", "transition_points"):
        if getattr(args, name) < 2:
            raise ModelError(f"--{name.replace('_', '-')} must be >= 2")
    if not (-45.0 < args.slope_min_deg < args.slope_max_deg < 45.0):
        raise ModelError("slope window must satisfy -45 < --slope-min-deg < --slope-max-deg < 45")
    if not (0.0 <= args.crr_min < args.crr_max <= 1.0):
        raise ModelError("C_rr window must satisfy 0 <= --crr-min < --crr-max <= 1")


def _run_sweep(args: argparse.Namespace, model: EnergyModel, curve_crr: float) -> int:
    _check_window(args)
    out: Path = args.out
    out.mkdir(parents=True, exist_ok=True)
    slopes = np.linspace(args.slope_min_deg, args.slope_max_deg, args.n_slope)
    crrs = np.linspace(args.crr_min, args.crr_max, args.n_crr)
    t0 = time.perf_counter()
    hm = heatmap(model, slopes, crrs, progress=True)
    t_heatmap = time.perf_counter() - t0
    curves = range_curves(model, args.curve_slope_deg, curve_crr, np.geomspace(0.01, 4.0, 240))
    c_line = np.linspace(args.crr_min, args.crr_max, args.transition_points)
    line = transition_slopes_deg(model, c_line, -10.0, 40.0, progress=True)
    contour = zero_crossings(hm)
    fs = static_resistance_N(model, np.radians(slopes)[None, :], crrs[:, None])
    window = (args.slope_min_deg, args.slope_max_deg, args.crr_min, args.crr_max)
    writers: dict[str, Callable[[], Path]] = {
        "range_vs_velocity_png": lambda: plots.plot_range_vs_velocity(
            curves, out / "range_vs_velocity.png", args.world
        ),
        "heatmap_png": lambda: plots.plot_heatmap(hm, out / "heatmap.png", args.world),
        "transition_png": lambda: plots.plot_transition(c_line, line, window, out / "transition.png"),
        "range_vs_velocity_csv": lambda: report.write_curves_csv(out / "range_vs_velocity.csv", curves),
        "heatmap_csv": lambda: report.write_heatmap_csv(out / "heatmap.csv", hm, fs),
        "transition_csv": lambda: report.write_transition_csv(out / "transition.csv", c_line, line),
    }
    files = {name: write() for name, write in tqdm(writers.items(), desc="writing", leave=False)}
    paper_scale = model.paper_energy_J / model.battery_energy_J
    best = {
        mode: {
            "optimal_speed_m_s": getattr(curves, f"{mode}_best_speed_m_s"),
            "power_W": getattr(curves, f"{mode}_best_power_W"),
            "max_range_km": getattr(curves, f"{mode}_best_range_m") / 1e3,
            "max_range_km_with_paper_energy": getattr(curves, f"{mode}_best_range_m") / 1e3 * paper_scale,
        }
        for mode in ("roll", "fly")
    }
    doc: dict[str, Any] = {
        "command": "shapeshifter energy " + " ".join(shlex.quote(a) for a in sys.argv[2:]),
        **_inputs(args, model),
        "range_vs_velocity": {"slope_deg": args.curve_slope_deg, "crr": curve_crr, **best},
        "heatmap": {**report.heatmap_summary(hm), "seconds": t_heatmap},
        "zero_contour_slope_deg_crr": contour,
        "transition_line": {"crr": c_line, "slope_deg": line, "search_slope_deg": [-10.0, 40.0]},
    }
    r, f, d = best["roll"], best["fly"], doc["heatmap"]["diff_km"]
    summary = (
        f"# Shapeshifter energy sweep ({args.world})\n\n"
        f"* rolling optimum: {r['max_range_km']:.1f} km at {r['optimal_speed_m_s']:.3f} m/s\n"
        f"* flying optimum: {f['max_range_km']:.2f} km at {f['optimal_speed_m_s']:.3f} m/s\n"
        f"* heat map range difference (roll - fly): {d[0]:.1f} .. {d[1]:.1f} km\n"
    )
    if not args.no_rrd:
        pngs = {k.removesuffix("_png"): v for k, v in files.items() if k.endswith("_png")}
        files["rrd"] = plots.write_rrd(out / "energy.rrd", curves, hm, contour, pngs, summary)
    doc["files"] = {k: str(v) for k, v in files.items()}
    report.write_json(out / "energy.json", doc)
    print(summary + f"* heat map {args.n_crr} x {args.n_slope} in {t_heatmap:.3f} s\n* written to {out}")
    return 0


def run(args: argparse.Namespace) -> int:
    if getattr(args, "print_config", False):
        print(dump_effective(args.world, args.overrides))
        return 0
    command = getattr(args, "energy_command", None)
    if command is None:
        print("usage: shapeshifter energy {optimum,sweep} ... (see --help)", file=sys.stderr)
        return 2
    try:
        cfg = load_airframe(args.world, args.overrides)
        model = build_model(cfg, options_from_args(args))
        crr_arg = args.crr if command == "optimum" else args.curve_crr
        crr = cfg.pair.rolling_resistance if crr_arg is None else float(crr_arg)
        if not math.isfinite(crr):
            raise ModelError(f"C_rr must be finite, got {crr}")
        if command == "optimum":
            return _run_optimum(args, model, crr)
        return _run_sweep(args, model, crr)
    except (ConfigError, ModelError) as exc:
        print(f"shapeshifter energy: {exc}", file=sys.stderr)
        return 2
