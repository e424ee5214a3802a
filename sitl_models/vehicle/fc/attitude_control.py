"""Attitude loop as PX4's mc_att_control (AttitudeControl.cpp): quaternion error to body rates.

Reduced attitude first (tilt, with full priority), then yaw with weight
``yaw_w = clamp(P_yaw / P_roll, 0, 1)``; the rate setpoint is ``2 sign(q_e,w) q_e,xyz .* P`` plus
the yaw-rate feedforward expressed in the body frame, each axis clamped to its rate limit.
Brescianini, Hehn, D'Andrea, "Nonlinear quadrocopter attitude control", ETH 2013, is PX4's source.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .quat import Quat, Vec3, from_two_vectors, q_canonical, q_conj, q_mul, rotate

_Z: Vec3 = (0.0, 0.0, 1.0)


@dataclass(frozen=True, slots=True)
class AttitudeGains:
    """P gains per axis [1/s] and rate limits [rad/s] (PX4 MC_*_P, MC_*RATE_MAX)."""

    p: Vec3 = (6.5, 6.5, 2.8)
    rate_max_rad_s: Vec3 = (math.radians(220.0), math.radians(220.0), math.radians(200.0))


def attitude_rate_sp(
    gains: AttitudeGains, q_ned_frd: Quat, q_sp_ned_frd: Quat, yawspeed_ff_rad_s: float = 0.0
) -> Vec3:
    """Body-rate setpoint (FRD, rad/s) that turns ``q_ned_frd`` toward ``q_sp_ned_frd``."""
    q = q_ned_frd
    qd = q_sp_ned_frd
    e_z = rotate(q, _Z)
    e_z_d = rotate(qd, _Z)
    qd_red = from_two_vectors(e_z, e_z_d)
    # a tilt error close to 180 deg: take the full attitude (yaw cannot be separated)
    near_flip = abs(qd_red[1]) > 1.0 - 1e-5 or abs(qd_red[2]) > 1.0 - 1e-5
    qd_red = qd if near_flip else q_mul(qd_red, q)
    q_mix = q_canonical(q_mul(q_conj(qd_red), qd))
    yaw_w = min(max(gains.p[2] / gains.p[0], 0.0), 1.0) if gains.p[0] > 0.0 else 0.0
    w = min(max(q_mix[0], -1.0), 1.0)
    z = min(max(q_mix[3], -1.0), 1.0)
    qd = q_mul(qd_red, (math.cos(yaw_w * math.acos(w)), 0.0, 0.0, math.sin(yaw_w * math.asin(z))))
    qe = q_canonical(q_mul(q_conj(q), qd))
    eq = (2.0 * qe[1], 2.0 * qe[2], 2.0 * qe[3])
    rate = [eq[0] * gains.p[0], eq[1] * gains.p[1], eq[2] * gains.p[2]]
    if yawspeed_ff_rad_s != 0.0 and math.isfinite(yawspeed_ff_rad_s):
        # world-z yaw rate expressed in the body frame: q^-1 * (0, 0, 1)
        ff = rotate(q_conj(q), _Z)
        rate = [rate[k] + ff[k] * yawspeed_ff_rad_s for k in range(3)]
    lim = gains.rate_max_rad_s
    return (
        min(max(rate[0], -lim[0]), lim[0]),
        min(max(rate[1], -lim[1]), lim[1]),
        min(max(rate[2], -lim[2]), lim[2]),
    )
