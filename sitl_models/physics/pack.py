"""Pack ``Airframe`` and ``companion.airframe.geometry`` into the arrays of ``physics.layout``.

All rotor geometry comes from ``companion.airframe.geometry``: each single Cobot's four rotors from
``cobot_rotors_B`` (the base Cobot with ``reversed_spin=True``), the docked pair's eight from
``pair_rotors_P`` with ``PAIR_TO_TOP_PX4`` / ``PAIR_TO_BASE_PX4`` saying which Cobot's PX4 motor
drives pair rotor 1..8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from companion.airframe import Airframe
from companion.airframe.geometry import Rotor, cobot_rotors_B, pair_rotors_P
from mavlink_dialect.pair_frames import PAIR_TO_BASE_PX4, PAIR_TO_TOP_PX4

from . import layout as L  # noqa: N812


@dataclass(frozen=True, slots=True)
class StepOptions:
    """Numerical choices of the SITL (not physical parameters): see docs/physics.md."""

    physics_dt_s: float = 0.001
    power_update_period_s: float = 0.01
    dock_pose_duration_s: float = 1.5
    hard_landing_speed_m_s: float = 1.5
    stick_rate_rad_s: float = 1e-3
    airborne_clearance_m: float = 0.005


def _rotor_row(rotor: Rotor, k_tau: float) -> list[float]:
    px, py, pz = rotor.position_m
    ax, ay, az = rotor.thrust_axis
    rx, ry, rz = rotor.reaction_axis
    torque = (py * az - pz * ay + k_tau * rx, pz * ax - px * az + k_tau * ry, px * ay - py * ax + k_tau * rz)
    return [px, py, pz, ax, ay, az, *torque]


def face_offset_m(cfg: Airframe) -> float:
    """Docking face below a Cobot's CoM: h_rotor_to_rotor / 4, as in ``Airframe.pair_inertia``."""
    return cfg.pair.height_rotor_to_rotor_m / 4.0


def cobot_params(cfg: Airframe, count: int) -> NDArray[np.float64]:
    c, w = cfg.cobot, cfg.world
    row = np.zeros(L.NCP)
    row[L.CP_MASS] = c.mass_kg
    row[L.CP_JX : L.CP_JZ + 1] = c.inertia_flying_kg_m2
    row[L.CP_KT] = c.k_t(w)
    row[L.CP_KTAU] = c.torque_to_thrust_m
    row[L.CP_TAU_M] = c.motor_time_constant_s
    row[L.CP_NMIN] = c.min_rotor_speed_rad_s
    row[L.CP_NMAX] = c.max_rotor_speed_rad_s(w)
    row[L.CP_CD] = c.drag_coefficient
    row[L.CP_DRAG_H] = c.height_rotor_to_base_m
    row[L.CP_L] = cfg.pair.cylinder_radius_m
    row[L.CP_W] = cfg.pair.cylinder_width_m
    row[L.CP_FACE] = face_offset_m(cfg)
    row[L.CP_DISC] = c.disc_area_m2
    row[L.CP_EFF] = c.efficiency.total
    row[L.CP_HOVER_N] = c.hover_rotor_speed_rad_s(w)
    return np.tile(row, (count, 1))


def cobot_rotor_table(cfg: Airframe, count: int, base_index: int) -> NDArray[np.float64]:
    rot = np.zeros((count, 4, L.NR))
    for i in range(count):
        for r, rotor in enumerate(cobot_rotors_B(cfg.cobot, reversed_spin=i == base_index)):
            rot[i, r] = _rotor_row(rotor, cfg.cobot.torque_to_thrust_m)
    return rot


def pair_tables(
    cfg: Airframe, top_index: int, base_index: int
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """PROT[8, NR] in P and PMAP[8, 2] = (Cobot index, PX4 motor index) of pair rotors 1..8."""
    rotors = pair_rotors_P(cfg.cobot, cfg.pair.height_rotor_to_rotor_m)
    prot = np.array([_rotor_row(r, cfg.cobot.torque_to_thrust_m) for r in rotors])
    pmap = np.full((8, 2), -1, dtype=np.int64)
    if top_index >= 0:
        for k in range(4):
            pmap[k] = (top_index, PAIR_TO_TOP_PX4[k])
            pmap[4 + k] = (base_index, PAIR_TO_BASE_PX4[k])
    return prot, pmap


def global_params(cfg: Airframe, top_index: int, base_index: int, opts: StepOptions) -> NDArray[np.float64]:
    g = np.zeros(L.NG)
    g[L.G_GRAV] = cfg.world.gravity_m_s2
    g[L.G_RHO] = cfg.world.air_density_kg_m3
    g[L.G_POWER_EVERY] = max(1, round(opts.power_update_period_s / opts.physics_dt_s))
    g[L.G_FLIP_TIME] = opts.dock_pose_duration_s
    g[L.G_TOP] = top_index
    g[L.G_BASE] = base_index
    g[L.G_PAIR_MASS] = cfg.pair_mass_kg()
    g[L.G_PJX : L.G_PJZ + 1] = cfg.pair_inertia_kg_m2()
    g[L.G_PAIR_L] = cfg.pair.cylinder_radius_m
    g[L.G_PAIR_W] = cfg.pair.cylinder_width_m
    g[L.G_PAIR_H] = cfg.pair.height_rotor_to_rotor_m
    g[L.G_CRR] = cfg.pair.rolling_resistance
    pem = cfg.cobot.pem
    g[L.G_PEM_FORCE] = pem.holding_force_total_N
    g[L.G_CAPTURE] = pem.capture_distance_m
    g[L.G_FUNNEL_M] = pem.funnel_tolerance_m
    g[L.G_FUNNEL_RAD] = math.radians(pem.funnel_yaw_tolerance_deg)
    g[L.G_HARD_LANDING] = opts.hard_landing_speed_m_s
    g[L.G_STICK_RAD_S] = opts.stick_rate_rad_s
    g[L.G_AIRBORNE_M] = opts.airborne_clearance_m
    return g
