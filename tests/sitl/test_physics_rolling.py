"""The docked pair: pure-torque allocation, no-slip rolling with rolling resistance and slope, power."""

from __future__ import annotations

import math

import numpy as np
import pytest

from companion.airframe import Airframe, load_airframe
from companion.airframe.geometry import pair_rotors_P
from mavlink_dialect.pair_frames import PAIR_TO_BASE_PX4, PAIR_TO_TOP_PX4
from sitl_models.ground import CrrField, CrrPatch
from sitl_models.physics.pack import StepOptions, face_offset_m
from sitl_models.physics.power import rotor_electrical_power_W
from sitl_models.terrain import FlatTerrain, GroundedTerrain, SlopeTerrain, terrain_by_name
from sitl_models.world import World


def _paper_allocation(cfg: Airframe, tau_P_Nm: tuple[float, float, float]) -> list[float]:
    """Rotor speeds n_1..n_8 for a pure torque: paper eq. AllocationStrategy with f_cmd = 0."""
    c, kt, ktau = cfg.cobot.c_m, cfg.cobot.k_t(cfg.world), cfg.cobot.torque_to_thrust_m
    M = np.array([[1, 1, 1, 1], [-c, c, c, -c], [-c, -c, c, c], [-ktau, ktau, -ktau, ktau]])
    f_pairs = np.linalg.solve(M, np.array([0.0, *tau_P_Nm]))
    n = [0.0] * 8
    for k, f in enumerate(f_pairs):
        if f >= 0.0:
            n[k] = math.sqrt(f / kt)
        else:
            n[k + 4] = math.sqrt(-f / kt)
    return n


def _command(w: World, n8: list[float]) -> None:
    top = [0.0] * 4
    base = [0.0] * 4
    for k in range(4):
        top[PAIR_TO_TOP_PX4[k]] = n8[k]
        base[PAIR_TO_BASE_PX4[k]] = n8[k + 4]
    w.set_rotor_speed_cmd(w.top_index, (top[0], top[1], top[2], top[3]))
    w.set_rotor_speed_cmd(w.base_index, (base[0], base[1], base[2], base[3]))


def _wrench(cfg: Airframe, n8: list[float]) -> tuple[np.ndarray, np.ndarray]:
    kt, ktau = cfg.cobot.k_t(cfg.world), cfg.cobot.torque_to_thrust_m
    force, torque = np.zeros(3), np.zeros(3)
    for rotor, n in zip(pair_rotors_P(cfg.cobot, cfg.pair.height_rotor_to_rotor_m), n8, strict=True):
        f = kt * n * n * np.array(rotor.thrust_axis)
        force += f
        torque += np.cross(rotor.position_m, f) + ktau * kt * n * n * np.array(rotor.reaction_axis)
    return force, torque


@pytest.mark.parametrize("tau", [(0.05, 0.0, 0.0), (0.0, 0.08, 0.0), (0.0, 0.0, 0.01), (-0.03, 0.06, -0.004)])
def test_pure_torque_allocation_gives_no_net_force(tau: tuple[float, float, float]) -> None:
    cfg = load_airframe("titan")
    force, torque = _wrench(cfg, _paper_allocation(cfg, tau))
    assert force == pytest.approx(np.zeros(3), abs=1e-12)
    assert torque == pytest.approx(np.array(tau), abs=1e-12)


def _pair_rate(w: World) -> float:
    return w.cobot_state(w.base_index).omega_B_rad_s[1]  # base FRD = P


def _axis_north_m(w: World, cfg: Airframe) -> float:
    s = w.cobot_state(w.base_index)
    qw, qx, qy, qz = s.q_ned_frd
    z_P_north = 2 * (qx * qz + qw * qy)
    return s.p_ned_m[0] + face_offset_m(cfg) * z_P_north


