"""The paper's control allocation for the docked pair (pure functions, frame P = the paper's B).

Paper, "Motion control strategies", rolling Shapeshifter::

    [f_cmd, tau_x, tau_y, tau_z]^T = M [f_A, f_B, f_C, f_D]^T

    M = [[  1,    1,    1,    1  ],
         [ -c,    c,    c,   -c  ],
         [ -c,   -c,    c,    c  ],
         [-k_tau, k_tau, -k_tau, k_tau]],   c = a / sqrt(2)

with pair forces f_A = f_1 - f_5, ..., f_D = f_4 - f_8 along +z_P. The rows of M are orthogonal
(each of squared norm 4 before the diagonal scaling), so M^-1 = U^T diag(1, 1/c, 1/c, 1/k_tau) / 4
in closed form. With f_cmd = 0 (pure torque) a pair force goes to one rotor of its pair: f >= 0 to
rotor i (top Cobot), f < 0 to rotor i + 4 (base Cobot), n = sqrt(|f| / k_t) (f = k_t n^2).

Saturation keeps the torque's direction: the allocation is linear in tau, so when a pair force
exceeds one rotor's thrust limit the whole torque is scaled by f_max / max|f_k| -- never the forces
clipped one by one (which would turn the torque). NaN or infinite torques are refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from companion.airframe.params import Airframe
from mavlink_dialect.pair_frames import PAIR_TO_BASE_PX4, PAIR_TO_TOP_PX4

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]


class AllocationError(ValueError):
    """An input the allocation refuses (NaN, infinite); the message says which."""


@dataclass(frozen=True, slots=True)
class PairAllocation:
    """Constants of M and of the rotors: c = a/sqrt(2), k_tau (tau_i = k_tau f_i), k_t, f_max."""

    c_m: float
    k_tau_m: float
    k_t_N_s2_rad2: float
    f_max_rotor_N: float

    def __post_init__(self) -> None:
        for name in ("c_m", "k_tau_m", "k_t_N_s2_rad2", "f_max_rotor_N"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise AllocationError(f"allocation constant {name} must be finite and > 0, got {value}")

    @classmethod
    def from_config(cls, cfg: Airframe) -> PairAllocation:
        cobot = cfg.cobot
        return cls(
            c_m=cobot.c_m,
            k_tau_m=cobot.torque_to_thrust_m,
            k_t_N_s2_rad2=cobot.k_t(cfg.world),
            f_max_rotor_N=cobot.max_thrust_rotor_N,
        )


@dataclass(frozen=True, slots=True)
class RotorCommand:
    """The allocation's output: pair forces, the torque they make, and each Cobot's speeds."""

    f_pair_N: Vec4  # f_A..f_D along +z_P
    tau_applied_P_Nm: Vec3  # torque after saturation (same direction as requested)
    scale: float  # 1.0 when not saturated, else f_max / max|f_k| < 1
    n_top_px4_rad_s: Vec4  # top Cobot, PX4 motor order
    n_base_px4_rad_s: Vec4  # base Cobot, PX4 motor order


def _check_finite(name: str, values: tuple[float, ...]) -> None:
    for v in values:
        if not math.isfinite(v):
            raise AllocationError(f"{name} must be finite, got {values}")


def allocation_matrix(alloc: PairAllocation) -> tuple[Vec4, Vec4, Vec4, Vec4]:
    """The paper's M (rows: f_cmd, tau_x, tau_y, tau_z)."""
    c, k = alloc.c_m, alloc.k_tau_m
    return ((1.0, 1.0, 1.0, 1.0), (-c, c, c, -c), (-c, -c, c, c), (-k, k, -k, k))


def wrench_from_pair_forces(alloc: PairAllocation, f_pair_N: Vec4) -> tuple[float, Vec3]:
    """(f_cmd, tau_P) = M f: the thrust along +z_P and the torque that pair forces produce."""
    fa, fb, fc, fd = f_pair_N
    c, k = alloc.c_m, alloc.k_tau_m
    f_cmd = fa + fb + fc + fd
    tau = (c * (-fa + fb + fc - fd), c * (-fa - fb + fc + fd), k * (-fa + fb - fc + fd))
    return f_cmd, tau


