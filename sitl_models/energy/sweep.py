"""Range against velocity, the terrain heat map (rolling minus flying) and the transition line.

The heat map optimises the speed in every cell and still runs in well under a second for
200 x 200 cells, because of two facts of the model (optimum.py):

* the flying optimum depends on the slope only: one optimisation per column;
* the rolling power depends on (slope, C_rr) only through F_s = 2 m g (sin theta + C_rr cos theta):
  the optimum speed v*(F_s) is a smooth function of one variable. We solve it exactly (grid plus
  golden section) on ``nodes`` values of F_s spanning the map, interpolate v* per cell (log-log,
  piecewise linear), and evaluate each cell's power and range exactly at that speed. Since R is
  flat at its maximum, the range error is second order in the speed error (tests compare with a
  per-cell scalar optimiser; bench/energy_heatmap.py times both).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from .model import EnergyModel, fly_power_W, range_m, roll_power_W, static_resistance_N
from .optimum import optimal_fly, optimal_roll, optimal_roll_from_resistance

Array = NDArray[np.float64]

PAPER_SLOPE_DEG = (-0.5, 2.0)
PAPER_CRR = (0.01, 0.2)
DEFAULT_NODES = 129
_CELL_CHUNK = 8192


@dataclass(frozen=True, slots=True)
class HeatMap:
    """Optimal-speed ranges over slope (columns) x C_rr (rows). Ranges in m, speeds m/s, power W."""

    slope_deg: Array  # (Ns,)
    crr: Array  # (Nc,)
    roll_speed_m_s: Array  # (Nc, Ns)
    roll_power_W: Array
    roll_range_m: Array
    fly_speed_m_s: Array  # (Ns,): flying does not depend on C_rr
    fly_power_W: Array
    fly_range_m: Array

    @property
    def diff_m(self) -> Array:
        """Rolling range minus flying range (m), the paper's heat map."""
        out: Array = self.roll_range_m - self.fly_range_m[None, :]
        return out


def roll_speeds_by_resistance(model: EnergyModel, f_static_N: Array, nodes: int = DEFAULT_NODES) -> Array:
    """v*(F_s) per element, from exact optima at ``nodes`` geometric values of F_s (log-log interp)."""
    fs = np.asarray(f_static_N, dtype=np.float64)
    out = np.zeros_like(fs)
    pos = fs > 0.0
    if np.any(pos):
        lo, hi = float(fs[pos].min()), float(fs[pos].max())
        f_nodes = np.geomspace(lo, hi, nodes) if hi > lo else np.array([lo])
        v_nodes = optimal_roll_from_resistance(model, f_nodes).speed_m_s
        if f_nodes.size == 1:
            out[pos] = v_nodes[0]
        else:
            out[pos] = np.exp(np.interp(np.log(fs[pos]), np.log(f_nodes), np.log(v_nodes)))
    if np.any(~pos):
        out[~pos] = optimal_roll_from_resistance(model, fs[~pos]).speed_m_s
    return out


def heatmap(
    model: EnergyModel,
    slope_deg: Array,
    crr: Array,
    nodes: int = DEFAULT_NODES,
    progress: bool = False,
) -> HeatMap:
    """Per-cell optimal rolling and flying ranges over the slope x C_rr grid."""
    slopes = np.asarray(slope_deg, dtype=np.float64)
    crrs = np.asarray(crr, dtype=np.float64)
    th = np.radians(slopes)
    fly = optimal_fly(model, th)
    fs: Array = static_resistance_N(model, th[None, :], crrs[:, None])
    v_roll = roll_speeds_by_resistance(model, fs, nodes)
    flat_v, flat_f = v_roll.ravel(), fs.ravel()
    p_flat: Array = np.empty_like(flat_v)
    chunks = range(0, flat_v.size, _CELL_CHUNK)
    for start in tqdm(chunks, desc="rolling cells", unit="chunk", disable=not progress, leave=False):
        sl = slice(start, start + _CELL_CHUNK)
        coasting = flat_f[sl] <= 0.0
        p = roll_power_W(model, flat_v[sl], np.where(coasting, 1.0, flat_f[sl]))
        p_flat[sl] = np.where(coasting, 0.0, p)
    p_roll = p_flat.reshape(v_roll.shape)
    return HeatMap(
        slope_deg=slopes,
        crr=crrs,
        roll_speed_m_s=v_roll,
        roll_power_W=p_roll,
        roll_range_m=range_m(model.roll_energy_J, v_roll, p_roll),
        fly_speed_m_s=fly.speed_m_s,
        fly_power_W=fly.power_W,
        fly_range_m=fly.range_m,
    )


