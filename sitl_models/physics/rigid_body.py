"""Newton-Euler rigid body with rotors and quadratic drag (paper, "Dynamic models").

Translation (paper eq. RollocopterDynamics:translation, written in NED where gravity is +g z):

    m a_ned = R_IB f_B + f_drag + m g e_z (+ r, the ground reaction, see rolling.py)

Rotation (paper eq. RollocopterDynamics:rotational, with the gyroscopic term):

    J dw_B/dt = tau_B - w_B x J w_B (- l R^T (n x r) + tau_rolling, see rolling.py)

Rotors: f_i = k_t n_i^2 along the rotor's thrust axis at its position; torque
pos_i x (f_i axis_i) + k_tau f_i reaction_axis_i (companion.airframe.geometry). Motor lag: first order with
``motor_time_constant_s``, integrated exactly over a step: n += (n_cmd - n)(1 - exp(-dt/T)).

Drag (paper eq. drag): f_drag = -1/2 C_d rho A |v| v with A the projection of the body's box
(2l along x, w along y, h along z) on the plane orthogonal to v: for a unit v_B = (u_x, u_y, u_z),
A = w h |u_x| + 2l h |u_y| + 2l w |u_z|, which for v in the x-z plane at angle a is the paper's
eq. Ax, A = (h|cos a| + 2l|sin a|) w.

Integration at a fixed step: position with the constant-acceleration update
(p += v dt + a dt^2/2, exact in free fall), velocity and body rates explicit, attitude by the
exponential map of the mean body rate over the step.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .jit import jit
from .power import rotor_electrical_power_scalar_W
from .quat import from_rotvec, mul, normalize4, rotate, rotate_inv

Arr = NDArray[np.float64]

_power_scalar = jit(rotor_electrical_power_scalar_W)


@jit
def motor_lag(S: Arr, i: int, CP: Arr, dt: float) -> None:
    """First-order lag of the four rotor speeds of Cobot ``i`` towards their (clamped) commands."""
    k = 1.0 - math.exp(-dt / CP[i, L.CP_TAU_M])
    for r in range(4):
        n = S[i, L.N0 + r]
        S[i, L.N0 + r] = n + (S[i, L.C0 + r] - n) * k


@jit
def cobot_wrench_B(S: Arr, i: int, CP: Arr, ROT: Arr) -> tuple[float, float, float, float, float, float]:
    """Total rotor force and torque of a single Cobot in its FRD frame."""
    kt = CP[i, L.CP_KT]
    fx = fy = fz = tx = ty = tz = 0.0
    for r in range(4):
        n = S[i, L.N0 + r]
        f = kt * n * n
        fx += f * ROT[i, r, L.R_AXIS]
        fy += f * ROT[i, r, L.R_AXIS + 1]
        fz += f * ROT[i, r, L.R_AXIS + 2]
        tx += f * ROT[i, r, L.R_TAU]
        ty += f * ROT[i, r, L.R_TAU + 1]
        tz += f * ROT[i, r, L.R_TAU + 2]
    return fx, fy, fz, tx, ty, tz


@jit
def drag_ned(
    S: Arr, b: int, cd: float, rho: float, h: float, two_l: float, w: float
) -> tuple[float, float, float]:
    """Quadratic drag on body row ``b`` (paper eq. drag with the projected area, module doc)."""
    vx, vy, vz = S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2]
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed < 1e-9:
        return 0.0, 0.0, 0.0
    ux, uy, uz = rotate_inv(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], vx, vy, vz)
    area = (w * h * abs(ux) + two_l * h * abs(uy) + two_l * w * abs(uz)) / speed
    k = -0.5 * cd * rho * area * speed
    return k * vx, k * vy, k * vz


@jit
def integrate_free(
    S: Arr,
    b: int,
    mass: float,
    jx: float,
    jy: float,
    jz: float,
    f_ned: tuple[float, float, float],
    tau_B: tuple[float, float, float],
    dt: float,
) -> None:
    """One Newton-Euler step of body row ``b`` under external NED force and body torque."""
    ax, ay, az = f_ned[0] / mass, f_ned[1] / mass, f_ned[2] / mass
    vx, vy, vz = S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2]
    S[b, L.PX] += vx * dt + 0.5 * ax * dt * dt
    S[b, L.PX + 1] += vy * dt + 0.5 * ay * dt * dt
    S[b, L.PX + 2] += vz * dt + 0.5 * az * dt * dt
    S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2] = vx + ax * dt, vy + ay * dt, vz + az * dt
    S[b, L.AX], S[b, L.AX + 1], S[b, L.AX + 2] = ax, ay, az
    wx, wy, wz = S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2]
    # J dw/dt = tau - w x J w (diagonal J in the body frame)
    alx = (tau_B[0] - (wy * jz * wz - wz * jy * wy)) / jx
    aly = (tau_B[1] - (wz * jx * wx - wx * jz * wz)) / jy
    alz = (tau_B[2] - (wx * jy * wy - wy * jx * wx)) / jz
    nwx, nwy, nwz = wx + alx * dt, wy + aly * dt, wz + alz * dt
    S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2] = nwx, nwy, nwz
    S[b, L.ALX], S[b, L.ALX + 1], S[b, L.ALX + 2] = alx, aly, alz
    dw, dx, dy, dz = from_rotvec(0.5 * (wx + nwx) * dt, 0.5 * (wy + nwy) * dt, 0.5 * (wz + nwz) * dt)
    q = mul(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], dw, dx, dy, dz)
    S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3] = normalize4(q[0], q[1], q[2], q[3])


@jit
def cobot_free_force(
    S: Arr, i: int, CP: Arr, ROT: Arr, G: Arr
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """External NED force (rotors, drag, gravity) and body torque on a single flying Cobot."""
    fx, fy, fz, tx, ty, tz = cobot_wrench_B(S, i, CP, ROT)
    q0, q1, q2, q3 = S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3]
    nx, ny, nz = rotate(q0, q1, q2, q3, fx, fy, fz)
    l = CP[i, L.CP_L]
    dx, dy, dz = drag_ned(S, i, CP[i, L.CP_CD], G[L.G_RHO], CP[i, L.CP_DRAG_H], 2.0 * l, CP[i, L.CP_W])
    m = CP[i, L.CP_MASS]
    return (nx + dx, ny + dy, nz + dz + m * G[L.G_GRAV]), (tx, ty, tz)


@jit
def rotor_power_W(
    n_rad_s: float,
    kt: float,
    ux: float,
    uy: float,
    uz: float,
    axx: float,
    axy: float,
    axz: float,
    rho: float,
    disc: float,
    eff: float,
) -> float:
    """Electrical power of one rotor (power.py) from its velocity u through the air and its axis."""
    f = kt * n_rad_s * n_rad_s
    if f <= 0.0:
        return 0.0
    v_ax = ux * axx + uy * axy + uz * axz
    ex, ey, ez = ux - v_ax * axx, uy - v_ax * axy, uz - v_ax * axz
    v_edge = math.sqrt(ex * ex + ey * ey + ez * ez)
    return _power_scalar(f, v_ax, v_edge, rho, disc, eff)


@jit
def cobot_power_W(S: Arr, i: int, CP: Arr, ROT: Arr, G: Arr) -> float:
    """Electrical power of a single Cobot's four rotors, each with its own velocity v_B + w x r."""
    q0, q1, q2, q3 = S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3]
    vx, vy, vz = rotate_inv(q0, q1, q2, q3, S[i, L.VX], S[i, L.VX + 1], S[i, L.VX + 2])
    wx, wy, wz = S[i, L.WX], S[i, L.WX + 1], S[i, L.WX + 2]
    total = 0.0
    for r in range(4):
        px, py, pz = ROT[i, r, L.R_POS], ROT[i, r, L.R_POS + 1], ROT[i, r, L.R_POS + 2]
        ux = vx + wy * pz - wz * py
        uy = vy + wz * px - wx * pz
        uz = vz + wx * py - wy * px
        total += rotor_power_W(
            S[i, L.N0 + r],
            CP[i, L.CP_KT],
            ux,
            uy,
            uz,
            ROT[i, r, L.R_AXIS],
            ROT[i, r, L.R_AXIS + 1],
            ROT[i, r, L.R_AXIS + 2],
            G[L.G_RHO],
            CP[i, L.CP_DISC],
            CP[i, L.CP_EFF],
        )
    return total
