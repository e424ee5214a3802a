"""The speed that maximises steady range, vectorised over many terrain cases at once.

Range R(v) = E v / P(v) for each case. We evaluate it on one shared, geometric speed grid, take each
case's best grid point, and refine inside the bracket of its two neighbours by golden-section
search (all cases advance together, one power evaluation per iteration). R is unimodal in v for
these models (induced power falls and drag power rises with speed); a best point on the grid's
edge is reported as ``at_bound``.

Structure that makes the 200 x 200 heat map cheap (see ``sweep.py``): the flying optimum depends on
the slope only, and the rolling one on (slope, C_rr) only through the static resistance
F_s = 2 m g (sin theta + C_rr cos theta).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .model import (
    EnergyModel,
    ModelError,
    fly_power_W,
    range_m,
    roll_drag_area_m2,
    roll_power_W,
    static_resistance_N,
)

Array = NDArray[np.float64]

SPEED_MIN_M_S = 0.01
SPEED_MAX_M_S = 20.0
GRID_POINTS = 72
GOLDEN_ITERATIONS = 36
_INV_PHI = (math.sqrt(5.0) - 1.0) / 2.0

MODES = ("roll", "fly")


def speed_grid_m_s(n: int = GRID_POINTS, lo: float = SPEED_MIN_M_S, hi: float = SPEED_MAX_M_S) -> Array:
    return np.geomspace(lo, hi, n)


@dataclass(frozen=True, slots=True)
class OptimumArrays:
    """Per case: optimal speed (m/s), power there (W), range (m), and whether it sits on a bound."""

    speed_m_s: Array
    power_W: Array
    range_m: Array
    at_bound: NDArray[np.bool_]


def maximise_range(
    power_fn: Callable[[Array], Array], energy_J: float, shape: tuple[int, ...], grid: Array | None = None
) -> OptimumArrays:
    """Maximise E v / P(v) per case; ``power_fn(v)`` takes v of shape ``shape + (k,)``."""
    v_grid = speed_grid_m_s() if grid is None else grid
    vg = np.broadcast_to(v_grid, (*shape, v_grid.size))
    r = range_m(energy_J, vg, power_fn(np.ascontiguousarray(vg)))
    r = np.where(np.isnan(r), -np.inf, r)
    j = np.argmax(r, axis=-1)
    at_bound = (j == 0) | (j == v_grid.size - 1)
    lo = v_grid[np.maximum(j - 1, 0)]
    hi = v_grid[np.minimum(j + 1, v_grid.size - 1)]

    def f(v: Array) -> Array:
        out = range_m(energy_J, v, power_fn(v[..., None])[..., 0])
        return np.where(np.isnan(out), -np.inf, out)

    x1 = hi - _INV_PHI * (hi - lo)
    x2 = lo + _INV_PHI * (hi - lo)
    f1, f2 = f(x1), f(x2)
    for _ in range(GOLDEN_ITERATIONS):
        left = f1 >= f2  # the maximum lies in [lo, x2]
        hi = np.where(left, x2, hi)
        lo = np.where(left, lo, x1)
        new = np.where(left, hi - _INV_PHI * (hi - lo), lo + _INV_PHI * (hi - lo))
        f_new = f(new)
        x1, f1, x2, f2 = (
            np.where(left, new, x2),
            np.where(left, f_new, f2),
            np.where(left, x1, new),
            np.where(left, f1, f_new),
        )
    best_v = np.where(f1 >= f2, x1, x2)
    best_v = np.where(np.max(r, axis=-1) > np.maximum(f1, f2), v_grid[j], best_v)
    p = power_fn(best_v[..., None])[..., 0]
    return OptimumArrays(best_v, p, range_m(energy_J, best_v, p), at_bound)


def optimal_fly(model: EnergyModel, slope_rad: ArrayLike) -> OptimumArrays:
    """Best speed for one flying Cobot per slope (independent of C_rr)."""
    th = np.asarray(slope_rad, dtype=np.float64)
    return maximise_range(lambda v: fly_power_W(model, v, th[..., None]), model.fly_energy_J, th.shape)


def optimal_roll_from_resistance(model: EnergyModel, f_static_N: ArrayLike) -> OptimumArrays:
    """Best speed for the rolling pair per static resistance F_s (N); F_s <= 0: unbounded range.

    With F_s <= 0 the pair coasts at the speed where drag cancels F_s (zero torque, zero power):
    reported as that speed, 0 W and an infinite range.
    """
    fs = np.asarray(f_static_N, dtype=np.float64)
    positive = fs > 0.0
    safe = np.where(positive, fs, 1.0)
    opt = maximise_range(lambda v: roll_power_W(model, v, safe[..., None]), model.roll_energy_J, fs.shape)
    area = float(np.mean(roll_drag_area_m2(model)))
    v_coast = np.sqrt(np.maximum(-fs, 0.0) / (model.drag_k_kg_m3 * area))
    return OptimumArrays(
        np.where(positive, opt.speed_m_s, v_coast),
        np.where(positive, opt.power_W, 0.0),
        np.where(positive, opt.range_m, np.inf),
        np.where(positive, opt.at_bound, False),
    )


def optimal_roll(model: EnergyModel, slope_rad: ArrayLike, crr: ArrayLike) -> OptimumArrays:
    """Best speed for the rolling pair per (slope, C_rr), through F_s."""
    return optimal_roll_from_resistance(model, static_resistance_N(model, slope_rad, crr))


@dataclass(frozen=True, slots=True)
class Optimum:
    """One case's optimum, with the inputs that produced it (what ``energy optimum`` prints)."""

    mode: str
    slope_deg: float
    crr: float
    speed_m_s: float
    power_W: float
    range_m: float
    energy_J: float
    at_bound: bool

    @property
    def range_km(self) -> float:
        return self.range_m / 1000.0


def check_case(mode: str, slope_deg: float, crr: float) -> None:
    """Refuse inputs the model has no meaning for, naming the bad one."""
    if mode not in MODES:
        raise ModelError(f"unknown mode {mode!r}; choose roll or fly")
    if not (math.isfinite(slope_deg) and -45.0 < slope_deg < 45.0):
        raise ModelError(f"slope_deg must be finite and within (-45, 45) degrees, got {slope_deg}")
    if not (math.isfinite(crr) and 0.0 <= crr <= 1.0):
        raise ModelError(f"crr must be within [0, 1], got {crr}")


def optimum(model: EnergyModel, mode: str, slope_deg: float, crr: float) -> Optimum:
    """The optimal speed, its power and the maximum range for one terrain case."""
    check_case(mode, slope_deg, crr)
    th = math.radians(slope_deg)
    opt = optimal_roll(model, th, crr) if mode == "roll" else optimal_fly(model, th)
    return Optimum(
        mode=mode,
        slope_deg=slope_deg,
        crr=crr,
        speed_m_s=float(opt.speed_m_s),
        power_W=float(opt.power_W),
        range_m=float(opt.range_m),
        energy_J=model.energy_J(mode),
        at_bound=bool(opt.at_bound),
    )
