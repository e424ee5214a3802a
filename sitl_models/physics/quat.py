"""Scalar quaternion and vector helpers for the compiled step (Hamilton, (w, x, y, z)).

``rotate(q, v)`` maps a body vector into NED: v_ned = q v_B q^-1 (world_api's convention).
"""

from __future__ import annotations

import math

from .jit import jit


@jit
def rotate(
    qw: float, qx: float, qy: float, qz: float, vx: float, vy: float, vz: float
) -> tuple[float, float, float]:
    """q v q^-1 for a unit quaternion: v + 2w (u x v) + 2 u x (u x v), u = (qx, qy, qz)."""
    tx = 2.0 * (qy * vz - qz * vy)
    ty = 2.0 * (qz * vx - qx * vz)
    tz = 2.0 * (qx * vy - qy * vx)
    return (
        vx + qw * tx + (qy * tz - qz * ty),
        vy + qw * ty + (qz * tx - qx * tz),
        vz + qw * tz + (qx * ty - qy * tx),
    )


@jit
def rotate_inv(
    qw: float, qx: float, qy: float, qz: float, vx: float, vy: float, vz: float
) -> tuple[float, float, float]:
    """q^-1 v q: a NED vector in the body frame."""
    return rotate(qw, -qx, -qy, -qz, vx, vy, vz)


@jit
def mul(
    aw: float, ax: float, ay: float, az: float, bw: float, bx: float, by: float, bz: float
) -> tuple[float, float, float, float]:
    """Hamilton product a b."""
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


@jit
def normalize4(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:  # keep w >= 0 so the same attitude always has the same numbers
        n = -n
    return w / n, x / n, y / n, z / n


@jit
def from_rotvec(rx: float, ry: float, rz: float) -> tuple[float, float, float, float]:
    """exp of a rotation vector (axis times angle, rad)."""
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    if angle < 1e-12:
        return 1.0, 0.5 * rx, 0.5 * ry, 0.5 * rz
    s = math.sin(0.5 * angle) / angle
    return math.cos(0.5 * angle), rx * s, ry * s, rz * s


@jit
def from_axes(
    xx: float, xy: float, xz: float, zx: float, zy: float, zz: float
) -> tuple[float, float, float, float]:
    """The attitude whose body x and z axes are the given orthonormal NED vectors (y = z cross x)."""
    yx = zy * xz - zz * xy
    yy = zz * xx - zx * xz
    yz = zx * xy - zy * xx
    # rotation matrix columns: x, y, z (body axes in NED); Shepperd's method
    m00, m01, m02 = xx, yx, zx
    m10, m11, m12 = xy, yy, zy
    m20, m21, m22 = xz, yz, zz
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        w, x, y, z = (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        w, x, y, z = (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        w, x, y, z = (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s
    return normalize4(w, x, y, z)


@jit
def rest_attitude(
    qw: float, qx: float, qy: float, qz: float, nx: float, ny: float, nz: float, on_shell: bool
) -> tuple[float, float, float, float]:
    """Attitude at rest on a support with upward unit normal n (NED), keeping the heading.

    Upright (on its feet): body z = -n. On its shell (dock pose): body z = +n, i.e. turned
    180 deg about body x. Body x is the current x projected onto the support plane.
    """
    sgn = 1.0 if on_shell else -1.0
    zx, zy, zz = sgn * nx, sgn * ny, sgn * nz
    bx, by, bz = rotate(qw, qx, qy, qz, 1.0, 0.0, 0.0)
    d = bx * zx + by * zy + bz * zz
    xx, xy, xz = bx - d * zx, by - d * zy, bz - d * zz
    nrm = math.sqrt(xx * xx + xy * xy + xz * xz)
    if nrm < 1e-6:  # body x along the normal: fall back to the body y axis for the heading
        yx, yy, yz = rotate(qw, qx, qy, qz, 0.0, 1.0, 0.0)
        xx, xy, xz = yy * zz - yz * zy, yz * zx - yx * zz, yx * zy - yy * zx
        nrm = math.sqrt(xx * xx + xy * xy + xz * xz)
    return from_axes(xx / nrm, xy / nrm, xz / nrm, zx, zy, zz)
