"""The analytic energy model beside the demo's measurement (``sitl_models.energy``)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from companion.airframe import Airframe

from .report import PhaseRecord


def ground_slope_deg(roll: PhaseRecord | None, terrain: str) -> float | None:
    """Mean slope of the simulated ground between the roll's ends (the terrain the SITL uses)."""
    if roll is None:
        return None
    from sitl_models.api import terrain_by_name

    (n0, e0, _), (n1, e1, _) = roll.pair_start_ned_m, roll.pair_end_ned_m
    horizontal = math.hypot(n1 - n0, e1 - e0)
    if not (math.isfinite(horizontal) and horizontal > 0.0):
        return None
    t = terrain_by_name(terrain)
    return math.degrees(math.atan2(t.height_m(n1, e1) - t.height_m(n0, e0), horizontal))


def model_figures(
    cfg: Airframe, summary: dict[str, Any], roll: PhaseRecord | None, terrain: str
) -> dict[str, Any]:
    """The analytic energy model (sitl_models.energy) at the roll's measured mean speed on the
    ground's slope, and the least energy per metre any steady flight can reach (at its best speed)."""
    from sitl_models.api import build_model, fly_power_W, roll_power_W, static_resistance_N

    model = build_model(cfg)
    out: dict[str, Any] = {}
    v = summary.get("roll_mean_speed_m_s")
    slope = ground_slope_deg(roll, terrain)
    out["roll_ground_slope_deg"] = slope
    if v and slope is not None and v > 0:
        fs = static_resistance_N(model, math.radians(slope), cfg.pair.rolling_resistance)
        p = float(roll_power_W(model, v, fs))
        out["rolling_J_per_m_per_cobot_at_mean_speed"] = p / v / 2.0
        out["rolling_power_W_pair_at_mean_speed"] = p
    speeds = np.linspace(0.1, 1.6, 151)
    jpm = np.asarray(fly_power_W(model, speeds, 0.0)) / speeds
    k = int(np.nanargmin(jpm))
    out["flying_J_per_m_per_cobot_best"] = float(jpm[k])
    out["flying_best_speed_m_s"] = float(speeds[k])
    out["rolling_resistance"] = cfg.pair.rolling_resistance
    return out