def test_pure_torque_rolls_the_pair_as_the_rolling_equation_predicts() -> None:
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0"])
    w = World(cfg, start_docked=True)
    tau_y = 0.04
    _command(w, _paper_allocation(cfg, (0.0, tau_y, 0.0)))
    w.step(0.5)  # motor lag settles
    w0, t0 = _pair_rate(w), w.t_s
    w.step(1.0)
    m, l, jy = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m, cfg.pair_inertia_kg_m2()[1]
    resist = cfg.pair.rolling_resistance * m * cfg.world.gravity_m_s2 * l
    alpha = (tau_y - resist) / (jy + m * l * l)
    assert (_pair_rate(w) - w0) / (w.t_s - t0) == pytest.approx(alpha, rel=1e-6)
    assert w.cobot_state(0).on_ground
    assert w.cobot_state(0).docked


def test_pure_torque_below_rolling_resistance_does_not_move_the_pair() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, start_docked=True)
    m, l = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m
    resist = cfg.pair.rolling_resistance * m * cfg.world.gravity_m_s2 * l
    _command(w, _paper_allocation(cfg, (0.0, 0.9 * resist, 0.0)))
    p0 = w.cobot_state(1).p_ned_m
    w.step(3.0)
    assert w.cobot_state(1).p_ned_m == p0
    assert _pair_rate(w) == 0.0


@pytest.mark.parametrize("crr", [0.01, 0.2])
def test_undriven_rolling_cylinder_decelerates_as_rolling_resistance_predicts(crr: float) -> None:
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0", f"pair.rolling_resistance={crr}"])
    w0 = 3.0
    w = World(cfg, start_docked=True, initial_pair_roll_rate_rad_s=w0)
    m, l, jy, g = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m, cfg.pair_inertia_kg_m2()[1], 5.4
    g = cfg.world.gravity_m_s2
    decel = crr * m * g * l / (jy + m * l * l)  # rad/s^2
    w.step(1.0)
    assert _pair_rate(w) == pytest.approx(w0 - decel, rel=1e-9)
    x0 = _axis_north_m(w, cfg)
    t_stop = w0 / decel
    w.step(t_stop + 1.0)
    assert _pair_rate(w) == 0.0
    distance = l * w0 * w0 / (2 * decel)  # from t = 0
    assert _axis_north_m(w, cfg) - x0 == pytest.approx(distance - l * (w0 - 0.5 * decel), rel=1e-3)


def test_rolling_uphill_decelerates_with_slope_and_rolls_back() -> None:
    slope = 5.0
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0"])
    w0 = 2.0  # rolls north = uphill
    w = World(cfg, terrain=SlopeTerrain(slope, 0.0), start_docked=True, initial_pair_roll_rate_rad_s=w0)
    m, l, jy, g = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m, cfg.pair_inertia_kg_m2()[1], 0.0
    g = cfg.world.gravity_m_s2
    th, crr = math.radians(slope), cfg.pair.rolling_resistance
    up = m * g * l * (math.sin(th) + crr * math.cos(th)) / (jy + m * l * l)
    down = m * g * l * (math.sin(th) - crr * math.cos(th)) / (jy + m * l * l)
    w.step(0.5)
    assert _pair_rate(w) == pytest.approx(w0 - 0.5 * up, rel=1e-6)
    assert w.cobot_state(1).v_ned_m_s[0] > 0.0
    assert w.cobot_state(1).v_ned_m_s[2] < 0.0  # climbing
    w.step(w0 / up - 0.5 + 1.0)  # stopped at w0/up, then 1 s back downhill (minus one stop step)
    assert _pair_rate(w) == pytest.approx(-down * 1.0, rel=2e-3)
    assert w.cobot_state(1).on_ground


def test_rolling_resistance_holds_the_pair_on_a_gentle_slope() -> None:
    cfg = load_airframe("titan")
    slope = math.degrees(math.atan(0.8 * cfg.pair.rolling_resistance))
    w = World(cfg, terrain=SlopeTerrain(slope, 0.0), start_docked=True)
    p0 = w.cobot_state(0).p_ned_m
    w.step(5.0)
    assert w.cobot_state(0).p_ned_m == p0


