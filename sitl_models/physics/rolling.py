"""The docked pair (frame P, the paper's B): rotors, free flight, and no-slip rolling about y_P.

Rolling (paper eqs. RollocopterDynamics, rolling): the cylinder of radius l touches the ground
plane (upward unit normal n) along a line parallel to its axis y_P; the reaction r acts at the
contact, -l n from the axis. Rolling without slipping about y_P (the paper's assumption) leaves
one degree of freedom, the rate w = w_y; with e = y_P x n the CoM moves at v = w l e. Eliminating
r from m dv/dt = F + r and J_y dw/dt = tau_y + ((-l n) x r) . y_P + tau_rolling gives

    (J_y + m l^2) dw/dt = tau_y + l F.e - sgn(w) C_rr (r.n) l,    r.n = -F.n

where F is every external force but r (thrust, drag, gravity) and tau_y the rotors' torque about
y_P. The rolling-resistance torque C_rr (r.n) l is the paper's eq. rolling, acting against the
motion. At rest (|w| below a small bound) the pair stays put while |tau_y + l F.e| <= C_rr (r.n) l
(static rolling resistance), and a rate that would change sign within a step stops at zero.
The heading (direction of y_P projected on the ground) is held: the cylinder cannot turn on the
spot without slipping. When r.n < 0 the pair leaves the ground and flies as a free rigid body.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sitl_models.terrain import ground_crr

from . import layout as L  # noqa: N812
from .contact import terrain_plane
from .jit import jit
from .quat import from_rotvec, mul, normalize4, rotate, rotate_inv
from .rigid_body import drag_ned, integrate_free, rotor_power_W

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]


@jit
def pair_wrench_P(
    S: Arr, CP: Arr, PROT: Arr, PMAP: IArr
) -> tuple[float, float, float, float, float, float, float]:
    """Force and torque of the eight rotors in P, and the top Cobot's thrust along +z_P."""
    fx = fy = fz = tx = ty = tz = 0.0
    top_fz = 0.0
    top = PMAP[0, 0]
    for k in range(8):
        c = PMAP[k, 0]
        n = S[c, L.N0 + PMAP[k, 1]]
        f = CP[c, L.CP_KT] * n * n
        fx += f * PROT[k, L.R_AXIS]
        fy += f * PROT[k, L.R_AXIS + 1]
        fz += f * PROT[k, L.R_AXIS + 2]
        tx += f * PROT[k, L.R_TAU]
        ty += f * PROT[k, L.R_TAU + 1]
        tz += f * PROT[k, L.R_TAU + 2]
        if c == top:
            top_fz += f * PROT[k, L.R_AXIS + 2]
    return fx, fy, fz, tx, ty, tz, top_fz


@jit
def pair_external_force(
    S: Arr, CP: Arr, PROT: Arr, PMAP: IArr, G: Arr
) -> tuple[tuple[float, float, float], tuple[float, float, float], float]:
    """NED force (rotors, drag, gravity), P torque, and the top's thrust along +z_P."""
    b = S.shape[0] - 1
    fx, fy, fz, tx, ty, tz, top_fz = pair_wrench_P(S, CP, PROT, PMAP)
    q0, q1, q2, q3 = S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3]
    nx, ny, nz = rotate(q0, q1, q2, q3, fx, fy, fz)
    l = G[L.G_PAIR_L]
    c = PMAP[0, 0]
    dx, dy, dz = drag_ned(S, b, CP[c, L.CP_CD], G[L.G_RHO], G[L.G_PAIR_H], 2.0 * l, G[L.G_PAIR_W])
    m = G[L.G_PAIR_MASS]
    return (nx + dx, ny + dy, nz + dz + m * G[L.G_GRAV]), (tx, ty, tz), top_fz


@jit
def pair_free_step(S: Arr, CP: Arr, PROT: Arr, PMAP: IArr, G: Arr, dt: float) -> float:
    """One free-flight step of the pair; returns the top's thrust along +z_P (for the split check)."""
    b = S.shape[0] - 1
    f, tau, top_fz = pair_external_force(S, CP, PROT, PMAP, G)
    integrate_free(S, b, G[L.G_PAIR_MASS], G[L.G_PJX], G[L.G_PJY], G[L.G_PJZ], f, tau, dt)
    return top_fz


