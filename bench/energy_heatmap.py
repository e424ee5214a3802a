"""Benchmark: the paper's 200 x 200 energy heat map with the speed optimised in every cell.

Ours: ``sweep.heatmap`` (flying optimum per slope column; rolling optimum through the one-variable
reduction F_s = 2 m g (sin th + C_rr cos th), exact optima on 129 nodes, each cell evaluated exactly
at its interpolated speed). Peer, measured in the same run: a per-cell scalar optimiser --
``scipy.optimize.minimize_scalar`` (bounded Brent, xatol 1e-6 on log v) on the same power model,
for both modes, on a subgrid of cells spread over the map, timed and scaled to the 40 000 cells.
Also reports the largest relative difference between the two in range on that subgrid.

    .venv/bin/python bench/energy_heatmap.py [--repeat 5] [--sub 6]

Prints one JSON object as its last line: seconds, brute_force_seconds, speedup, ...
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
from scipy.optimize import minimize_scalar

from companion.airframe import load_airframe
from sitl_models.energy.model import EnergyModel, build_model, fly_power_W, roll_power_W
from sitl_models.energy.sweep import heatmap, paper_grid


def _scalar_cell(model: EnergyModel, mode: str, slope_rad: float, crr: float) -> float:
    """One cell by brute force: bounded Brent on -range(log v) over the whole speed window."""
    fs = model.pair_mass_kg * model.gravity_m_s2 * (math.sin(slope_rad) + crr * math.cos(slope_rad))
    energy = model.energy_J(mode)

    def neg_range(log_v: float) -> float:
        v = math.exp(log_v)
        p = float(roll_power_W(model, v, fs)) if mode == "roll" else float(fly_power_W(model, v, slope_rad))
        return -energy * v / p if p > 0.0 and math.isfinite(p) else 0.0

    res = minimize_scalar(neg_range, bounds=(math.log(0.01), math.log(5.0)), method="bounded",
                          options={"xatol": 1e-6})  # fmt: skip
    return float(-res.fun)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sub", type=int, default=6, help="brute force on sub x sub cells")
    args = ap.parse_args()
    model = build_model(load_airframe("titan"))
    slopes, crrs = paper_grid(200, 200)
    heatmap(model, slopes[:8], crrs[:8])  # warm-up: imports, allocator
    times = []
    hm = None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        hm = heatmap(model, slopes, crrs)
        times.append(time.perf_counter() - t0)
    assert hm is not None
    idx = np.linspace(0, 199, args.sub).round().astype(int)
    t0 = time.perf_counter()
    roll_ref = np.array(
        [[_scalar_cell(model, "roll", math.radians(slopes[j]), crrs[i]) for j in idx] for i in idx]
    )
    t_roll = time.perf_counter() - t0
    t0 = time.perf_counter()
    fly_ref = np.array([_scalar_cell(model, "fly", math.radians(slopes[j]), 0.0) for j in idx])
    t_fly = time.perf_counter() - t0
    n_cells = slopes.size * crrs.size
    # the brute force optimises both modes in every cell (it does not know flying ignores C_rr)
    brute = (t_roll / idx.size**2 + t_fly / idx.size) * n_cells
    ours_roll = hm.roll_range_m[np.ix_(idx, idx)]
    rel_roll = float(np.max(np.abs(ours_roll / roll_ref - 1.0)))
    rel_fly = float(np.max(np.abs(hm.fly_range_m[idx] / fly_ref - 1.0)))
    seconds = min(times)
    print(json.dumps({
        "seconds": seconds,
        "seconds_median": float(np.median(times)),
        "brute_force_seconds": brute,
        "speedup": brute / seconds,
        "cells": n_cells,
        "brute_force_subgrid_cells": int(idx.size**2),
        "brute_force_seconds_per_cell": brute / n_cells,
        "max_rel_range_diff_roll": rel_roll,
        "max_rel_range_diff_fly": rel_fly,
        "ours_better_or_equal": bool(np.all(ours_roll >= roll_ref * (1 - 1e-9))),
        "peer": "scipy.optimize.minimize_scalar(bounded) per cell, roll and fly",
        "machine": {"cpus": os.cpu_count(), "load_1min": os.getloadavg()[0],
                    "python": platform.python_version()},
    }))  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
