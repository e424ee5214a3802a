"""Rotor power through power.py, battery integration and read-out."""

from __future__ import annotations

import pytest

from companion.airframe import load_airframe
from sitl_models.physics.battery import battery_state
from sitl_models.physics.pack import StepOptions
from sitl_models.physics.power import hover_power_W
from sitl_models.world import World


@pytest.mark.parametrize("world_name", ["titan", "earth"])
@pytest.mark.parametrize("power_period_s", [0.001, 0.01])
def test_energy_drawn_while_hovering_equals_analytic_hover_power_times_time(
    world_name: str, power_period_s: float
) -> None:
    cfg = load_airframe(world_name)
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    w = World(
        cfg,
        cobot_count=1,
        initial_positions_ned_m=[(0.0, 0.0, -20.0)],
        initial_rotor_speed_rad_s=[(n, n, n, n)],
        options=StepOptions(power_update_period_s=power_period_s),
    )
    w.step(1.0)
    e0 = w.cobot_state(0).battery.energy_used_J
    w.step(10.0)
    s = w.cobot_state(0)
    f = cfg.cobot.mass_kg * cfg.world.gravity_m_s2 / 4.0
    p_hover = (
        4.0
        * hover_power_W(f, cfg.world.air_density_kg_m3, cfg.cobot.disc_area_m2)
        / cfg.cobot.efficiency.total
    )
    assert abs(s.v_ned_m_s[2]) < 1e-9  # hovering
    assert s.battery.energy_used_J - e0 == pytest.approx(p_hover * 10.0, rel=1e-9)
    assert s.battery.power_W == pytest.approx(p_hover, rel=1e-9)
    assert s.battery.energy_remaining_J == pytest.approx(cfg.cobot.battery.energy_J - s.battery.energy_used_J)


def test_climbing_costs_more_than_hovering_and_idle_costs_nothing() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, initial_positions_ned_m=[(0.0, 0.0, -20.0), (0.0, 3.0, 0.0)])
    n = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    w.set_rotor_speed_cmd(0, (1.15 * n,) * 4)
    w.step(3.0)
    s = w.cobot_state(0)
    assert s.v_ned_m_s[2] < -0.2
    f = 4.0 * cfg.cobot.k_t(cfg.world) * s.rotor_speed_rad_s[0] ** 2
    static = hover_power_W(f / 4.0, 5.4, cfg.cobot.disc_area_m2) * 4.0 / cfg.cobot.efficiency.total
    assert s.battery.power_W > static * 1.05
    idle = w.cobot_state(1).battery
    assert idle.energy_used_J == 0.0
    assert idle.power_W == 0.0


def test_battery_read_out() -> None:
    b = load_airframe().cobot.battery
    full = battery_state(b, 0.0, 0.0)
    assert full.voltage_V == pytest.approx(3 * b.cell_full_V)
    assert full.remaining_fraction == 1.0
    assert full.energy_remaining_J == pytest.approx(87120.0)
    loaded = battery_state(b, 0.5 * b.energy_J, 100.0)
    v_oc = 3 * (b.cell_empty_V + 0.5 * (b.cell_full_V - b.cell_empty_V))
    assert loaded.voltage_V * loaded.current_A == pytest.approx(100.0)
    assert loaded.voltage_V == pytest.approx(v_oc - loaded.current_A * b.internal_resistance_ohm)
    empty = battery_state(b, 2.0 * b.energy_J, 0.0)
    assert empty.remaining_fraction == 0.0
    assert empty.voltage_V == pytest.approx(3 * b.cell_empty_V)