@jit
def _ground_axes(
    S: Arr, b: int, nx: float, ny: float, nz: float
) -> tuple[float, float, float, float, float, float]:
    """y_P projected on the ground plane (unit), and e = y x n (direction of motion for w_y > 0)."""
    yx, yy, yz = rotate(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], 0.0, 1.0, 0.0)
    d = yx * nx + yy * ny + yz * nz
    yx, yy, yz = yx - d * nx, yy - d * ny, yz - d * nz
    inv = 1.0 / math.sqrt(yx * yx + yy * yy + yz * yz)
    yx, yy, yz = yx * inv, yy * inv, yz * inv
    return yx, yy, yz, yy * nz - yz * ny, yz * nx - yx * nz, yx * ny - yy * nx


@jit
def _align_axis(S: Arr, b: int, gx: float, gy: float, gz: float) -> None:
    """Rotate the attitude (in NED) by the smallest rotation that takes y_P onto the unit g."""
    yx, yy, yz = rotate(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], 0.0, 1.0, 0.0)
    cx, cy, cz = yy * gz - yz * gy, yz * gx - yx * gz, yx * gy - yy * gx
    s = math.sqrt(cx * cx + cy * cy + cz * cz)
    if s < 1e-12:
        return
    angle = math.atan2(s, yx * gx + yy * gy + yz * gz)
    k = angle / s
    r = from_rotvec(cx * k, cy * k, cz * k)
    q = mul(r[0], r[1], r[2], r[3], S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3])
    S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3] = normalize4(q[0], q[1], q[2], q[3])


@jit
def start_rolling(S: Arr, G: Arr, TP: Arr) -> None:
    """Put the pair on the ground below its axis, rolling at the rate its velocity allows."""
    b = S.shape[0] - 1
    l = G[L.G_PAIR_L]
    gx, gy, gz, nx, ny, nz = terrain_plane(TP, S[b, L.PX], S[b, L.PX + 1])
    yx, yy, yz, ex, ey, ez = _ground_axes(S, b, nx, ny, nz)
    _align_axis(S, b, yx, yy, yz)
    w = (S[b, L.VX] * ex + S[b, L.VX + 1] * ey + S[b, L.VX + 2] * ez) / l
    S[b, L.PX], S[b, L.PX + 1], S[b, L.PX + 2] = gx + l * nx, gy + l * ny, gz + l * nz
    S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2] = w * l * ex, w * l * ey, w * l * ez
    S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2] = 0.0, w, 0.0
    for k in range(3):
        S[b, L.AX + k] = 0.0
        S[b, L.ALX + k] = 0.0
    S[b, L.MODE] = L.PAIR_ROLLING


@jit
def pair_touchdown(S: Arr, G: Arr, TP: Arr) -> None:
    """After a free step: if the cylinder reaches the terrain it rolls from there."""
    b = S.shape[0] - 1
    px, py, pz = S[b, L.PX], S[b, L.PX + 1], S[b, L.PX + 2]
    gx, gy, gz, nx, ny, nz = terrain_plane(TP, px, py)
    s = (px - gx) * nx + (py - gy) * ny + (pz - gz) * nz
    _, dy, _ = rotate_inv(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], -nx, -ny, -nz)
    reach = G[L.G_PAIR_L] * math.sqrt(max(1.0 - dy * dy, 0.0)) + 0.5 * G[L.G_PAIR_W] * abs(dy)
    if s <= reach:
        start_rolling(S, G, TP)


