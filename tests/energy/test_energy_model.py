"""Steady-state energy models (sitl_models/energy/model.py): physics identities, an independent
3-D evaluation through the SITL's rotor geometry and the companion's allocation, and the options."""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import load_airframe
from companion.airframe.geometry import pair_rotors_P
from companion.control.allocation import PairAllocation, pair_forces
from sitl_models.energy.model import (
    EnergyOptions,
    EnergySource,
    FlyAreaAngle,
    ModelError,
    RollArea,
    RollInflow,
    build_model,
    fly_state,
    range_m,
    roll_drag_area_m2,
    roll_power_W,
    static_resistance_N,
)
from sitl_models.physics.power import hover_power_W, rotor_electrical_power_W

CFG = load_airframe("titan")
MODEL = build_model(CFG)


def _roll_power_3d(v: float, f_static: float, n_phi: int = 64) -> float:
    """Rolling power from first principles in 3-D: frame P rotating about y_P = the cylinder axis,
    the companion's pure-torque allocation, every one of the eight rotors at its SITL position."""
    cfg = CFG
    l = cfg.pair.cylinder_radius_m
    area = (2.0 / math.pi) * (cfg.pair.height_rotor_to_rotor_m + 2.0 * l) * cfg.pair.cylinder_width_m
    drag = 0.5 * cfg.cobot.drag_coefficient * cfg.world.air_density_kg_m3 * area * v * v
    tau_y = (f_static + drag) * l
    f_pair = pair_forces(PairAllocation.from_config(cfg), (0.0, tau_y, 0.0))
    thrust = [max(f, 0.0) for f in f_pair] + [max(-f, 0.0) for f in f_pair]  # rotors 1-4, 5-8
    rotors = pair_rotors_P(cfg.cobot, cfg.pair.height_rotor_to_rotor_m)
    omega = np.array([0.0, v / l, 0.0])  # slope frame S: x forward, y the axis, z = x cross y... up
    total = 0.0
    for k in range(n_phi):
        phi = 2.0 * math.pi * (k + 0.5) / n_phi
        c, s = math.cos(phi), math.sin(phi)
        r_sp = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])  # P -> S, rotation about y
        v_p = r_sp.T @ np.array([v, 0.0, 0.0])
        for f, rotor in zip(thrust, rotors, strict=True):
            r = np.array(rotor.position_m)
            n = np.array(rotor.thrust_axis)
            u = v_p + np.cross(omega, r)
            va = float(u @ n)
            ve = float(np.linalg.norm(u - va * n))
            total += rotor_electrical_power_W(
                f, va, ve, cfg.world.air_density_kg_m3, cfg.cobot.disc_area_m2, cfg.cobot.efficiency.total
            )
    return total / n_phi


@pytest.mark.parametrize(("v", "f_static"), [(0.05, 0.003), (0.11, 0.0216), (0.4, 0.2), (1.5, 0.5)])
def test_rolling_power_matches_3d_evaluation_through_sitl_geometry(v: float, f_static: float) -> None:
    assert float(roll_power_W(MODEL, v, f_static)) == pytest.approx(_roll_power_3d(v, f_static), rel=1e-9)


def test_rolling_power_pays_the_work_against_resistance_and_drag() -> None:
    v = np.geomspace(0.02, 3.0, 30)
    fs = 0.3
    p = roll_power_W(MODEL, v, fs)
    drag = MODEL.drag_k_kg_m3 * float(roll_drag_area_m2(MODEL)) * v * v
    useful = (fs + drag) * v / MODEL.efficiency
    assert np.all(p >= useful)
    # v -> 0: four rotors hovering at f = F_s l / (4 c) (the short lever arm: 4 f = 2.5 F_s)
    f = fs * CFG.pair.cylinder_radius_m / (4.0 * CFG.cobot.c_m)
    hover = 4.0 * hover_power_W(f, CFG.world.air_density_kg_m3, CFG.cobot.disc_area_m2) / MODEL.efficiency
    assert float(roll_power_W(MODEL, 1e-6, fs)) == pytest.approx(hover, rel=1e-5)


def test_static_resistance_is_gravity_along_slope_plus_rolling_resistance() -> None:
    th = math.radians(1.5)
    mg = 2.0 * CFG.cobot.mass_kg * CFG.world.gravity_m_s2
    expected = mg * (math.sin(th) + 0.07 * math.cos(th))
    assert float(static_resistance_N(MODEL, th, 0.07)) == pytest.approx(expected)


def test_revolution_average_converges() -> None:
    fine = build_model(CFG, EnergyOptions(phi_samples=256))
    v = np.array([0.05, 0.3, 1.0, 2.5])
    for fs in (0.003, 0.1, 0.5):
        assert roll_power_W(MODEL, v, fs) == pytest.approx(roll_power_W(fine, v, fs), rel=1e-8)


