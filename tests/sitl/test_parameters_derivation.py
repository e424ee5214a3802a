"""The derivations of docs/parameters.md, recomputed from the shipped configuration.

Each test is one section of that page: if a parameter in companion/airframe/*.toml changes, the
numbers quoted there must change with it (and this test says which).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import load_airframe
from sitl_models.physics.power import hover_power_W

TITAN, EARTH = load_airframe("titan"), load_airframe("earth")
COBOT = TITAN.cobot
D = COBOT.propeller_diameter_m
F_MAX_ROTOR_N = COBOT.max_thrust_rotor_N

# Motor: EMax 2300 kV (paper) on 3S (11.1 V nominal); winding + ESC resistance R (assumed).
KV_RPM_PER_V = 2300.0
V_MOTOR_V = 11.1
R_MOTOR_OHM = 0.10
I_NO_LOAD_A = 1.0
KE_V_S_RAD = 1.0 / (KV_RPM_PER_V * 2.0 * math.pi / 60.0)  # = K_t in N m / A
J_ROTOR_KG_M2 = 6.5e-6 + 2.0e-6  # 6" prop (4.5 g, tapered blades) + motor bell (13 g at 12.5 mm)


def rpm(n_rad_s: float) -> float:
    return n_rad_s * 60.0 / (2.0 * math.pi)


def test_arm_length_lets_adjacent_six_inch_discs_clear() -> None:
    assert COBOT.c_m == pytest.approx(0.08, abs=5e-4)
    gap_m = 2.0 * COBOT.c_m - D  # adjacent rotors are 2c apart
    assert 0.0 < gap_m < 0.01
    # the rotor discs fit inside the half cylinder (radius l, half width w/2)
    assert COBOT.c_m + D / 2 < TITAN.pair.cylinder_radius_m
    assert COBOT.c_m + D / 2 < TITAN.pair.cylinder_width_m / 2


def test_k_t_gives_8_N_at_21000_rpm_on_earth_as_the_2300_kV_motor_does() -> None:
    k_t = EARTH.cobot.k_t(EARTH.world)
    assert k_t == pytest.approx(1.674e-6, rel=1e-3)
    n_max = EARTH.cobot.max_rotor_speed_rad_s(EARTH.world)
    assert F_MAX_ROTOR_N == 8.0
    assert n_max == pytest.approx(2186, abs=1)
    assert rpm(n_max) == pytest.approx(20_876, abs=5)
    # motor: V = Ke n + I R, with the current that makes the torque k_tau f_max
    torque_Nm = COBOT.torque_to_thrust_m * F_MAX_ROTOR_N
    current_A = torque_Nm / KE_V_S_RAD + I_NO_LOAD_A
    n_motor = (V_MOTOR_V - current_A * R_MOTOR_OHM) / KE_V_S_RAD
    assert current_A == pytest.approx(19.7, abs=0.1)
    assert n_motor == pytest.approx(n_max, rel=0.01)
    assert n_motor / (V_MOTOR_V / KE_V_S_RAD) == pytest.approx(0.82, abs=0.01)  # 82 % of no-load


def test_k_tau_from_the_power_coefficient_and_the_figure_of_merit() -> None:
    c_t, c_p = COBOT.thrust_coefficient, 0.04
    c_q = c_p / (2.0 * math.pi)
    assert c_q * D / c_t == pytest.approx(COBOT.torque_to_thrust_m, rel=2e-3)
    figure_of_merit = c_t**1.5 / (math.sqrt(math.pi / 2.0) * c_p)
    assert figure_of_merit == pytest.approx(0.63, abs=0.01)  # the paper's eta_p = 0.6


def test_thrust_limit_is_the_torque_limit_so_titan_reaches_it_slower_and_within_voltage() -> None:
    n_titan = COBOT.max_rotor_speed_rad_s(TITAN.world)
    assert n_titan == pytest.approx(1041, abs=1)
    assert rpm(n_titan) == pytest.approx(9_940, abs=10)
    assert COBOT.k_t(TITAN.world) * n_titan**2 == pytest.approx(F_MAX_ROTOR_N)
    torque_Nm = COBOT.torque_to_thrust_m * F_MAX_ROTOR_N  # same torque, same current: C_Q/C_T
    current_A = torque_Nm / KE_V_S_RAD + I_NO_LOAD_A
    volts_needed = KE_V_S_RAD * n_titan + current_A * R_MOTOR_OHM
    assert volts_needed == pytest.approx(6.3, abs=0.05)
    assert volts_needed < V_MOTOR_V  # voltage is not what limits on Titan: the current is
    n_hover = COBOT.hover_rotor_speed_rad_s(TITAN.world)
    assert n_hover == pytest.approx(191.4, abs=0.5)


def test_motor_time_constant_from_rotor_inertia_and_damping() -> None:
    k_q = COBOT.torque_to_thrust_m * COBOT.k_t(TITAN.world)  # Q = k_q n^2
    n = COBOT.hover_rotor_speed_rad_s(TITAN.world)
    damping = KE_V_S_RAD**2 / R_MOTOR_OHM + 2.0 * k_q * n
    tau_titan = J_ROTOR_KG_M2 / damping
    k_q_e = COBOT.torque_to_thrust_m * COBOT.k_t(EARTH.world)
    tau_earth = J_ROTOR_KG_M2 / (KE_V_S_RAD**2 / R_MOTOR_OHM + 2.0 * k_q_e * COBOT.hover_rotor_speed_rad_s(
        EARTH.world))
    assert tau_titan == pytest.approx(0.0425, abs=5e-4)
    assert tau_earth == pytest.approx(0.041, abs=5e-4)
    assert COBOT.motor_time_constant_s == pytest.approx(tau_titan, rel=0.1)


# Component model of one Cobot (docs/parameters.md, "Inertia"): mass kg, (x, y, h) m with y the
# cylinder axis and h the height above the docking face, own inertia about its CoM (x, y, h).
def _components() -> list[tuple[float, float, float, float, tuple[float, float, float]]]:
    parts: list[tuple[float, float, float, float, tuple[float, float, float]]] = []
    c, arm = 0.08, 0.113
    for sx in (1.0, -1.0):
        for sy in (1.0, -1.0):
            parts.append((0.035, sx * c, sy * c, 0.08, (0.0, 0.0, 0.0)))  # motor + prop
            m = 0.008  # carbon arm, a rod along the diagonal
            rod = (m * arm**2 / 24, m * arm**2 / 24, m * arm**2 / 12)
            parts.append((m, sx * c / 2, sy * c / 2, 0.07, rod))
    m, bx, by, bh = 0.18, 0.034, 0.105, 0.024  # 3S 2200 mAh pack, long side along y
    parts.append((m, 0.0, 0.0, 0.035, (m * (by**2 + bh**2) / 12, m * (bx**2 + bh**2) / 12,
                                       m * (bx**2 + by**2) / 12)))
    parts.append((0.08, 0.0, 0.0, 0.05, (0.0, 0.0, 0.0)))  # Pixhawk mini, ESCs, radio, camera
    parts.append((0.048, 0.0, 0.0, 0.04, (0.0, 0.0, 0.0)))  # wiring, fasteners
    for sx in (1.0, -1.0):
        for y in (-0.15, 0.0, 0.15):
            parts.append((0.010, sx * 0.19, y, 0.0, (0.0, 0.0, 0.0)))  # 6 PEMs at the face's ends
    m = 0.14  # docking face: frame, steel plates, funnels (a 0.4 m x 0.4 m plate)
    parts.append((m, 0.0, 0.0, 0.0, (m * 0.4**2 / 12, m * 0.4**2 / 12, m * 2 * 0.4**2 / 12)))
    m, r, w, n_th, n_y = 0.12, 0.2, 0.4, 180, 20  # carbon-tube half-cylinder shell, as a thin surface
    for i in range(n_th):
        th = (i + 0.5) / n_th * math.pi
        for j in range(n_y):
            y = (j + 0.5) / n_y * w - w / 2
            parts.append((m / (n_th * n_y), r * math.cos(th), y, r * math.sin(th), (0.0, 0.0, 0.0)))
    return parts


def test_inertia_is_the_component_models() -> None:
    parts = _components()
    mass = sum(p[0] for p in parts)
    assert mass == pytest.approx(COBOT.mass_kg)
    com = np.sum([p[0] * np.array(p[1:4]) for p in parts], axis=0) / mass
    assert com[2] == pytest.approx(0.051, abs=1e-3)  # CoM height above the docking face
    J = np.zeros(3)
    for m, x, y, h, own in parts:
        dx, dy, dh = x - com[0], y - com[1], h - com[2]
        J += m * np.array([dy * dy + dh * dh, dx * dx + dh * dh, dx * dx + dy * dy]) + np.array(own)
    # FRD: x forward, y right (= cylinder axis), z down (= -h): the same diagonal
    np.testing.assert_allclose(COBOT.inertia_flying_kg_m2, J, rtol=0.02)


def test_pair_inertia_is_two_cobots_by_the_parallel_axis_theorem() -> None:
    jx, jy, jz = COBOT.inertia_flying_kg_m2
    d = TITAN.pair.height_rotor_to_rotor_m / 4.0
    m = COBOT.mass_kg
    want = (2 * (jx + m * d * d), 2 * (jy + m * d * d), 2 * jz)
    np.testing.assert_allclose(TITAN.pair_inertia_kg_m2(), want)
    assert TITAN.pair_inertia_kg_m2()[1] == pytest.approx(0.0212, abs=1e-4)


def test_battery_is_87_kJ_and_that_matches_the_papers_eight_minutes_not_870_kJ() -> None:
    b = COBOT.battery
    assert b.energy_J == pytest.approx(87_120.0)
    assert b.energy_J / 3600.0 == pytest.approx(24.2)  # Wh
    assert b.paper_stated_energy_J / b.energy_J == pytest.approx(9.99, abs=0.01)
    # hover on Earth, momentum theory through the paper's efficiencies
    f = EARTH.cobot.mass_kg * EARTH.world.gravity_m_s2 / 4.0
    p_W = 4.0 * hover_power_W(f, EARTH.world.air_density_kg_m3, COBOT.disc_area_m2) / COBOT.efficiency.total
    assert p_W == pytest.approx(107.2, abs=0.5)
    assert b.energy_J / p_W / 60.0 == pytest.approx(13.5, abs=0.1)  # all of 87 kJ; the paper: ~8 min
    assert b.paper_stated_energy_J / p_W / 60.0 > 130.0  # 870 kJ would hover for over 2 hours
    # on Titan the same pack hovers for hours
    f_t = TITAN.cobot.mass_kg * TITAN.world.gravity_m_s2 / 4.0
    p_t = 4.0 * hover_power_W(f_t, TITAN.world.air_density_kg_m3, COBOT.disc_area_m2) / COBOT.efficiency.total
    assert p_t == pytest.approx(2.62, abs=0.02)
