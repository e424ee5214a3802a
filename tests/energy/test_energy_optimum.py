"""Range-maximising speed and the heat map, against a per-case scalar optimiser (scipy)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from companion.airframe import load_airframe
from sitl_models.energy import range_remaining_m
from sitl_models.energy.model import (
    EnergyModel,
    ModelError,
    build_model,
    fly_power_W,
    roll_power_W,
    static_resistance_N,
)
from sitl_models.energy.optimum import optimal_roll_from_resistance, optimum
from sitl_models.energy.sweep import heatmap, paper_grid, transition_slopes_deg, zero_crossings

CFG = load_airframe("titan")
MODEL = build_model(CFG)


def _scalar_best(model: EnergyModel, mode: str, slope_deg: float, crr: float) -> tuple[float, float]:
    """Brute force: bounded Brent on -R(v) over a log-speed, per case (the benchmark's peer)."""
    th = math.radians(slope_deg)
    fs = float(static_resistance_N(model, th, crr))

    def neg_range(log_v: float) -> float:
        v = math.exp(log_v)
        p = float(roll_power_W(model, v, fs)) if mode == "roll" else float(fly_power_W(model, v, th))
        return -model.energy_J(mode) * v / p if p > 0 and math.isfinite(p) else 0.0

    grid = np.log(np.geomspace(0.01, 20.0, 200))
    j = int(np.argmin([neg_range(x) for x in grid]))
    res = minimize_scalar(neg_range, bounds=(grid[max(j - 1, 0)], grid[min(j + 1, 199)]), method="bounded",
                          options={"xatol": 1e-10})  # fmt: skip
    return math.exp(res.x), -res.fun


@pytest.mark.parametrize(
    ("mode", "slope_deg", "crr"),
    [("roll", 0.0, 0.01), ("roll", -0.5, 0.01), ("roll", 2.0, 0.2), ("roll", 1.0, 0.1),
     ("fly", 0.0, 0.01), ("fly", -0.5, 0.2), ("fly", 2.0, 0.01)],
)  # fmt: skip
def test_optimum_matches_a_scalar_optimiser(mode: str, slope_deg: float, crr: float) -> None:
    opt = optimum(MODEL, mode, slope_deg, crr)
    v_ref, r_ref = _scalar_best(MODEL, mode, slope_deg, crr)
    assert opt.range_m == pytest.approx(r_ref, rel=1e-8)
    assert opt.speed_m_s == pytest.approx(v_ref, rel=1e-3)
    assert not opt.at_bound
    assert opt.range_m == pytest.approx(opt.energy_J * opt.speed_m_s / opt.power_W)


def test_flying_optimum_does_not_depend_on_crr() -> None:
    a, b = optimum(MODEL, "fly", 1.0, 0.01), optimum(MODEL, "fly", 1.0, 0.2)
    assert a.speed_m_s == b.speed_m_s
    assert a.range_m == b.range_m


def test_rolling_on_firm_flat_ground_beats_flying_and_loose_sand_uphill_does_not() -> None:
    assert optimum(MODEL, "roll", 0.0, 0.01).range_m > 5 * optimum(MODEL, "fly", 0.0, 0.01).range_m
    assert optimum(MODEL, "roll", 2.0, 0.2).range_m < optimum(MODEL, "fly", 2.0, 0.2).range_m


def test_heatmap_matches_per_cell_scalar_optimisation_on_a_subgrid() -> None:
    slopes, crrs = paper_grid(40, 30)
    hm = heatmap(MODEL, slopes, crrs)
    for i in (0, 11, 29):
        for j in (0, 17, 39):
            v_ref, r_ref = _scalar_best(MODEL, "roll", float(slopes[j]), float(crrs[i]))
            assert hm.roll_range_m[i, j] == pytest.approx(r_ref, rel=1e-7)
            assert hm.roll_speed_m_s[i, j] == pytest.approx(v_ref, rel=2e-3)
        _v_fly, r_fly = _scalar_best(MODEL, "fly", float(slopes[j]), 0.0)
        assert hm.fly_range_m[j] == pytest.approx(r_fly, rel=1e-8)
    assert hm.diff_m.shape == (30, 40)
    assert hm.diff_m[0, 0] > 0 > hm.diff_m[-1, -1]


def test_zero_contour_and_transition_line_agree() -> None:
    slopes, crrs = paper_grid(60, 40)
    hm = heatmap(MODEL, slopes, crrs)
    points = zero_crossings(hm)
    assert points, "the paper's window holds a transition line"
    c = np.array([p[1] for p in points[:: max(1, len(points) // 4)]])
    s_line = transition_slopes_deg(MODEL, c, -10.0, 40.0)
    s_grid = np.array([p[0] for p in points[:: max(1, len(points) // 4)]])
    assert s_line == pytest.approx(s_grid, abs=0.05)  # grid spacing 0.042 deg, linear interpolation
    for crr, s in zip(c, s_line, strict=True):
        r = optimum(MODEL, "roll", float(s), float(crr)).range_m
        f = optimum(MODEL, "fly", float(s), float(crr)).range_m
        assert r == pytest.approx(f, rel=1e-6)


def test_downhill_steeper_than_rolling_resistance_coasts() -> None:
    fs = static_resistance_N(MODEL, math.radians(-2.0), 0.01)
    assert fs < 0
    opt = optimal_roll_from_resistance(MODEL, np.array([float(fs)]))
    assert opt.range_m[0] == math.inf
    assert opt.power_W[0] == 0.0
    drag_area = (2 / math.pi) * (0.16 + 0.4) * 0.4
    assert opt.speed_m_s[0] == pytest.approx(math.sqrt(-fs / (MODEL.drag_k_kg_m3 * drag_area)))
    assert float(roll_power_W(MODEL, opt.speed_m_s[0], fs)) == pytest.approx(0.0, abs=1e-12)


def test_range_remaining_is_linear_in_energy_and_matches_optimum() -> None:
    roll = optimum(MODEL, "roll", 0.0, CFG.pair.rolling_resistance)
    assert range_remaining_m(CFG, roll.energy_J, "roll") == pytest.approx(roll.range_m, rel=1e-5)
    assert range_remaining_m(CFG, roll.energy_J / 4, "roll") == pytest.approx(roll.range_m / 4, rel=1e-5)
    rng = np.random.default_rng(3)
    for slope, crr in zip(rng.uniform(-0.4, 12.0, 12), rng.uniform(0.01, 0.3, 12), strict=True):
        for mode in ("roll", "fly"):
            exact = optimum(MODEL, mode, float(slope), float(crr))
            table = range_remaining_m(CFG, exact.energy_J, mode, slope_deg=float(slope), crr=float(crr))
            assert table == pytest.approx(exact.range_m, rel=1e-5), (mode, slope, crr)
    steep = optimum(MODEL, "fly", 44.0, 0.01)  # outside the table: the exact optimum
    steep_table = range_remaining_m(CFG, steep.energy_J, "fly", slope_deg=44.0)
    assert steep_table == pytest.approx(steep.range_m, rel=1e-9)
    assert math.isnan(range_remaining_m(CFG, math.nan, "fly"))
    assert math.isnan(range_remaining_m(CFG, 10.0, "roll", slope_deg=math.nan))
    assert range_remaining_m(CFG, -5.0, "fly") == 0.0
    assert range_remaining_m(CFG, 10.0, "roll", slope_deg=-3.0) == math.inf
    with pytest.raises(ModelError, match="mode"):
        range_remaining_m(CFG, 10.0, "swim")


@pytest.mark.parametrize(
    ("mode", "slope", "crr", "word"),
    [("swim", 0.0, 0.01, "mode"), ("roll", math.nan, 0.01, "slope"), ("roll", 60.0, 0.01, "slope"),
     ("roll", 0.0, -0.1, "crr"), ("fly", 0.0, math.inf, "crr")],
)  # fmt: skip
def test_bad_cases_are_refused(mode: str, slope: float, crr: float, word: str) -> None:
    with pytest.raises(ModelError, match=word):
        optimum(MODEL, mode, slope, crr)
