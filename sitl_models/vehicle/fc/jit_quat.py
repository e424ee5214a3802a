"""Compiled twins of ``vehicle.quat`` on scalar floats and tuples (the flight core's helpers).

Same conventions and the same operations in the same order as the Python helpers, so the compiled
cascade gives the Python one's numbers (``tests/test_fc_equivalence.py``): quaternions (w, x, y,
z), Hamilton, ``q_ned_frd`` rotates FRD body vectors into NED.
"""

from __future__ import annotations

import math

from .jit import jit

V3 = tuple[float, float, float]
Q4 = tuple[float, float, float, float]


@jit
def cross(ax: float, ay: float, az: float, bx: float, by: float, bz: float) -> V3:
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


@jit
def normalized(x: float, y: float, z: float) -> V3:
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        return (0.0, 0.0, 0.0)
    return (x / n, y / n, z / n)


@jit
def q_mul(aw: float, ax: float, ay: float, az: float, bw: float, bx: float, by: float, bz: float) -> Q4:
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@jit
def q_normalized(w: float, x: float, y: float, z: float) -> Q4:
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n < 1e-12:
        return (1.0, 0.0, 0.0, 0.0)
    return (w / n, x / n, y / n, z / n)


@jit
def q_canonical(w: float, x: float, y: float, z: float) -> Q4:
    if w >= 0.0:
        return (w, x, y, z)
    return (-w, -x, -y, -z)


@jit
def rotate(w: float, x: float, y: float, z: float, vx: float, vy: float, vz: float) -> V3:
    """q v q^-1 (quat.rotate)."""
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


@jit
def yaw_of(w: float, x: float, y: float, z: float) -> float:
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@jit
def from_axis_angle(ax: float, ay: float, az: float, angle_rad: float) -> Q4:
    nx, ny, nz = normalized(ax, ay, az)
    s = math.sin(0.5 * angle_rad)
    return (math.cos(0.5 * angle_rad), nx * s, ny * s, nz * s)


@jit
def from_two_vectors(sx: float, sy: float, sz: float, dx: float, dy: float, dz: float) -> Q4:
    """quat.from_two_vectors: the shortest rotation taking unit ``s`` onto unit ``d``."""
    c = sx * dx + sy * dy + sz * dz
    crx, cry, crz = cross(sx, sy, sz, dx, dy, dz)
    if c < -1.0 + 1e-9:
        if abs(sx) < 0.9:
            px, py, pz = cross(sx, sy, sz, 1.0, 0.0, 0.0)
        else:
            px, py, pz = cross(sx, sy, sz, 0.0, 1.0, 0.0)
        return from_axis_angle(px, py, pz, math.pi)
    return q_normalized(1.0 + c, crx, cry, crz)


@jit
def from_dcm_columns(
    m00: float, m10: float, m20: float, m01: float, m11: float, m21: float, m02: float, m12: float, m22: float
) -> Q4:
    """quat.from_dcm_columns(x_col, y_col, z_col) with the columns spelled out."""
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        return q_normalized(0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s)
    if m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        return q_normalized((m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s)
    if m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        return q_normalized((m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s)
    s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
    return q_normalized((m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s)
