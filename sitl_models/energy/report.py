"""The sweep's numbers as CSV and JSON (non-finite values written as empty CSV cells / JSON null)."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from .model import EnergyModel
from .optimum import Optimum
from .sweep import HeatMap, RangeCurves


def clean(x: Any) -> Any:
    """JSON-safe: floats that are not finite become None, numpy scalars become Python numbers."""
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return clean(x.tolist())
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def options_dict(model: EnergyModel) -> dict[str, Any]:
    return {f.name: getattr(model.options, f.name) for f in dataclasses.fields(model.options)}


def battery_dict(model: EnergyModel) -> dict[str, Any]:
    return {
        "capacity_energy_J": model.capacity_energy_J,
        "paper_stated_energy_J": model.paper_energy_J,
        "one_battery_energy_J_used": model.battery_energy_J,
        "roll_energy_J": model.roll_energy_J,
        "fly_energy_J": model.fly_energy_J,
    }


def optimum_dict(model: EnergyModel, opt: Optimum) -> dict[str, Any]:
    """What ``energy optimum --json`` prints: the result, and the range with the paper's energy."""
    paper_scale = model.paper_energy_J / model.battery_energy_J
    return {
        "mode": opt.mode,
        "optimal_speed_m_s": opt.speed_m_s,
        "power_W": opt.power_W,
        "max_range_km": opt.range_km,
        "max_range_km_with_paper_energy": opt.range_km * paper_scale,
        "energy_J": opt.energy_J,
        "speed_at_search_bound": opt.at_bound,
        "inputs": {"slope_deg": opt.slope_deg, "crr": opt.crr},
    }


def write_curves_csv(path: Path, curves: RangeCurves) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["speed_m_s", "roll_power_W", "roll_range_km", "fly_power_W", "fly_range_km"])
        for row in zip(
            curves.speed_m_s,
            curves.roll_power_W,
            curves.roll_range_m / 1e3,
            curves.fly_power_W,
            curves.fly_range_m / 1e3,
            strict=True,
        ):
            w.writerow(["" if not np.isfinite(x) else f"{x:.9g}" for x in row])
    return path


def write_heatmap_csv(path: Path, hm: HeatMap, f_static_N: np.ndarray) -> Path:
    cols = {
        "slope_deg": np.broadcast_to(hm.slope_deg[None, :], hm.roll_range_m.shape),
        "crr": np.broadcast_to(hm.crr[:, None], hm.roll_range_m.shape),
        "static_resistance_N": f_static_N,
        "roll_speed_m_s": hm.roll_speed_m_s,
        "roll_power_W": hm.roll_power_W,
        "roll_range_km": hm.roll_range_m / 1e3,
        "fly_speed_m_s": np.broadcast_to(hm.fly_speed_m_s[None, :], hm.roll_range_m.shape),
        "fly_power_W": np.broadcast_to(hm.fly_power_W[None, :], hm.roll_range_m.shape),
        "fly_range_km": np.broadcast_to(hm.fly_range_m[None, :], hm.roll_range_m.shape) / 1e3,
        "diff_km": hm.diff_m / 1e3,
    }
    table = np.stack([np.asarray(c, dtype=np.float64).ravel() for c in cols.values()], axis=1)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(cols))
        for row in table:
            w.writerow(["" if not np.isfinite(x) else f"{x:.9g}" for x in row])
    return path


def write_transition_csv(path: Path, crr: np.ndarray, slope_deg: np.ndarray) -> Path:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["crr", "transition_slope_deg"])
        for c, s in zip(crr, slope_deg, strict=True):
            w.writerow([f"{c:.9g}", "" if not np.isfinite(s) else f"{s:.9g}"])
    return path


def heatmap_summary(hm: HeatMap) -> dict[str, Any]:
    d = hm.diff_m / 1e3

    def span(a: np.ndarray) -> list[float]:
        return [float(np.nanmin(a)), float(np.nanmax(a))]

    i_best = np.unravel_index(int(np.nanargmax(d)), d.shape)
    i_worst = np.unravel_index(int(np.nanargmin(d)), d.shape)
    return {
        "n_slope": int(hm.slope_deg.size),
        "n_crr": int(hm.crr.size),
        "slope_deg": span(hm.slope_deg),
        "crr": span(hm.crr),
        "diff_km": span(d),
        "diff_km_max_at": {"slope_deg": float(hm.slope_deg[i_best[1]]), "crr": float(hm.crr[i_best[0]])},
        "diff_km_min_at": {"slope_deg": float(hm.slope_deg[i_worst[1]]), "crr": float(hm.crr[i_worst[0]])},
        "roll_range_km": span(hm.roll_range_m / 1e3),
        "fly_range_km": span(hm.fly_range_m / 1e3),
        "roll_speed_m_s": span(hm.roll_speed_m_s),
        "fly_speed_m_s": span(hm.fly_speed_m_s),
        "rolling_better_fraction": float(np.mean(d > 0.0)),
    }


def write_json(path: Path, doc: dict[str, Any]) -> Path:
    path.write_text(json.dumps(clean(doc), indent=2) + "\n", encoding="utf-8")
    return path
