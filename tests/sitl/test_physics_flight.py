"""Single Cobots in flight and at rest: gravity, hover thrust, drag, ground contact, determinism."""

from __future__ import annotations

import math

import pytest

from companion.airframe import Airframe, load_airframe
from sitl_models.terrain import SlopeTerrain
from sitl_models.world import World


def _hover(cfg: Airframe) -> float:
    return cfg.cobot.hover_rotor_speed_rad_s(cfg.world)


@pytest.mark.parametrize("world_name", ["titan", "earth"])
def test_free_fall_matches_the_worlds_gravity(world_name: str) -> None:
    cfg = load_airframe(world_name, ["cobot.drag_coefficient=0.0"])
    w = World(cfg, initial_positions_ned_m=[(0.0, 0.0, -100.0), (0.0, 5.0, 0.0)])
    w.step(2.0)
    s = w.cobot_state(0)
    g = cfg.world.gravity_m_s2
    assert s.p_ned_m[2] == pytest.approx(-100.0 + 0.5 * g * 4.0, abs=1e-9)
    assert s.v_ned_m_s[2] == pytest.approx(2.0 * g, abs=1e-9)
    assert s.specific_force_B_m_s2 == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert not s.on_ground


def test_terminal_velocity_from_quadratic_drag() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, cobot_count=1, initial_positions_ned_m=[(0.0, 0.0, -500.0)])
    w.step(20.0)
    c, l = cfg.cobot, cfg.pair.cylinder_radius_m
    area = 2.0 * l * cfg.pair.cylinder_width_m  # falling flat: A = 2 l w (paper eq. Ax, a = 90 deg)
    v_term = math.sqrt(2.0 * c.mass_kg * cfg.world.gravity_m_s2 / (c.drag_coefficient * 5.4 * area))
    assert w.cobot_state(0).v_ned_m_s[2] == pytest.approx(v_term, rel=1e-6)


def test_hover_needs_m_g_of_total_thrust() -> None:
    cfg = load_airframe("titan")
    n = _hover(cfg)
    w = World(
        cfg, cobot_count=1, initial_positions_ned_m=[(0.0, 0.0, -10.0)], initial_rotor_speed_rad_s=[(n,) * 4]
    )
    w.step(5.0)
    s = w.cobot_state(0)
    thrust = 4.0 * cfg.cobot.k_t(cfg.world) * s.rotor_speed_rad_s[0] ** 2
    assert thrust == pytest.approx(cfg.cobot.mass_kg * cfg.world.gravity_m_s2, rel=1e-12)
    assert s.p_ned_m[2] == pytest.approx(-10.0, abs=1e-9)
    assert s.v_ned_m_s == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)
    assert s.specific_force_B_m_s2 == pytest.approx((0.0, 0.0, -cfg.world.gravity_m_s2), abs=1e-9)


def test_extra_thrust_accelerates_as_newton_says() -> None:
    cfg = load_airframe("earth", ["cobot.drag_coefficient=0.0"])
    n = _hover(cfg)
    w = World(
        cfg, cobot_count=1, initial_positions_ned_m=[(0.0, 0.0, -10.0)], initial_rotor_speed_rad_s=[(n,) * 4]
    )
    w.set_rotor_speed_cmd(0, (n * math.sqrt(1.02),) * 4)
    w.step(30.0 * cfg.cobot.motor_time_constant_s)  # the motor lag has settled
    a_up = -(w.cobot_state(0).specific_force_B_m_s2[2] + cfg.world.gravity_m_s2)
    assert a_up == pytest.approx(0.02 * cfg.world.gravity_m_s2, rel=1e-6)


def test_yaw_torque_spins_the_cobot_about_z_in_the_px4_sense() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, initial_positions_ned_m=[(0.0, 0.0, -10.0), (0.0, 5.0, -10.0)])
    n = _hover(cfg)
    # PX4 quad-X: motors 1, 2 are CCW and react +k_tau f about z_B (companion.airframe.geometry):
    # speeding them up yaws the top Cobot positively; the base Cobot (reversed spin) yaws the other way.
    for i in (0, 1):
        w.set_rotor_speed_cmd(i, (1.1 * n, 1.1 * n, 0.9 * n, 0.9 * n))
    w.step(0.3)
    r_top, r_base = w.cobot_state(0).omega_B_rad_s[2], w.cobot_state(1).omega_B_rad_s[2]
    assert r_top > 0.01
    assert r_base == pytest.approx(-r_top, rel=1e-9)


