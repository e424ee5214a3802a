"""``companion.airframe.geometry`` and ``mavlink_dialect.pair_frames`` checked independently: the
docked pair's eight rotors in P follow from each Cobot's own PX4 quad-X rotors and the documented
frame relations, and reproduce the paper's M."""

from __future__ import annotations

import numpy as np
import pytest

from companion.airframe import geometry, load_airframe
from mavlink_dialect import pair_frames

CFG = load_airframe("titan")
H = CFG.pair.height_rotor_to_rotor_m
K_TAU = CFG.cobot.torque_to_thrust_m
C = CFG.cobot.c_m
R_TOP_TO_P = np.diag([1.0, -1.0, -1.0])  # 180 deg about x_P: x_top = x_P, y_top = -y_P, z_top = -z_P
R_BASE_TO_P = np.eye(3)  # the base's FRD frame is P


def _cobot_in_P(rotors: tuple[geometry.Rotor, ...], R: np.ndarray, rotor_plane_m: float) -> list[tuple]:
    """Each rotor of a Cobot, its rotor plane ``rotor_plane_m`` from the docking plane, in P."""
    out = []
    for r in rotors:
        p_B = np.array(r.position_m) + np.array([0.0, 0.0, -rotor_plane_m])  # rotors on the -z_B side
        out.append((R @ p_B, R @ np.array(r.thrust_axis), R @ np.array(r.reaction_axis)))
    return out


def test_pair_rotors_are_each_cobots_own_rotors_seen_from_P() -> None:
    pair = geometry.pair_rotors_P(CFG.cobot, H)
    top = _cobot_in_P(geometry.cobot_rotors_B(CFG.cobot), R_TOP_TO_P, 0.0)
    base = _cobot_in_P(geometry.cobot_rotors_B(CFG.cobot, reversed_spin=True), R_BASE_TO_P, 0.0)
    for k in range(4):
        for own, paper_index, z_side in ((top[pair_frames.PAIR_TO_TOP_PX4[k]], k, +1.0),
                                         (base[pair_frames.PAIR_TO_BASE_PX4[k]], k + 4, -1.0)):
            p_P, axis_P, reaction_P = own
            rotor = pair[paper_index]
            np.testing.assert_allclose(rotor.position_m[:2], p_P[:2], atol=1e-12)
            np.testing.assert_allclose(rotor.thrust_axis, axis_P, atol=1e-12)
            np.testing.assert_allclose(rotor.reaction_axis, reaction_P, atol=1e-12)
            # each Cobot's rotors are on its own side of the docking plane: top +z_P, base -z_P
            assert rotor.position_m[2] == pytest.approx(z_side * H / 2.0)


def test_top_cobot_is_above_the_base_at_rest_and_thrusts_up() -> None:
    """Base in dock pose: propellers (its -z_B) point to the ground, so z_P = z_base is up (NED -z)."""
    R_P_to_NED = np.diag([1.0, -1.0, -1.0])  # base flipped over its x axis onto its shell
    up_ned = np.array([0.0, 0.0, -1.0])
    for i, rotor in enumerate(geometry.pair_rotors_P(CFG.cobot, H)):
        height = float(up_ned @ (R_P_to_NED @ np.array(rotor.position_m)))
        thrust_up = float(up_ned @ (R_P_to_NED @ np.array(rotor.thrust_axis)))
        if i < 4:  # the top Cobot flies onto the base the right way up: above it, thrust up
            assert height > 0.0
            assert thrust_up == pytest.approx(1.0)
        else:  # the base's rotors point to the ground below the docking plane
            assert height < 0.0
            assert thrust_up == pytest.approx(-1.0)


def test_pair_rotors_reproduce_the_papers_allocation_matrix() -> None:
    """[f_cmd, tau_x, tau_y, tau_z] = M [fA..fD], f_X = f_i - f_(i+4) (paper, eq. for M)."""
    M_paper = np.array([
        [1.0, 1.0, 1.0, 1.0],
        [-C, C, C, -C],
        [-C, -C, C, C],
        [-K_TAU, K_TAU, -K_TAU, K_TAU],
    ])
    rotors = geometry.pair_rotors_P(CFG.cobot, H)
    for k in range(4):
        for sign, rotor in ((1.0, rotors[k]), (-1.0, rotors[k + 4])):
            f = sign  # a unit pair force f_X = +1 as f_i = 1 or f_(i+4) = 1
            r = np.array(rotor.position_m)
            a = np.array(rotor.thrust_axis)
            force = abs(f) * a
            torque = np.cross(r, force) + K_TAU * abs(f) * np.array(rotor.reaction_axis)
            np.testing.assert_allclose([force[2], *torque], sign * M_paper[:, k], atol=1e-12)


def test_worked_example_of_docs_frames() -> None:
    """docs/frames.md: tau_y = 0.1 N m, f_cmd = 0 on Titan -> fA = fB = -0.3129 N, fC = fD = +0.3129 N,
    top PX4 motors 2 and 4 and base PX4 motors 1 and 3 at 205.9 rad/s, the others stopped."""
    M = np.array([[1, 1, 1, 1], [-C, C, C, -C], [-C, -C, C, C], [-K_TAU, K_TAU, -K_TAU, K_TAU]])
    f = np.linalg.solve(M, [0.0, 0.0, 0.1, 0.0])
    np.testing.assert_allclose(f, [-0.3129, -0.3129, 0.3129, 0.3129], atol=1e-4)
    kt = CFG.cobot.k_t(CFG.world)
    n_top, n_base = [0.0] * 4, [0.0] * 4
    for k in range(4):
        if f[k] >= 0:
            n_top[pair_frames.PAIR_TO_TOP_PX4[k]] = float(np.sqrt(f[k] / kt))
        else:
            n_base[pair_frames.PAIR_TO_BASE_PX4[k]] = float(np.sqrt(-f[k] / kt))
    np.testing.assert_allclose(n_top, [0.0, 205.9, 0.0, 205.9], atol=0.05)
    np.testing.assert_allclose(n_base, [205.9, 0.0, 205.9, 0.0], atol=0.05)
    # the rotors' own wrench: pure torque about y_P
    rotors = geometry.pair_rotors_P(CFG.cobot, H)
    speeds = [n_top[pair_frames.PAIR_TO_TOP_PX4[k]] for k in range(4)]
    speeds += [n_base[pair_frames.PAIR_TO_BASE_PX4[k]] for k in range(4)]
    force, torque = np.zeros(3), np.zeros(3)
    for rotor, n in zip(rotors, speeds, strict=True):
        fi = kt * n * n
        force += fi * np.array(rotor.thrust_axis)
        torque += np.cross(rotor.position_m, fi * np.array(rotor.thrust_axis))
        torque += K_TAU * fi * np.array(rotor.reaction_axis)
    np.testing.assert_allclose(force, 0.0, atol=1e-12)
    np.testing.assert_allclose(torque, [0.0, 0.1, 0.0], atol=1e-12)


def test_body_rates_of_either_cobot_map_to_P() -> None:
    w = (0.1, 0.2, 0.3)
    np.testing.assert_allclose(pair_frames.top_to_pair_rate(w), R_TOP_TO_P @ np.array(w))
    np.testing.assert_allclose(pair_frames.base_to_pair_rate(w), R_BASE_TO_P @ np.array(w))
