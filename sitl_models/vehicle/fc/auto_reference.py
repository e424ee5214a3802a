"""The reference an auto mode flies toward a target: trapezoidal speed profile, as PX4's flight
tasks smooth their setpoints (PX4 uses jerk-limited curves; a speed/acceleration limit is the
part that matters for Titan, where a 45 deg tilt gives only g tan 45 = 1.35 m/s^2 horizontally).

Horizontal and vertical parts are shaped separately: speed toward the target is
``min(v_max, sqrt(2 a d))`` (so it brakes to a stop at the target), and the reference velocity
moves toward it by at most ``a dt`` per step. The output is a position with velocity and
acceleration feedforwards, i.e. a PX4 trajectory setpoint (the commander feeds the vertical
acceleration forward: horizontally the trapezoid's steps would step the tilt).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .quat import Vec3


@dataclass(frozen=True, slots=True)
class Limits:
    v_xy_m_s: float
    v_up_m_s: float
    v_dn_m_s: float
    a_xy_m_s2: float
    a_z_m_s2: float


@dataclass(frozen=True, slots=True)
class Reference:
    p_ned_m: Vec3
    v_ned_m_s: Vec3
    a_ned_m_s2: Vec3 = (0.0, 0.0, 0.0)  # of the last step (the velocity change / dt, within the limits)


def stopping_point(p: Vec3, v: Vec3, lim: Limits) -> Vec3:
    """Where braking at the limits' accelerations from (p, v) would end."""
    a_xy = max(lim.a_xy_m_s2, 1e-3)
    a_z = max(lim.a_z_m_s2, 1e-3)
    sxy = math.hypot(v[0], v[1]) / (2.0 * a_xy)
    return (p[0] + v[0] * sxy, p[1] + v[1] * sxy, p[2] + v[2] * abs(v[2]) / (2.0 * a_z))


def _toward(v_now: float, v_des: float, dv: float) -> float:
    if v_des > v_now + dv:
        return v_now + dv
    if v_des < v_now - dv:
        return v_now - dv
    return v_des


def advance(ref: Reference, target: Vec3, lim: Limits, dt_s: float) -> Reference:
    """Move the reference one step toward ``target`` within the limits."""
    p, v = ref.p_ned_m, ref.v_ned_m_s
    # horizontal
    dx, dy = target[0] - p[0], target[1] - p[1]
    d = math.hypot(dx, dy)
    if d > 1e-6:
        s = min(lim.v_xy_m_s, math.sqrt(2.0 * lim.a_xy_m_s2 * d))
        vdx, vdy = dx / d * s, dy / d * s
    else:
        vdx, vdy = 0.0, 0.0
    ex, ey = vdx - v[0], vdy - v[1]
    e = math.hypot(ex, ey)
    dv = lim.a_xy_m_s2 * dt_s
    if e > dv:
        vx, vy = v[0] + ex / e * dv, v[1] + ey / e * dv
    else:
        vx, vy = vdx, vdy
    # vertical (z down: up is negative)
    dz = target[2] - p[2]
    vmax = lim.v_dn_m_s if dz > 0.0 else lim.v_up_m_s
    vdz = math.copysign(min(vmax, math.sqrt(2.0 * lim.a_z_m_s2 * abs(dz))), dz)
    vz = _toward(v[2], vdz, lim.a_z_m_s2 * dt_s)
    np_ = (p[0] + vx * dt_s, p[1] + vy * dt_s, p[2] + vz * dt_s)
    # do not step past the target (discrete overshoot)
    if d > 1e-6 and (np_[0] - p[0]) * dx + (np_[1] - p[1]) * dy > d * d:
        np_ = (target[0], target[1], np_[2])
        vx, vy = 0.0, 0.0
    if (np_[2] - target[2]) * (p[2] - target[2]) < 0.0:
        np_ = (np_[0], np_[1], target[2])
        vz = 0.0
    acc: Vec3 = (0.0, 0.0, 0.0)
    if dt_s > 0.0:
        axy, az = lim.a_xy_m_s2, lim.a_z_m_s2
        acc = (
            min(max((vx - v[0]) / dt_s, -axy), axy),
            min(max((vy - v[1]) / dt_s, -axy), axy),
            min(max((vz - v[2]) / dt_s, -az), az),
        )
    return Reference((np_[0], np_[1], np_[2]), (vx, vy, vz), acc)


def reached(ref: Reference, target: Vec3, tol_m: float = 0.05) -> bool:
    p = ref.p_ned_m
    return (
        math.hypot(target[0] - p[0], target[1] - p[1]) < tol_m
        and abs(target[2] - p[2]) < tol_m
        and math.hypot(*ref.v_ned_m_s) < 0.05
    )
