"""Control allocation of one Cobot: (collective thrust, body torque) -> four rotor speeds.

The effectiveness matrix is built from the Cobot's own rotor geometry
(``companion.airframe.geometry.cobot_rotors_B``): rotor i at ``r_i`` with thrust ``f_i a_i`` and reaction
torque ``k_tau f_i e_i`` gives

    [T, tau_x, tau_y, tau_z]^T = A f,   A[:, i] = (-a_i,z, r_i x a_i + k_tau e_i)

(T along -z_B, the FRD body's "up"). The base Cobot spins its propellers the other way from PX4's
quad-X (``reversed_spin=True``), so only its yaw row changes sign; the same code serves both.

Saturation, in the manner of PX4's sequential desaturation: without airmode (``MC_AIRMODE`` 0,
PX4's default) the collective thrust is kept and the roll/pitch torque is scaled down until every
rotor fits; with airmode the thrust is shifted up or down to make room (and roll/pitch scaled only
when their spread does not fit). Yaw then gets whatever headroom is left.
Rotor force limits are [k_t n_min^2, f_max]; f = k_t n^2 (paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from companion.airframe.geometry import Rotor

from .quat import Vec3, cross

Vec4 = tuple[float, float, float, float]
Row4 = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class Mixer:
    """Effectiveness ``a_rows`` (4 x 4, rows T, tau_x, tau_y, tau_z) and its inverse."""

    a_rows: tuple[Row4, Row4, Row4, Row4]
    a_inv_rows: tuple[Row4, Row4, Row4, Row4]
    k_t: float
    f_min_N: float
    f_max_N: float
    airmode: bool = True


@dataclass(frozen=True, slots=True)
class MixerOutput:
    rotor_speed_rad_s: Vec4
    rotor_force_N: Vec4
    thrust_N: float  # what the allocated forces produce
    torque_B_Nm: Vec3
    saturated_rp: bool  # roll/pitch torque had to be scaled down
    saturated_yaw: bool  # yaw torque had to be scaled down


def build_mixer(
    rotors: tuple[Rotor, ...],
    k_t: float,
    k_tau_m: float,
    f_max_N: float,
    n_min_rad_s: float = 0.0,
    airmode: bool = True,
) -> Mixer:
    """The effectiveness matrix of four rotors and its inverse (raises if it is singular)."""
    if len(rotors) != 4:
        raise ValueError(f"a Cobot has 4 rotors, got {len(rotors)}")
    cols = []
    for r in rotors:
        tau = cross(r.position_m, r.thrust_axis)
        cols.append(
            (
                -r.thrust_axis[2],
                tau[0] + k_tau_m * r.reaction_axis[0],
                tau[1] + k_tau_m * r.reaction_axis[1],
                tau[2] + k_tau_m * r.reaction_axis[2],
            )
        )
    a = np.array(cols, dtype=float).T
    a_inv = np.linalg.inv(a)
    rows = tuple(tuple(float(x) for x in row) for row in a)
    inv_rows = tuple(tuple(float(x) for x in row) for row in a_inv)
    return Mixer(
        a_rows=rows,  # type: ignore[arg-type]
        a_inv_rows=inv_rows,  # type: ignore[arg-type]
        k_t=k_t,
        f_min_N=k_t * n_min_rad_s * n_min_rad_s,
        f_max_N=f_max_N,
        airmode=airmode,
    )


def _col(m: Mixer, j: int) -> Vec4:
    r = m.a_inv_rows
    return (r[0][j], r[1][j], r[2][j], r[3][j])


def _rp_part(m: Mixer, tx: float, ty: float) -> Vec4:
    r = m.a_inv_rows
    return (
        r[0][1] * tx + r[0][2] * ty,
        r[1][1] * tx + r[1][2] * ty,
        r[2][1] * tx + r[2][2] * ty,
        r[3][1] * tx + r[3][2] * ty,
    )


def _headroom_scale(f: Vec4, d: Vec4, lo: float, hi: float) -> float:
    """Largest s in [0, 1] with lo <= f_i + s d_i <= hi for all i (f assumed inside)."""
    s = 1.0
    for fi, di in zip(f, d, strict=True):
        if di > 1e-15:
            s = min(s, max(0.0, (hi - fi) / di))
        elif di < -1e-15:
            s = min(s, max(0.0, (lo - fi) / di))
    return s


def allocate(m: Mixer, thrust_N: float, torque_B_Nm: Vec3) -> MixerOutput:
    """Rotor speeds for a thrust (>= 0, along -z_B) and a body torque; NaN inputs count as 0."""
    t = thrust_N if math.isfinite(thrust_N) else 0.0
    tx, ty, tz = (x if math.isfinite(x) else 0.0 for x in torque_B_Nm)
    t = min(max(t, 4.0 * m.f_min_N), 4.0 * m.f_max_N)
    lo, hi = m.f_min_N, m.f_max_N
    u_t = _col(m, 0)
    f_rp = _rp_part(m, tx, ty)
    base = (t * u_t[0], t * u_t[1], t * u_t[2], t * u_t[3])
    sat_rp = False
    if not m.airmode:
        # PX4 mixAirmodeDisabled: thrust is never raised; roll/pitch shrink to fit around it
        k = _headroom_scale(base, f_rp, lo, hi)
        if k < 1.0:
            f_rp = (f_rp[0] * k, f_rp[1] * k, f_rp[2] * k, f_rp[3] * k)
            sat_rp = True
        f = (base[0] + f_rp[0], base[1] + f_rp[1], base[2] + f_rp[2], base[3] + f_rp[3])
    else:
        span = max(f_rp) - min(f_rp)
        if span > hi - lo:
            k = (hi - lo) / span
            f_rp = (f_rp[0] * k, f_rp[1] * k, f_rp[2] * k, f_rp[3] * k)
            sat_rp = True
        f = (base[0] + f_rp[0], base[1] + f_rp[1], base[2] + f_rp[2], base[3] + f_rp[3])
        # airmode: shift the collective thrust up (or down) until every rotor is inside
        f_lo, f_hi = min(f), max(f)
        u_min = min(u_t)
        shift = (lo - f_lo) / u_min if f_lo < lo else (hi - f_hi) / u_min if f_hi > hi else 0.0
        if shift != 0.0:
            f = (f[0] + shift * u_t[0], f[1] + shift * u_t[1], f[2] + shift * u_t[2], f[3] + shift * u_t[3])
    # clamp residual rounding
    f = (min(max(f[0], lo), hi), min(max(f[1], lo), hi), min(max(f[2], lo), hi), min(max(f[3], lo), hi))
    u_y = _col(m, 3)
    d_y = (u_y[0] * tz, u_y[1] * tz, u_y[2] * tz, u_y[3] * tz)
    s_y = _headroom_scale(f, d_y, lo, hi)
    f = (f[0] + s_y * d_y[0], f[1] + s_y * d_y[1], f[2] + s_y * d_y[2], f[3] + s_y * d_y[3])
    f = (min(max(f[0], lo), hi), min(max(f[1], lo), hi), min(max(f[2], lo), hi), min(max(f[3], lo), hi))
    a = m.a_rows
    out = tuple(a[k][0] * f[0] + a[k][1] * f[1] + a[k][2] * f[2] + a[k][3] * f[3] for k in range(4))
    kt = m.k_t
    n = (math.sqrt(f[0] / kt), math.sqrt(f[1] / kt), math.sqrt(f[2] / kt), math.sqrt(f[3] / kt))
    return MixerOutput(
        rotor_speed_rad_s=n,
        rotor_force_N=f,
        thrust_N=out[0],
        torque_B_Nm=(out[1], out[2], out[3]),
        saturated_rp=sat_rp,
        saturated_yaw=s_y < 1.0 - 1e-9 and abs(tz) > 0.0,
    )