def test_flying_force_balance_and_hover_limit() -> None:
    v = np.array([1e-4, 0.3, 0.86, 1.5])
    for th_deg in (-0.5, 0.0, 2.0):
        th = math.radians(th_deg)
        st = fly_state(MODEL, v, th)
        mg = CFG.cobot.mass_kg * CFG.world.gravity_m_s2
        # thrust vector (sin a, cos a) T = weight + drag along the velocity (cos th, sin th)
        fx = st.thrust_N * np.sin(st.tilt_rad) - st.drag_N * math.cos(th)
        fz = st.thrust_N * np.cos(st.tilt_rad) - mg - st.drag_N * math.sin(th)
        assert np.max(np.abs(fx)) < 1e-9
        assert np.max(np.abs(fz)) < 1e-9
        # drag from the paper's area at the angle between the base and the velocity
        b = st.tilt_rad + th
        area = (CFG.cobot.height_rotor_to_base_m * np.abs(np.cos(b)) + 2 * 0.2 * np.abs(np.sin(b))) * 0.4
        assert st.drag_N == pytest.approx(MODEL.drag_k_kg_m3 * area * v * v, rel=1e-12)
    hover = 4.0 * hover_power_W(mg / 4.0, CFG.world.air_density_kg_m3, CFG.cobot.disc_area_m2)
    assert float(fly_state(MODEL, 1e-6, 0.0).power_W) == pytest.approx(hover / MODEL.efficiency, rel=1e-6)


def test_flying_power_is_work_plus_induced() -> None:
    v, th = 0.9, math.radians(2.0)
    st = fly_state(MODEL, v, th)
    mg = CFG.cobot.mass_kg * CFG.world.gravity_m_s2
    work = (mg * math.sin(th) + float(st.drag_N)) * v
    assert float(st.power_W) * MODEL.efficiency > work
    minus = fly_state(build_model(CFG, EnergyOptions(alpha_sign=-1.0)), v, th)
    assert float(minus.power_W) < float(st.power_W)  # the flipped reading gets the work back


def test_options_move_the_numbers_the_way_they_should() -> None:
    v = np.array([0.1, 0.5])
    base = roll_power_W(MODEL, v, 0.05)
    worst = roll_power_W(build_model(CFG, EnergyOptions(roll_area=RollArea.WORST)), v, 0.05)
    assert np.all(worst > base)
    per_angle_model = build_model(CFG, EnergyOptions(roll_area=RollArea.PER_ANGLE, phi_samples=64))
    per_angle = roll_power_W(per_angle_model, v, 0.05)
    assert per_angle == pytest.approx(base, rel=0.05)
    translation = roll_power_W(build_model(CFG, EnergyOptions(roll_inflow=RollInflow.TRANSLATION)), v, 0.05)
    static = roll_power_W(build_model(CFG, EnergyOptions(roll_inflow=RollInflow.STATIC)), v, 0.05)
    assert np.all(translation < base)  # the rotors' own motion (the useful work) is left out
    assert np.all(static > translation)  # no inflow at all: hover power
    longer_arm = roll_power_W(build_model(CFG, EnergyOptions(lever_arm_m=0.113)), v, 0.05)
    assert np.all(longer_arm < base)
    pitch_model = build_model(CFG, EnergyOptions(fly_area_angle=FlyAreaAngle.PITCH))
    pitch = fly_state(pitch_model, 0.9, math.radians(2))
    assert float(pitch.drag_N) < float(fly_state(MODEL, 0.9, math.radians(2)).drag_N)


def test_battery_energy_from_capacity_and_the_papers_figure() -> None:
    assert MODEL.battery_energy_J == pytest.approx(2200e-3 * 3600 * 11.0)  # 87.12 kJ
    assert MODEL.roll_energy_J == pytest.approx(2 * 87120.0)
    assert MODEL.fly_energy_J == pytest.approx(87120.0)
    paper = build_model(CFG, EnergyOptions(energy_source=EnergySource.PAPER))
    assert paper.battery_energy_J == 870000.0
    one = build_model(CFG, EnergyOptions(roll_batteries=1))
    assert one.roll_energy_J == pytest.approx(MODEL.roll_energy_J / 2)


def test_config_overrides_flow_into_the_model() -> None:
    earth = build_model(load_airframe("earth"))
    assert earth.gravity_m_s2 == pytest.approx(9.80665)
    heavy = build_model(load_airframe("titan", ["cobot.mass_kg=1.2"]))
    assert float(fly_state(heavy, 0.5, 0.0).power_W) > float(fly_state(MODEL, 0.5, 0.0).power_W)
    assert float(roll_power_W(MODEL, 0.3, 0.1)) > 0.0


def test_infeasible_thrust_is_nan_and_zero_power_is_infinite_range() -> None:
    assert math.isnan(float(roll_power_W(MODEL, 3.0, 20.0)))  # needs > 8 N per rotor
    assert math.isnan(float(fly_state(MODEL, 8.0, 0.0).power_W))
    assert float(range_m(1.0, 1.0, 0.0)) == math.inf
    assert math.isnan(float(range_m(1.0, 1.0, math.nan)))


@pytest.mark.parametrize(
    "kwargs",
    [
        {"lever_arm_m": 0.0},
        {"lever_arm_m": math.nan},
        {"alpha_sign": 0.5},
        {"roll_batteries": 0},
        {"usable_fraction": 1.5},
        {"phi_samples": 2},
    ],
)
def test_bad_options_are_refused_by_name(kwargs: dict[str, object]) -> None:
    name = next(iter(kwargs))
    with pytest.raises(ModelError, match=name.split("_")[0]):
        EnergyOptions(**kwargs)  # type: ignore[arg-type]
