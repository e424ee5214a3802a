"""The Home-base moved onto the synthetic Sotra Patera: one surface, seen from another origin."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl_models.terrain import (
    SOTRA_FLANK_NORTH_M,
    TERRAIN_NAMES,
    SotraPatera,
    terrain_by_name,
    terrain_eval,
)


def test_moved_home_base_sees_the_same_surface_with_height_zero_at_the_origin() -> None:
    base = SotraPatera()
    n0, e0 = 2_280.0, -350.0
    moved = base.with_home_base_at(n0, e0)
    assert moved.height_m(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    rng = np.random.default_rng(3)
    for north, east in rng.uniform(-3_000.0, 3_000.0, size=(50, 2)):
        assert moved.height_m(north, east) == pytest.approx(
            base.height_m(north + n0, east + e0) - base.height_m(n0, e0), abs=1e-9
        )
        expected = base.normal_ned(north + n0, east + e0)
        assert moved.normal_ned(north, east) == pytest.approx(expected, abs=1e-12)
    # The compiled evaluation (what the physics steps) reads the datum from the packed array.
    h, _, _ = terrain_eval(moved.params, 0.0, 0.0)
    assert h == pytest.approx(0.0, abs=1e-9)


def test_sotra_flank_is_a_gentle_slope_below_the_rolling_resistance() -> None:
    t = terrain_by_name("sotra-flank")
    assert "sotra-flank" in TERRAIN_NAMES
    assert t.height_m(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)
    assert isinstance(t, SotraPatera)
    slope_home = t.slope_deg(0.0, 0.0)
    slope_100 = t.slope_deg(100.0, 0.0)
    assert 0.2 < slope_home < slope_100 < math.degrees(math.atan(0.01))  # C_rr 0.01: the pair rests
    assert t.height_m(100.0, 0.0) > 0.5  # uphill to the north, toward the summit
    assert SotraPatera().slope_deg(SOTRA_FLANK_NORTH_M, 0.0) == pytest.approx(slope_home)


def test_home_base_position_must_be_finite() -> None:
    with pytest.raises(ValueError, match="finite"):
        SotraPatera().with_home_base_at(math.nan, 0.0)