def paper_grid(n_slope: int = 200, n_crr: int = 200) -> tuple[Array, Array]:
    """The paper's window: slope -0.5..+2 deg, C_rr 0.01..0.2."""
    return np.linspace(*PAPER_SLOPE_DEG, n_slope), np.linspace(*PAPER_CRR, n_crr)


@dataclass(frozen=True, slots=True)
class RangeCurves:
    """Range (m) and power (W) against speed for one terrain case, with both optima."""

    slope_deg: float
    crr: float
    speed_m_s: Array
    roll_power_W: Array
    roll_range_m: Array
    fly_power_W: Array
    fly_range_m: Array
    roll_best_speed_m_s: float
    roll_best_range_m: float
    roll_best_power_W: float
    fly_best_speed_m_s: float
    fly_best_range_m: float
    fly_best_power_W: float


def range_curves(model: EnergyModel, slope_deg: float, crr: float, speed_m_s: Array) -> RangeCurves:
    """The paper's range-against-velocity figure for one terrain (default: flat consolidated soil)."""
    th = math.radians(slope_deg)
    fs = float(static_resistance_N(model, th, crr))
    v = np.asarray(speed_m_s, dtype=np.float64)
    p_roll = roll_power_W(model, v, fs)
    p_fly = fly_power_W(model, v, th)
    roll = optimal_roll(model, th, crr)
    fly = optimal_fly(model, th)
    return RangeCurves(
        slope_deg=slope_deg,
        crr=crr,
        speed_m_s=v,
        roll_power_W=p_roll,
        roll_range_m=range_m(model.roll_energy_J, v, p_roll),
        fly_power_W=p_fly,
        fly_range_m=range_m(model.fly_energy_J, v, p_fly),
        roll_best_speed_m_s=float(roll.speed_m_s),
        roll_best_range_m=float(roll.range_m),
        roll_best_power_W=float(roll.power_W),
        fly_best_speed_m_s=float(fly.speed_m_s),
        fly_best_range_m=float(fly.range_m),
        fly_best_power_W=float(fly.power_W),
    )


def transition_slopes_deg(
    model: EnergyModel,
    crr: Array,
    slope_lo_deg: float = -0.5,
    slope_hi_deg: float = 40.0,
    iterations: int = 40,
    progress: bool = False,
) -> Array:
    """Per C_rr, the slope (deg) where the optimal rolling and flying ranges are equal.

    Bisection on the sign of R_roll* - R_fly* (positive on the gentle side); NaN where the sign
    does not change inside [slope_lo_deg, slope_hi_deg].
    """
    c = np.asarray(crr, dtype=np.float64)

    def diff(slope: Array) -> Array:
        th = np.radians(slope)
        out: Array = optimal_roll(model, th, c).range_m - optimal_fly(model, th).range_m
        return out

    lo = np.full_like(c, slope_lo_deg)
    hi = np.full_like(c, slope_hi_deg)
    d_lo, d_hi = diff(lo), diff(hi)
    valid = (d_lo > 0.0) & (d_hi < 0.0)
    for _ in tqdm(range(iterations), desc="transition line", disable=not progress, leave=False):
        mid = 0.5 * (lo + hi)
        positive = diff(mid) > 0.0
        lo = np.where(positive, mid, lo)
        hi = np.where(positive, hi, mid)
    return np.where(valid, 0.5 * (lo + hi), np.nan)


def zero_crossings(hm: HeatMap) -> list[tuple[float, float]]:
    """Points (slope_deg, crr) where the heat map's difference changes sign along each row."""
    d = hm.diff_m
    points: list[tuple[float, float]] = []
    for i, c in enumerate(hm.crr):
        row = d[i]
        idx = np.nonzero(np.sign(row[:-1]) * np.sign(row[1:]) < 0)[0]
        for k in idx:
            s0, s1 = hm.slope_deg[k], hm.slope_deg[k + 1]
            t = row[k] / (row[k] - row[k + 1])
            points.append((float(s0 + t * (s1 - s0)), float(c)))
    return points