def test_rotor_commands_saturate_and_nan_is_zero_and_counted() -> None:
    cfg = load_airframe("titan")
    w = World(cfg)
    lo, hi = w.rotor_speed_limits_rad_s(0)
    assert hi == pytest.approx(cfg.cobot.max_rotor_speed_rad_s(cfg.world))
    w.set_rotor_speed_cmd(0, (1e6, -5.0, float("nan"), hi / 2))
    w.step(1.0)
    n = w.cobot_state(0).rotor_speed_rad_s
    assert n[0] == pytest.approx(hi)
    assert n[1] == pytest.approx(lo)
    assert n[2] == pytest.approx(0.0)
    assert n[3] == pytest.approx(hi / 2)
    assert w.counters["nan_commands"] == 1
    with pytest.raises(ValueError, match="4 rotor speeds"):
        w.set_rotor_speed_cmd(0, (1.0, 2.0))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="finite"):
        w.step(float("nan"))


def test_landed_cobot_rests_on_a_slope_without_sinking_or_jitter() -> None:
    cfg = load_airframe("titan")
    terrain = SlopeTerrain(10.0, uphill_azimuth_deg=30.0)
    w = World(cfg, terrain=terrain, initial_positions_ned_m=[(3.0, -2.0, 0.0), (0.0, 4.0, 0.0)])
    n = 0.7 * _hover(cfg)
    w.set_rotor_speed_cmd(0, (n, n, n, n))
    p0 = w.cobot_state(0).p_ned_m
    samples = []
    for _ in range(500):
        w.step(0.01)
        samples.append(w.cobot_state(0).p_ned_m)
    assert all(p == p0 for p in samples)  # bit-identical: no sinking, no jitter
    s = w.cobot_state(0)
    assert s.on_ground
    assert s.height_above_ground_m == pytest.approx(0.0, abs=1e-9)
    ground_z = -terrain.height_m(p0[0], p0[1])
    assert p0[2] < ground_z  # the CoM is above the surface
    # the body z axis is along the surface normal (downwards)
    qw, qx, qy, qz = s.q_ned_frd
    z_b = (2 * (qx * qz + qw * qy), 2 * (qy * qz - qw * qx), 1 - 2 * (qx * qx + qy * qy))
    normal = terrain.normal_ned(p0[0], p0[1])
    assert sum(a * b for a, b in zip(z_b, normal, strict=True)) == pytest.approx(-1.0, abs=1e-9)


def test_takeoff_and_touchdown() -> None:
    cfg = load_airframe("titan")
    w = World(cfg)
    n = _hover(cfg)
    w.set_rotor_speed_cmd(0, (1.2 * n,) * 4)
    w.step(2.0)
    s = w.cobot_state(0)
    assert not s.on_ground
    assert s.height_above_ground_m > 0.3
    w.set_rotor_speed_cmd(0, (0.9 * n,) * 4)
    for _ in range(200):
        w.step(0.1)
        if w.cobot_state(0).on_ground:
            break
    s = w.cobot_state(0)
    assert s.on_ground
    assert s.v_ned_m_s == (0.0, 0.0, 0.0)
    assert w.counters["touchdowns"] == 1
    assert w.counters["hard_landings"] == 0
    assert w.cobot_state(1).on_ground  # the other Cobot never moved


def _trajectory(seed: int) -> tuple[list[object], list[object]]:
    cfg = load_airframe("titan")
    w = World(cfg, seed=seed)
    n = _hover(cfg)
    truth: list[object] = []
    sensed: list[object] = []
    for k in range(300):
        w.set_rotor_speed_cmd(0, (1.3 * n, 1.2 * n, 1.25 * n, 1.2 * n + 0.1 * k))
        w.set_rotor_speed_cmd(1, (1.1 * n,) * 4)
        w.step(0.004)
        truth.append((w.cobot_state(0), w.cobot_state(1)))
        sensed.append((w.imu(0), w.imu(1), w.estimate(0), w.estimate(1)))
    return truth, sensed


def test_same_seed_same_trajectory_and_samples() -> None:
    t1, s1 = _trajectory(7)
    t2, s2 = _trajectory(7)
    t3, s3 = _trajectory(8)
    assert t1 == t2
    assert s1 == s2
    assert t1 == t3  # noise never feeds back into the truth
    assert s1 != s3


