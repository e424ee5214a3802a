"""Ground contact of a single Cobot: touchdown, rest, lift-off, and the dock-pose manoeuvre.

A Cobot touching its support (the terrain, or the base Cobot's docking face) comes to rest
kinematically: velocity and rates are set to zero and its attitude is aligned with the support's
normal, keeping its heading. While at rest its pose is held exactly (no sinking, no jitter: no
penalty spring is integrated) until the net external force points away from the support, when it
becomes a free body again. This is the standard "landed" model of flight simulators (PX4 SIH); it
ignores tipping over and sliding on steep slopes.

Body shape for contact (FRD, origin at the CoM): the flat docking face, a 2l x w rectangle at
z = +face (below the CoM), and the hemicylindrical shell of radius l about the axis through
(0, y, face) along y, on the -z side (over the rotors). A Cobot rests either on its face (upright)
or on its shell (dock pose, turned 180 deg about x, propellers towards the ground); its CoM is
then ``face`` or ``l - face`` above the support.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sitl_models.terrain import normal_from_gradient, terrain_eval

from . import layout as L  # noqa: N812
from .jit import jit
from .quat import from_rotvec, mul, normalize4, rest_attitude, rotate, rotate_inv

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]


@jit
def extent_below(
    q0: float,
    q1: float,
    q2: float,
    q3: float,
    nx: float,
    ny: float,
    nz: float,
    l: float,
    w: float,
    face: float,
) -> float:
    """How far the body reaches from its CoM along -n (towards the support), m."""
    dx, dy, dz = rotate_inv(q0, q1, q2, q3, -nx, -ny, -nz)
    corners = face * dz + l * abs(dx) + 0.5 * w * abs(dy)
    if dz < 0.0:
        shell = face * dz + l * math.sqrt(dx * dx + dz * dz) + 0.5 * w * abs(dy)
        return max(corners, shell)
    return corners


@jit
def terrain_plane(TP: Arr, north_m: float, east_m: float) -> tuple[float, float, float, float, float, float]:
    """Surface point below (north, east) in NED and the upward unit normal there."""
    h, gn, ge = terrain_eval(TP, north_m, east_m)
    nx, ny, nz = normal_from_gradient(gn, ge)
    return north_m, east_m, -h, nx, ny, nz


@jit
def come_to_rest(
    S: Arr,
    i: int,
    CP: Arr,
    G: Arr,
    CNT: IArr,
    gx: float,
    gy: float,
    gz: float,
    nx: float,
    ny: float,
    nz: float,
) -> None:
    """Touchdown on a support through point g with upward normal n: rest on face or shell.

    Counted (touchdowns, hard landings) only if the body was airborne: a body that left its support
    and is put back within a few steps (while the thrust passes the weight) has not flown."""
    if S[i, L.AIRBORNE] > 0.5:
        vx, vy, vz = S[i, L.VX], S[i, L.VX + 1], S[i, L.VX + 2]
        if math.sqrt(vx * vx + vy * vy + vz * vz) > G[L.G_HARD_LANDING]:
            CNT[L.CNT_HARD_LANDINGS] += 1
        CNT[L.CNT_TOUCHDOWNS] += 1
    q0, q1, q2, q3 = S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3]
    zx, zy, zz = rotate(q0, q1, q2, q3, 0.0, 0.0, 1.0)
    on_shell = zx * nx + zy * ny + zz * nz > 0.0  # body z points away from the support
    rest_hold(S, i, CP, gx, gy, gz, nx, ny, nz, on_shell)


@jit
def rest_hold(
    S: Arr, i: int, CP: Arr, gx: float, gy: float, gz: float, nx: float, ny: float, nz: float, on_shell: bool
) -> None:
    """Put Cobot ``i`` at rest on the support (upright on its face, or on its shell)."""
    q = rest_attitude(S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3], nx, ny, nz, on_shell)
    S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3] = q
    face = CP[i, L.CP_FACE]
    h = CP[i, L.CP_L] - face if on_shell else face
    S[i, L.PX], S[i, L.PX + 1], S[i, L.PX + 2] = gx + h * nx, gy + h * ny, gz + h * nz
    for k in range(3):
        S[i, L.VX + k] = 0.0
        S[i, L.WX + k] = 0.0
        S[i, L.AX + k] = 0.0
        S[i, L.ALX + k] = 0.0
    S[i, L.MODE] = L.MODE_LANDED
    S[i, L.DOCK_POSE] = 1.0 if on_shell else 0.0
    S[i, L.AIRBORNE] = 0.0


@jit
def terrain_touchdown(S: Arr, i: int, CP: Arr, G: Arr, TP: Arr, CNT: IArr, other_clearance_m: float) -> None:
    """After a free step: if Cobot ``i`` reaches the terrain, it comes to rest there.

    It rests where it touched: moved along the normal only (onto the tangent plane below its CoM),
    so that leaving and touching again in successive steps does not walk it down a slope.
    ``other_clearance_m``: its clearance above another support it could touch (the base's face),
    for the airborne flag (inf if none)."""
    px, py, pz = S[i, L.PX], S[i, L.PX + 1], S[i, L.PX + 2]
    gx, gy, gz, nx, ny, nz = terrain_plane(TP, px, py)
    s = (px - gx) * nx + (py - gy) * ny + (pz - gz) * nz
    reach = extent_below(
        S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3], nx, ny, nz,
        CP[i, L.CP_L], CP[i, L.CP_W], CP[i, L.CP_FACE],
    )  # fmt: skip
    if s <= reach:
        S[i, L.SUPPORT] = -1.0
        come_to_rest(S, i, CP, G, CNT, px - s * nx, py - s * ny, pz - s * nz, nx, ny, nz)
    elif min(s - reach, other_clearance_m) > G[L.G_AIRBORNE_M]:
        S[i, L.AIRBORNE] = 1.0


@jit
def lifts_off(f_ned: tuple[float, float, float], nx: float, ny: float, nz: float) -> bool:
    """A resting body leaves its support when the net external force points away from it."""
    return f_ned[0] * nx + f_ned[1] * ny + f_ned[2] * nz > 0.0


@jit
def flip_step(S: Arr, i: int, CP: Arr, G: Arr, TP: Arr, dt: float) -> None:
    """Kinematic dock-pose manoeuvre: 180 deg about body x over G_FLIP_TIME, smoothstep profile;
    the CoM moves along the ground's normal only (from ``face`` to ``l - face`` above it)."""
    T = G[L.G_FLIP_TIME]
    s = min(S[i, L.FLIP_S] + dt / T, 1.0)
    S[i, L.FLIP_S] = s
    direction = S[i, L.FLIP_DIR]
    # The support point: the CoM's foot on the tangent plane below it, so the turn moves the CoM
    # along the normal only (the point straight below, plus h n, walks it downhill every step).
    px, py, pz = S[i, L.PX], S[i, L.PX + 1], S[i, L.PX + 2]
    tx, ty, tz, nx, ny, nz = terrain_plane(TP, px, py)
    d = (px - tx) * nx + (py - ty) * ny + (pz - tz) * nz
    gx, gy, gz = px - d * nx, py - d * ny, pz - d * nz
    if s >= 1.0:
        rest_hold(S, i, CP, gx, gy, gz, nx, ny, nz, direction > 0.0)
        return
    smooth = s * s * (3.0 - 2.0 * s)
    rate = math.pi * 6.0 * s * (1.0 - s) / T * direction
    dq = from_rotvec(math.pi * smooth * direction, 0.0, 0.0)
    q = mul(S[i, L.FQ0], S[i, L.FQ0 + 1], S[i, L.FQ0 + 2], S[i, L.FQ0 + 3], dq[0], dq[1], dq[2], dq[3])
    S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3] = normalize4(q[0], q[1], q[2], q[3])
    face = CP[i, L.CP_FACE]
    h_feet, h_shell = face, CP[i, L.CP_L] - face
    frac = smooth if direction > 0.0 else 1.0 - smooth
    h = h_feet + (h_shell - h_feet) * frac
    S[i, L.PX], S[i, L.PX + 1], S[i, L.PX + 2] = gx + h * nx, gy + h * ny, gz + h * nz
    S[i, L.WX], S[i, L.WX + 1], S[i, L.WX + 2] = rate, 0.0, 0.0


