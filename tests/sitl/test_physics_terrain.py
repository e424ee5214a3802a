"""Terrain height maps and their normals; the pair rolling on the synthetic Sotra Patera."""

from __future__ import annotations

import math

import pytest

from companion.airframe import load_airframe
from sitl_models.terrain import FlatTerrain, SlopeTerrain, SotraPatera, terrain_by_name
from sitl_models.world import World


def _fd_normal(
    t: SotraPatera | SlopeTerrain, n: float, e: float, h: float = 0.01
) -> tuple[float, float, float]:
    gn = (t.height_m(n + h, e) - t.height_m(n - h, e)) / (2 * h)
    ge = (t.height_m(n, e + h) - t.height_m(n, e - h)) / (2 * h)
    inv = 1.0 / math.sqrt(gn * gn + ge * ge + 1.0)
    return -gn * inv, -ge * inv, -inv


def test_every_terrain_is_at_the_datum_at_the_home_base() -> None:
    for t in (FlatTerrain(), SlopeTerrain(12.0, 45.0), SotraPatera()):
        assert t.height_m(0.0, 0.0) == pytest.approx(0.0, abs=1e-9)


def test_slope_terrain() -> None:
    t = SlopeTerrain(10.0, 90.0)  # rising to the east
    assert t.height_m(0.0, 100.0) == pytest.approx(100.0 * math.tan(math.radians(10.0)))
    assert t.height_m(100.0, 0.0) == pytest.approx(0.0)
    n = t.normal_ned(5.0, 5.0)
    assert n == pytest.approx((0.0, -math.sin(math.radians(10.0)), -math.cos(math.radians(10.0))))
    assert t.slope_deg(1.0, 2.0) == pytest.approx(10.0)
    with pytest.raises(ValueError, match="slope"):
        SlopeTerrain(85.0)


def test_synthetic_sotra_patera_dome_and_pit() -> None:
    t = SotraPatera()
    assert t.height_m(t.dome_north_m, t.dome_east_m) == pytest.approx(1500.0)
    assert t.height_m(t.dome_north_m + 20_000.0, t.dome_east_m) == pytest.approx(0.0)  # 40 km across
    dome_at_pit = 0.5 * 1500.0 * (1 + math.cos(math.pi * 10_000.0 / 20_000.0))
    assert t.height_m(t.pit_north_m, t.pit_east_m) == pytest.approx(dome_at_pit - 1700.0)
    for n, e in ((15_000.0, 3_000.0), (22_000.0, 7_500.0), (30_000.0, -4_000.0), (24_000.0, 12_000.0)):
        assert t.normal_ned(n, e) == pytest.approx(_fd_normal(t, n, e), abs=1e-7)
    assert 5.0 < t.slope_deg(12_000.0, 0.0) < 8.0  # the dome's flank
    assert t.slope_deg(22_000.0, 7_500.0) > 20.0  # the pit's wall


def test_terrain_by_name() -> None:
    assert isinstance(terrain_by_name("sotra"), SotraPatera)
    assert isinstance(terrain_by_name("slope", 4.0), SlopeTerrain)
    assert isinstance(terrain_by_name("flat"), FlatTerrain)
    with pytest.raises(ValueError, match="unknown terrain"):
        terrain_by_name("moon")


def test_pair_rolls_down_the_dome_flank_staying_on_the_surface() -> None:
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0"])
    t = SotraPatera()
    start = (12_000.0, 0.0)  # south flank: downhill is south, i.e. the pair rolls south
    w = World(
        cfg, terrain=t, start_docked=True,
        initial_positions_ned_m=[(start[0], start[1] + 0.5, 0.0), (start[0], start[1], 0.0)],
    )  # fmt: skip
    z0 = w.cobot_state(1).p_ned_m[2]
    for _ in range(20):
        w.step(0.5)
        s = w.cobot_state(1)
        assert s.on_ground
        assert s.docked
        assert s.height_above_ground_m == pytest.approx(0.0, abs=1e-3)
    s = w.cobot_state(1)
    assert s.p_ned_m[0] < start[0] - 1.0  # moved south
    assert s.p_ned_m[2] > z0 + 0.1  # and down the dome (NED z grows downwards)
