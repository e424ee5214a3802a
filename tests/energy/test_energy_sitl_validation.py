"""Validation: the SITL physics (``sitl_models.world.World``), run to a steady state, draws the
electrical power that the analytic energy model predicts.

Nothing of the analytic model goes into the simulations: the rolling pair is driven by the
companion's rate PI and pure-torque allocation (``companion.control.roll_control``) towards omega = v / l on
a ``SlopeTerrain`` with ``pair.rolling_resistance`` set; the flying Cobot by a velocity PI and a
geometric attitude controller written here, allocating through ``companion.airframe.geometry``'s rotors. The
physics finds tilt, thrust and torque by itself. Power is the batteries' energy drawn over a whole
revolution (rolling) or 10 s (flying) divided by the time, compared with the model at the speed
and slope actually flown. Requirement: within 5 % (default options); the per-angle drag-area option,
which is what the SITL's drag does, within 1 %.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import load_airframe
from companion.airframe.geometry import cobot_rotors_B
from companion.control.allocation import PairAllocation
from companion.control.roll_control import RollGains, RollPIState, roll_step
from sitl_models.energy.model import (
    EnergyOptions,
    RollArea,
    build_model,
    fly_power_W,
    roll_power_W,
    static_resistance_N,
)
from sitl_models.terrain import SlopeTerrain
from sitl_models.world import World

DT_S = 0.004  # controller period (250 Hz); the physics steps at 1 kHz inside


def _sitl_rolling_power(v: float, slope_deg: float, crr: float) -> tuple[float, float, float]:
    """(mean speed m/s, its spread, mean electrical power W of both Cobots) over one revolution."""
    cfg = load_airframe("titan", [f"pair.rolling_resistance={crr}"])
    l = cfg.pair.cylinder_radius_m
    terrain = SlopeTerrain(slope_deg, 0.0)  # rises to the north
    w = World(cfg, terrain=terrain, start_docked=True, initial_pair_roll_rate_rad_s=v / l)
    alloc, gains = PairAllocation.from_config(cfg), RollGains()
    state = RollPIState()
    omega_des = (0.0, v / l, 0.0)  # +y_P rolls towards +x_P = north = uphill here

    def tick() -> float:
        nonlocal state
        omega = w.cobot_state(w.base_index).omega_B_rad_s  # base FRD = P
        state, out = roll_step(gains, alloc, state, omega_des, omega, DT_S)
        w.set_rotor_speed_cmd(w.top_index, out.rotors.n_top_px4_rad_s)
        w.set_rotor_speed_cmd(w.base_index, out.rotors.n_base_px4_rad_s)
        w.step(DT_S)
        return omega[1]

    for _ in range(int(6.0 / DT_S)):
        tick()

    def used() -> float:
        return sum(w.cobot_state(i).battery.energy_used_J for i in range(2))

    e0, t0 = used(), w.t_s
    rates = np.array([tick() for _ in range(round(2.0 * math.pi / (v / l) / DT_S))])
    return float(rates.mean()) * l, float(rates.std()) * l, (used() - e0) / (w.t_s - t0)


def _rotation(q: tuple[float, float, float, float]) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def _sitl_flying_power(v: float, slope_deg: float) -> tuple[float, float, float, float]:
    """Fly one Cobot along a line climbing at slope_deg (constant height above that slope):
    (mean speed, spread, flight-path angle deg, mean electrical power W) over 10 s at steady state."""
    cfg = load_airframe("titan")
    m, g = cfg.cobot.mass_kg, cfg.world.gravity_m_s2
    kt, ktau = cfg.cobot.k_t(cfg.world), cfg.cobot.torque_to_thrust_m
    inertia = np.array(cfg.cobot.inertia_flying_kg_m2)
    mix = np.zeros((4, 4))  # [T, tau_x, tau_y, tau_z] = mix f, thrust along -z_B
    for i, rotor in enumerate(cobot_rotors_B(cfg.cobot)):
        x, y, _ = rotor.position_m
        mix[:, i] = (1.0, -y, x, ktau * rotor.reaction_axis[2])
    unmix = np.linalg.inv(mix)
    th = math.radians(slope_deg)
    v_des = v * np.array([math.cos(th), 0.0, -math.sin(th)])  # NED: north and up
    n_hover = cfg.cobot.hover_rotor_speed_rad_s(cfg.world)
    w = World(cfg, cobot_count=1, initial_positions_ned_m=[(0.0, 0.0, -100.0)],
              initial_rotor_speed_rad_s=[(n_hover,) * 4])  # fmt: skip
    k_r, k_w = inertia * 64.0, inertia * 12.8  # attitude: omega_n 8 rad/s, zeta 0.8
    integral = np.zeros(3)

    def tick() -> np.ndarray:
        nonlocal integral
        s = w.cobot_state(0)
        vel = np.array(s.v_ned_m_s)
        err = v_des - vel
        integral = integral + err * DT_S
        force = m * (1.2 * err + 0.4 * integral - np.array([0.0, 0.0, g]))
        z_b = -force / np.linalg.norm(force)
        y_b = np.cross(z_b, np.array([1.0, 0.0, 0.0]))
        y_b /= np.linalg.norm(y_b)
        r_des = np.column_stack([np.cross(y_b, z_b), y_b, z_b])  # heading north, along the motion
        r = _rotation(s.q_ned_frd)
        e = r_des.T @ r - r.T @ r_des
        e_r = 0.5 * np.array([e[2, 1], e[0, 2], e[1, 0]])
        tau = -k_r * e_r - k_w * np.array(s.omega_B_rad_s)
        f = unmix @ np.array([float(force @ -r[:, 2]), *tau])
        n = np.sqrt(np.maximum(f, 0.0) / kt)
        w.set_rotor_speed_cmd(0, (float(n[0]), float(n[1]), float(n[2]), float(n[3])))
        w.step(DT_S)
        return vel

    for _ in range(int(25.0 / DT_S)):
        tick()
    e0, t0 = w.cobot_state(0).battery.energy_used_J, w.t_s
    vel = np.array([tick() for _ in range(int(10.0 / DT_S))])
    power = (w.cobot_state(0).battery.energy_used_J - e0) / (w.t_s - t0)
    mean = vel.mean(axis=0)
    gamma = math.degrees(math.atan2(-mean[2], math.hypot(mean[0], mean[1])))
    spread = float(np.linalg.norm(vel - mean, axis=1).max())
    return float(np.linalg.norm(mean)), spread, gamma, power


ROLL_CASES = [
    (0.05, 0.0, 0.01), (0.11, 0.0, 0.01), (0.3, 0.0, 0.01), (0.5, 0.0, 0.01), (0.2, -0.5, 0.05),
    (0.1, 1.0, 0.1), (0.5, 1.0, 0.1), (0.1, 2.0, 0.2), (0.3, 2.0, 0.2), (0.2, 0.5, 0.15),
]  # fmt: skip


@pytest.mark.parametrize(("v", "slope_deg", "crr"), ROLL_CASES)
def test_sitl_rolling_draws_the_modelled_power(v: float, slope_deg: float, crr: float) -> None:
    speed, spread, p_sitl = _sitl_rolling_power(v, slope_deg, crr)
    assert speed == pytest.approx(v, rel=0.01)  # steady: the PI holds the commanded rate
    assert spread < 0.05 * v
    cfg = load_airframe("titan", [f"pair.rolling_resistance={crr}"])
    model = build_model(cfg)
    fs = float(static_resistance_N(model, math.radians(slope_deg), crr))
    p_model = float(roll_power_W(model, speed, fs))
    assert p_sitl == pytest.approx(p_model, rel=0.05)
    per_angle = build_model(cfg, EnergyOptions(roll_area=RollArea.PER_ANGLE, phi_samples=64))
    assert p_sitl == pytest.approx(float(roll_power_W(per_angle, speed, fs)), rel=0.01)


FLY_CASES = [(0.3, 0.0), (0.86, 0.0), (1.2, 0.0), (0.86, 2.0), (0.5, -0.5), (1.0, 1.0)]


@pytest.mark.parametrize(("v", "slope_deg"), FLY_CASES)
def test_sitl_flying_draws_the_modelled_power(v: float, slope_deg: float) -> None:
    speed, spread, gamma_deg, p_sitl = _sitl_flying_power(v, slope_deg)
    assert speed == pytest.approx(v, rel=0.03)
    assert spread < 0.02
    assert gamma_deg == pytest.approx(slope_deg, abs=0.05)
    p_model = float(fly_power_W(build_model(load_airframe("titan")), speed, math.radians(gamma_deg)))
    assert p_sitl == pytest.approx(p_model, rel=0.05)
    assert p_sitl == pytest.approx(p_model, rel=0.01)