def test_imu_noise_statistics_and_bias() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, cobot_count=1, seed=3)
    gyro = [w.imu(0).gyro_B_rad_s[0] for _ in range(4000)]
    mean = sum(gyro) / len(gyro)
    std = math.sqrt(sum((g - mean) ** 2 for g in gyro) / len(gyro))
    assert std == pytest.approx(0.003, rel=0.1)
    assert abs(mean) < 0.01  # a bias of 1-sigma 2 mrad/s
    acc = w.imu(0).accel_B_m_s2
    assert acc[2] == pytest.approx(-cfg.world.gravity_m_s2, abs=0.2)  # at rest: reads -g on z


def test_estimate_is_truth_plus_small_seeded_noise() -> None:
    cfg = load_airframe("titan")
    w = World(cfg, cobot_count=1, seed=5)
    truth = w.cobot_state(0)
    samples = [w.estimate(0) for _ in range(2000)]
    mean_n = sum(e.p_ned_m[0] for e in samples) / len(samples)
    std_n = math.sqrt(sum((e.p_ned_m[0] - mean_n) ** 2 for e in samples) / len(samples))
    assert mean_n == pytest.approx(truth.p_ned_m[0], abs=2e-3)
    assert std_n == pytest.approx(0.01, rel=0.1)
    for e in samples[:50]:
        assert sum(a * b for a, b in zip(e.q_ned_frd, truth.q_ned_frd, strict=True)) > 0.9999
        assert sum(x * x for x in e.q_ned_frd) == pytest.approx(1.0)


def _spool_up(
    w: World, index: int, n_to: float, seconds: float, skew: float = 0.004
) -> list[tuple[float, ...]]:
    """Ramp the rotors slowly from rest through hover, as a flight controller spools up, with a
    small speed difference (a torque, as a rate loop commands on gyro noise), then hold. Returns
    the positions while the Cobot is on the ground."""
    steps = round(seconds / 0.001)
    grounded: list[tuple[float, ...]] = []
    for k in range(steps):
        n = n_to * (k + 1) / steps
        w.set_rotor_speed_cmd(index, (n * (1 + skew), n * (1 - skew), n * (1 + skew), n * (1 - skew)))
        w.step(0.001)
        st = w.cobot_state(index)
        if st.on_ground:
            grounded.append(st.p_ned_m)
    w.step(1.0)
    return grounded


@pytest.mark.parametrize("slope_deg", [0.0, 3.0])
def test_a_spool_up_on_the_ground_is_no_touchdown(slope_deg: float) -> None:
    """While the thrust passes the weight the body leaves its support and is put back in the same
    step many times: not a touchdown, and it does not walk (down the slope). One flight and one
    landing count one."""
    cfg = load_airframe("titan")
    w = World(cfg, terrain=SlopeTerrain(slope_deg), cobot_count=1)
    p0 = w.cobot_state(0).p_ned_m
    grounded = _spool_up(w, 0, 1.15 * _hover(cfg), 2.0)
    assert w.cobot_state(0).height_above_ground_m > 0.05  # it flew
    assert w.counters["touchdowns"] == 0
    drift = max(math.dist(p[:2], p0[:2]) for p in grounded)
    assert drift < 1e-6, f"walked {drift * 1000:.1f} mm on the ground"
    w.set_rotor_speed_cmd(0, (0.9 * _hover(cfg),) * 4)
    for _ in range(300):
        w.step(0.1)
        if w.cobot_state(0).on_ground:
            break
    assert w.cobot_state(0).on_ground
    assert w.counters["touchdowns"] == 1


def test_a_spool_up_on_the_base_is_no_second_rejected_latch() -> None:
    cfg = load_airframe("titan")
    n_hover = _hover(cfg)
    w = World(
        cfg,
        initial_positions_ned_m=[(0.05, 1.0, -0.8), (0.0, 1.0, 0.0)],  # 5 cm off: outside the funnels
        initial_rotor_speed_rad_s=[(n_hover,) * 4],
    )
    assert w.set_dock_pose(1, True) is None
    w.step(2.0)
    for _ in range(1500):
        w.set_rotor_speed_cmd(0, (0.97 * n_hover,) * 4)
        w.step(0.01)
        if w.cobot_state(0).on_ground:
            break
    assert w.counters["rejected_latches"] == 1
    _spool_up(w, 0, 1.15 * n_hover, 2.0)
    assert not w.cobot_state(0).on_ground
    assert w.counters["rejected_latches"] == 1
    assert w.counters["touchdowns"] == 0