@jit
def rolling_step(S: Arr, CP: Arr, PROT: Arr, PMAP: IArr, G: Arr, TP: Arr, dt: float) -> float:
    """One step of the no-slip rolling pair (module doc); leaves the ground when r.n < 0.

    Returns the top Cobot's thrust along +z_P (for the split check)."""
    b = S.shape[0] - 1
    l = G[L.G_PAIR_L]
    m = G[L.G_PAIR_MASS]
    _, _, _, nx, ny, nz = terrain_plane(TP, S[b, L.PX], S[b, L.PX + 1])
    f, tau, top_fz = pair_external_force(S, CP, PROT, PMAP, G)
    normal_load = -(f[0] * nx + f[1] * ny + f[2] * nz)  # r.n
    if normal_load < 0.0:
        S[b, L.MODE] = L.PAIR_FREE
        return pair_free_step(S, CP, PROT, PMAP, G, dt)
    yx, yy, yz, ex, ey, ez = _ground_axes(S, b, nx, ny, nz)
    # torque about the ground-projected axis (tau is in P; y_P is within a step of the projection)
    tx, ty, tz = rotate(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], tau[0], tau[1], tau[2])
    drive = tx * yx + ty * yy + tz * yz + l * (f[0] * ex + f[1] * ey + f[2] * ez)
    resist = ground_crr(TP, S[b, L.PX], S[b, L.PX + 1], G[L.G_CRR]) * normal_load * l  # local C_rr
    inertia = G[L.G_PJY] + m * l * l
    w = S[b, L.WX + 1]
    if abs(w) < G[L.G_STICK_RAD_S] and abs(drive) <= resist:
        w_new = 0.0
    else:
        sgn = (1.0 if w > 0.0 else -1.0) if w != 0.0 else (1.0 if drive > 0.0 else -1.0)
        w_new = w + (drive - sgn * resist) / inertia * dt
        if w_new * sgn < 0.0:  # resistance cannot reverse the motion: stop at zero
            w_new = 0.0
    if w == 0.0 and w_new == 0.0:  # at rest: hold the pose exactly (no re-projection jitter)
        for k in range(3):
            S[b, L.AX + k] = 0.0
            S[b, L.ALX + k] = 0.0
        return top_fz
    alpha = (w_new - w) / dt
    dq = from_rotvec(0.0, 0.5 * (w + w_new) * dt, 0.0)
    q = mul(S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3], dq[0], dq[1], dq[2], dq[3])
    S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3] = normalize4(q[0], q[1], q[2], q[3])
    vmean = 0.5 * (w + w_new) * l
    px = S[b, L.PX] + vmean * ex * dt
    py = S[b, L.PX + 1] + vmean * ey * dt
    gx, gy, gz, nx2, ny2, nz2 = terrain_plane(TP, px - l * nx, py - l * ny)
    S[b, L.PX], S[b, L.PX + 1], S[b, L.PX + 2] = gx + l * nx2, gy + l * ny2, gz + l * nz2
    yx, yy, yz, ex, ey, ez = _ground_axes(S, b, nx2, ny2, nz2)
    _align_axis(S, b, yx, yy, yz)
    S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2] = w_new * l * ex, w_new * l * ey, w_new * l * ez
    S[b, L.AX], S[b, L.AX + 1], S[b, L.AX + 2] = alpha * l * ex, alpha * l * ey, alpha * l * ez
    S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2] = 0.0, w_new, 0.0
    S[b, L.ALX], S[b, L.ALX + 1], S[b, L.ALX + 2] = 0.0, alpha, 0.0
    return top_fz


@jit
def pair_power(S: Arr, CP: Arr, PROT: Arr, PMAP: IArr, G: Arr) -> None:
    """Electrical power of the eight rotors into their own Cobot's POWER (rotor velocity v + w x r)."""
    b = S.shape[0] - 1
    q0, q1, q2, q3 = S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3]
    vx, vy, vz = rotate_inv(q0, q1, q2, q3, S[b, L.VX], S[b, L.VX + 1], S[b, L.VX + 2])
    wx, wy, wz = S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2]
    S[PMAP[0, 0], L.POWER] = 0.0
    S[PMAP[4, 0], L.POWER] = 0.0
    for k in range(8):
        c = PMAP[k, 0]
        px, py, pz = PROT[k, L.R_POS], PROT[k, L.R_POS + 1], PROT[k, L.R_POS + 2]
        ux = vx + wy * pz - wz * py
        uy = vy + wz * px - wx * pz
        uz = vz + wx * py - wy * px
        S[c, L.POWER] += rotor_power_W(
            S[c, L.N0 + PMAP[k, 1]], CP[c, L.CP_KT], ux, uy, uz,
            PROT[k, L.R_AXIS], PROT[k, L.R_AXIS + 1], PROT[k, L.R_AXIS + 2],
            G[L.G_RHO], CP[c, L.CP_DISC], CP[c, L.CP_EFF],
        )  # fmt: skip
