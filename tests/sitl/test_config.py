"""Parameters load typed and frozen, overrides apply or fail loudly, derived values are consistent."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from companion.airframe import ConfigError, dump_effective, load_airframe


def test_paper_values_load() -> None:
    cfg = load_airframe("titan")
    assert cfg.cobot.mass_kg == 0.8
    assert cfg.world.gravity_m_s2 == 1.352
    assert cfg.world.air_density_kg_m3 == 5.4
    assert cfg.pair.cylinder_radius_m == 0.2
    assert cfg.cobot.pem.count == 12
    assert cfg.cobot.efficiency.total == pytest.approx(0.6 * 0.85 * 0.95)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.cobot.mass_kg = 1.0  # type: ignore[misc]


def test_battery_energy_is_capacity_times_voltage_not_the_papers_870_kJ() -> None:
    b = load_airframe().cobot.battery
    assert b.energy_J == pytest.approx(2.2 * 3600 * 11.0)  # 87.12 kJ
    assert b.paper_stated_energy_J / b.energy_J == pytest.approx(10.0, rel=0.01)


def test_max_thrust_is_world_independent_and_speed_scales_with_density() -> None:
    titan, earth = load_airframe("titan"), load_airframe("earth")
    for cfg in (titan, earth):
        n = cfg.cobot.max_rotor_speed_rad_s(cfg.world)
        assert cfg.cobot.k_t(cfg.world) * n * n * 4 == pytest.approx(32.0)
    ratio = earth.cobot.max_rotor_speed_rad_s(earth.world) / titan.cobot.max_rotor_speed_rad_s(titan.world)
    assert ratio == pytest.approx(math.sqrt(5.4 / 1.225))


def test_override_applies_and_flows_into_derived_values() -> None:
    cfg = load_airframe("titan", ["cobot.arm_length_m=0.12", "cobot.battery.capacity_mAh=3000"])
    assert cfg.cobot.arm_length_m == 0.12
    assert cfg.cobot.c_m == pytest.approx(0.12 / math.sqrt(2))
    assert cfg.cobot.battery.energy_J == pytest.approx(3.0 * 3600 * 11.0)


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("cobot.arm_lenght_m=0.1", "unknown parameter"),
        ("nosuch.x=1", "no section"),
        ("cobot.mass_kg=heavy", "expected float"),
        ("cobot.mass_kg=-1", "must be > 0"),
        ("cobot.mass_kg=inf", "cobot.mass_kg must be a finite number, got inf"),
        ("cobot.mass_kg=+inf", "cobot.mass_kg must be a finite number, got inf"),
        ("cobot.mass_kg=nan", "cobot.mass_kg must be a finite number, got nan"),
        ("cobot.motor_time_constant_s=nan", "cobot.motor_time_constant_s must be a finite number"),
        ("cobot.inertia_flying_kg_m2=[inf, 0.01, 0.01]", "cobot.inertia_flying_kg_m2 must be a finite"),
        ("cobot.battery.internal_resistance_ohm=inf", "cobot.battery.internal_resistance_ohm must be"),
        ("world.origin_lat_deg=-inf", "world.origin_lat_deg must be a finite number, got -inf"),
        ("cobot.battery=3", "is a section"),
        ("cobot.mass_kg", "KEY=VALUE"),
    ],
)
def test_bad_override_names_the_key(override: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        load_airframe("titan", [override])


def test_unknown_world_is_refused() -> None:
    with pytest.raises(ConfigError, match="unknown world"):
        load_airframe("mars")


def test_effective_config_prints_overrides_and_derived() -> None:
    out = json.loads(dump_effective("earth", ["cobot.mass_kg=0.9"]))
    assert out["parameters"]["cobot"]["mass_kg"] == 0.9
    assert out["parameters"]["world"]["name"] == "earth"
    assert out["derived"]["battery_energy_J"] == pytest.approx(87120.0)