def pair_forces(alloc: PairAllocation, tau_P_Nm: Vec3, f_cmd_N: float = 0.0) -> Vec4:
    """f = M^-1 [f_cmd, tau] (closed form); f_cmd = 0 is the paper's pure-torque allocation."""
    _check_finite("tau_P_Nm", tau_P_Nm)
    _check_finite("f_cmd_N", (f_cmd_N,))
    a0 = f_cmd_N
    a1 = tau_P_Nm[0] / alloc.c_m
    a2 = tau_P_Nm[1] / alloc.c_m
    a3 = tau_P_Nm[2] / alloc.k_tau_m
    return (
        0.25 * (a0 - a1 - a2 - a3),
        0.25 * (a0 + a1 - a2 + a3),
        0.25 * (a0 + a1 + a2 - a3),
        0.25 * (a0 - a1 + a2 + a3),
    )


def saturation_scale(alloc: PairAllocation, f_pair_N: Vec4) -> float:
    """1.0 if every |f_k| <= f_max, else f_max / max|f_k| (the factor that keeps direction)."""
    peak = max(abs(f) for f in f_pair_N)
    if peak <= alloc.f_max_rotor_N:
        return 1.0
    return alloc.f_max_rotor_N / peak


def split_to_rotors(alloc: PairAllocation, f_pair_N: Vec4) -> tuple[Vec4, Vec4]:
    """Rotor speeds (top PX4 order, base PX4 order): f_k >= 0 to rotor k, f_k < 0 to rotor k+4."""
    top = [0.0, 0.0, 0.0, 0.0]
    base = [0.0, 0.0, 0.0, 0.0]
    kt = alloc.k_t_N_s2_rad2
    for k, f in enumerate(f_pair_N):
        if f >= 0.0:
            top[PAIR_TO_TOP_PX4[k]] = math.sqrt(f / kt)
        else:
            base[PAIR_TO_BASE_PX4[k]] = math.sqrt(-f / kt)
    return (top[0], top[1], top[2], top[3]), (base[0], base[1], base[2], base[3])


def torque_from_speeds(alloc: PairAllocation, n_top_px4_rad_s: Vec4, n_base_px4_rad_s: Vec4) -> Vec3:
    """The torque in P that the eight rotor speeds make (the allocation's inverse, M f).

    Pair force k is k_t (n_top^2 - n_base^2) of its two rotors (the top's pushes +z_P, the base's
    -z_P), whichever of them turns; this is what the ground estimate reads the torque from."""
    kt = alloc.k_t_N_s2_rad2
    f = tuple(
        kt * (n_top_px4_rad_s[PAIR_TO_TOP_PX4[k]] ** 2 - n_base_px4_rad_s[PAIR_TO_BASE_PX4[k]] ** 2)
        for k in range(4)
    )
    _, tau = wrench_from_pair_forces(alloc, (f[0], f[1], f[2], f[3]))
    return tau


def allocate(alloc: PairAllocation, tau_P_Nm: Vec3) -> RotorCommand:
    """The paper's allocation with f_cmd = 0 and direction-keeping saturation."""
    f = pair_forces(alloc, tau_P_Nm)
    s = saturation_scale(alloc, f)
    if s < 1.0:
        f = (f[0] * s, f[1] * s, f[2] * s, f[3] * s)
        tau = (tau_P_Nm[0] * s, tau_P_Nm[1] * s, tau_P_Nm[2] * s)
    else:
        tau = tau_P_Nm
    n_top, n_base = split_to_rotors(alloc, f)
    return RotorCommand(f, tau, s, n_top, n_base)


ZERO_SPEEDS: Vec4 = (0.0, 0.0, 0.0, 0.0)