@jit
def readout(S: Arr, CP: Arr, G: Arr, TP: Arr, i: int) -> tuple[float, float, float, float]:
    """Specific force (a - g) in Cobot ``i``'s body frame and its clearance above the terrain.

    Docked, the clearance is the pair cylinder's. One compiled call for ``World.cobot_state``.
    """
    q0, q1, q2, q3 = S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3]
    sx, sy, sz = rotate_inv(q0, q1, q2, q3, S[i, L.AX], S[i, L.AX + 1], S[i, L.AX + 2] - G[L.G_GRAV])
    docked = S[i, L.MODE] == L.MODE_DOCKED
    b = S.shape[0] - 1 if docked else i
    px, py, pz = S[b, L.PX], S[b, L.PX + 1], S[b, L.PX + 2]
    gx, gy, gz, nx, ny, nz = terrain_plane(TP, px, py)
    s = (px - gx) * nx + (py - gy) * ny + (pz - gz) * nz
    b0, b1, b2, b3 = S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3]
    if docked:
        _, dy, _ = rotate_inv(b0, b1, b2, b3, -nx, -ny, -nz)
        reach = G[L.G_PAIR_L] * math.sqrt(max(1.0 - dy * dy, 0.0)) + 0.5 * G[L.G_PAIR_W] * abs(dy)
    else:
        reach = extent_below(b0, b1, b2, b3, nx, ny, nz, CP[i, L.CP_L], CP[i, L.CP_W], CP[i, L.CP_FACE])
    return sx, sy, sz, max(s - reach, 0.0)