def test_rotor_power_while_rolling_uses_each_rotors_own_velocity() -> None:
    cfg = load_airframe("titan")
    opts = StepOptions(power_update_period_s=0.001)  # evaluated on every step's end state
    w = World(cfg, start_docked=True, initial_pair_roll_rate_rad_s=2.0, options=opts)
    n8 = _paper_allocation(cfg, (0.0, 0.3, 0.0))
    _command(w, n8)
    w.step(0.5)
    base = w.cobot_state(1)
    q = base.q_ned_frd  # P = base FRD
    rot = _matrix(q)
    v_P = rot.T @ np.array(w._S[-1, 3:6])  # the pair row's velocity (axis), in P
    omega_P = np.array(base.omega_B_rad_s)
    rotors = pair_rotors_P(cfg.cobot, cfg.pair.height_rotor_to_rotor_m)
    speeds = [0.0] * 8
    top, bse = w.cobot_state(0).rotor_speed_rad_s, base.rotor_speed_rad_s
    for k in range(4):
        speeds[k] = top[PAIR_TO_TOP_PX4[k]]
        speeds[k + 4] = bse[PAIR_TO_BASE_PX4[k]]
    kt = cfg.cobot.k_t(cfg.world)
    totals = [0.0, 0.0]
    for k, rotor in enumerate(rotors):
        u = v_P + np.cross(omega_P, np.array(rotor.position_m))
        axis = np.array(rotor.thrust_axis)
        v_ax = float(u @ axis)
        v_edge = float(np.linalg.norm(u - v_ax * axis))
        p = rotor_electrical_power_W(
            np.array([kt * speeds[k] ** 2]), np.array([v_ax]), np.array([v_edge]), 5.4,
            cfg.cobot.disc_area_m2, cfg.cobot.efficiency.total,
        )  # fmt: skip
        totals[0 if k < 4 else 1] += float(p[0])
    assert w.cobot_state(0).battery.power_W == pytest.approx(totals[0], rel=1e-9)
    assert w.cobot_state(1).battery.power_W == pytest.approx(totals[1], rel=1e-9)
    assert totals[0] > 0.0
    assert totals[1] > 0.0


def _matrix(q: tuple[float, float, float, float]) -> np.ndarray:
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


@pytest.mark.parametrize(("background", "patch"), [(0.2, None), (0.01, 0.15)])
def test_undriven_pair_decelerates_with_the_local_ground_crr(background: float, patch: float | None) -> None:
    """The terrain's C_rr field (not the airframe's constant 0.01) sets the rolling resistance."""
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0", "pair.rolling_resistance=0.01"])
    patches = () if patch is None else (CrrPatch(0.0, 0.0, 50.0, patch),)
    terrain = GroundedTerrain(FlatTerrain(), CrrField(background, patches))
    w0 = 3.0
    w = World(cfg, terrain=terrain, start_docked=True, initial_pair_roll_rate_rad_s=w0)
    m, l, jy = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m, cfg.pair_inertia_kg_m2()[1]
    crr = background if patch is None else patch
    decel = crr * m * cfg.world.gravity_m_s2 * l / (jy + m * l * l)
    w.step(0.5)
    assert _pair_rate(w) == pytest.approx(w0 - 0.5 * decel, rel=1e-9)


def test_mixed_terrain_carries_its_field() -> None:
    t = terrain_by_name("sotra-mixed")
    assert isinstance(t, GroundedTerrain)
    for n, e in [(0.0, 0.0), (250.0, 0.0), (1_500.0, 0.0), (2_400.0, 30.0), (9_000.0, 0.0)]:
        assert t.crr_at(n, e) == t.ground.crr_at(n, e)
    assert t.height_m(1000.0, 0.0) == terrain_by_name("sotra-flank").height_m(1000.0, 0.0)
    assert t.crr_at(1_500.0, -20.0) == 0.2
