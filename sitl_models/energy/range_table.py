"""Range per joule at the optimal speed, tabulated once per configuration, for the vehicle face.

SHAPESHIFTER_ENERGY_STATUS carries range_roll / range_fly at 10 Hz per Cobot, with the terrain
changing under the vehicle; an exact optimisation per call (milliseconds) would cost more than the
physics. The optimum depends, for rolling, on (slope, C_rr) only through the static resistance
F_s = 2 m g (sin theta + C_rr cos theta), and for flying on the slope only, so two 1-D tables
hold it: rolling m/J on ``ROLL_NODES`` geometric values of F_s (log-log interpolation), flying m/J
every ``FLY_SLOPE_STEP_DEG`` over +-``FLY_SLOPE_LIMIT_DEG``. Built once (about 0.2 s) per
(cfg, options), then a call costs microseconds; outside the tables the exact optimum is used.
Tests bound the table's error against ``optimum`` (1e-5 relative).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from companion.airframe.params import Airframe

from .model import EnergyModel, EnergyOptions, ModelError, build_model, static_resistance_N
from .optimum import MODES, optimal_fly, optimal_roll_from_resistance

Array = NDArray[np.float64]

ROLL_NODES = 257
ROLL_F_MIN_N = 1e-4
FLY_SLOPE_STEP_DEG = 0.1
FLY_SLOPE_LIMIT_DEG = 40.0


@dataclass(frozen=True, slots=True)
class RangeTable:
    """Metres per joule at the optimal speed: rolling against F_s, flying against the slope."""

    model: EnergyModel
    log_f_N: Array
    log_roll_m_per_J: Array
    slope_deg: Array
    fly_m_per_J_table: Array

    def roll_m_per_J(self, slope_deg: float, crr: float) -> float:
        fs = float(static_resistance_N(self.model, math.radians(slope_deg), crr))
        if fs <= 0.0:
            return math.inf  # coasting downhill: no power needed at the speed where drag balances
        x = math.log(fs)
        if self.log_f_N[0] <= x <= self.log_f_N[-1]:
            return math.exp(float(np.interp(x, self.log_f_N, self.log_roll_m_per_J)))
        opt = optimal_roll_from_resistance(self.model, np.array([fs]))
        return float(opt.speed_m_s[0] / opt.power_W[0])

    def fly_m_per_J(self, slope_deg: float) -> float:
        if -FLY_SLOPE_LIMIT_DEG <= slope_deg <= FLY_SLOPE_LIMIT_DEG:
            return float(np.interp(slope_deg, self.slope_deg, self.fly_m_per_J_table))
        opt = optimal_fly(self.model, np.array([math.radians(slope_deg)]))
        return float(opt.speed_m_s[0] / opt.power_W[0])


@lru_cache(maxsize=16)
def range_table(cfg: Airframe, options: EnergyOptions) -> RangeTable:
    """The tables for one configuration (cached: configurations are frozen and hashable)."""
    model = build_model(cfg, options)
    f_hi = float(static_resistance_N(model, math.radians(FLY_SLOPE_LIMIT_DEG), 1.0))
    f_nodes = np.geomspace(ROLL_F_MIN_N, f_hi, ROLL_NODES)
    roll = optimal_roll_from_resistance(model, f_nodes)
    n_slope = round(2 * FLY_SLOPE_LIMIT_DEG / FLY_SLOPE_STEP_DEG) + 1
    slopes = np.linspace(-FLY_SLOPE_LIMIT_DEG, FLY_SLOPE_LIMIT_DEG, n_slope)
    fly = optimal_fly(model, np.radians(slopes))
    return RangeTable(
        model=model,
        log_f_N=np.log(f_nodes),
        log_roll_m_per_J=np.log(roll.speed_m_s / roll.power_W),
        slope_deg=slopes,
        fly_m_per_J_table=fly.speed_m_s / fly.power_W,
    )


def range_remaining_m(
    cfg: Airframe,
    energy_J: float,
    mode: str,
    slope_deg: float = 0.0,
    crr: float | None = None,
    options: EnergyOptions | None = None,
) -> float:
    """Range (m) that ``energy_J`` buys at the optimal steady speed, for the vehicle face's
    SHAPESHIFTER_ENERGY_STATUS.range_roll (mode "roll") and .range_fly (mode "fly").

    ``energy_J`` is the energy available to the vehicle in that mode: for "fly" one Cobot's
    battery; for "roll" the batteries that feed the pair's rotors together (each Cobot drives two
    of the four active rotors: pass own + partner's remaining energy, or twice one's own when the
    partner's is not known). ``slope_deg`` is the terrain's slope along the direction of travel
    (uphill positive), ``crr`` defaults to ``cfg.pair.rolling_resistance``. Non-finite energy,
    slope or C_rr gives NaN (the message's "unknown"); energy <= 0 gives 0; a pair on a downhill
    steeper than atan(C_rr) coasts: +inf. An unknown mode raises ``ModelError``.
    """
    if mode not in MODES:
        raise ModelError(f"unknown mode {mode!r}; choose roll or fly")
    c = cfg.pair.rolling_resistance if crr is None else crr
    if not (math.isfinite(energy_J) and math.isfinite(slope_deg) and math.isfinite(c)):
        return math.nan
    if energy_J <= 0.0:
        return 0.0
    table = range_table(cfg, options or EnergyOptions())
    per_joule = table.roll_m_per_J(slope_deg, c) if mode == "roll" else table.fly_m_per_J(slope_deg)
    return energy_J * per_joule
