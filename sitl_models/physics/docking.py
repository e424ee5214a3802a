"""Docking interface: PEM force model, funnel tolerance, latching into the pair, splitting.

The top Cobot (PX4 spin) flies onto the base Cobot lying in dock pose (on its shell, docking
face up, frame P = the base's FRD, z_P up). Geometry in P, origin on the cylinder axis = the
centre of the base's docking face: the base's CoM is at (0, 0, -face), the docked top's at
(0, 0, +face), turned 180 deg about x_P (x_top = x_P, y_top = -y_P, z_top = -z_P).

PEMs (paper, "Docking mechanism"): unpowered ("engaged") they hold, powered ("released") they
give ~0 N. The interface holds ``count x holding_force_each_N`` (12 x 15 N) when the PEMs of BOTH
Cobots are engaged and the faces are within ``capture_distance_m``; powering either side's PEMs
(``set_pem(i, False)`` on either Cobot) releases it. Within capture distance and funnel
tolerance the engaged PEMs pull the top onto the base with that force. On contact the funnels
centre the top when it is within ``funnel_tolerance_m`` laterally and ``funnel_yaw_tolerance_deg``
in yaw (and the same angle in tilt): the pair latches and becomes one rigid body. Outside
tolerance, or with PEMs released, the top just rests on the base's face.

Undocking: the interface opens when the force pulling the top away from the base along z_P
(its rotors' thrust, its weight, less what it needs to follow the pair's acceleration) exceeds
the PEM holding force, i.e. when the PEMs are released and the top's thrust lifts it off.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .contact import extent_below, lifts_off, rest_hold, terrain_plane
from .jit import jit
from .quat import mul, normalize4, rotate, rotate_inv

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]


@jit
def pems_engaged(S: Arr, G: Arr) -> bool:
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    return bool(S[top, L.PEM_ENGAGED] > 0.5 and S[base, L.PEM_ENGAGED] > 0.5)


@jit
def base_ready(S: Arr, G: Arr) -> bool:
    """The base Cobot lies still in dock pose, so it can be docked onto."""
    base = int(G[L.G_BASE])
    return bool(S[base, L.MODE] == L.MODE_LANDED and S[base, L.DOCK_POSE] > 0.5)


@jit
def top_relative(S: Arr, CP: Arr, G: Arr) -> tuple[float, float, float, float, float]:
    """Top CoM relative to the base's face centre in P (x, y, z), its yaw and tilt errors (rad)."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    b0, b1, b2, b3 = S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3]
    face = CP[base, L.CP_FACE]
    ox, oy, oz = rotate(b0, b1, b2, b3, 0.0, 0.0, face)
    dx = S[top, L.PX] - S[base, L.PX] - ox
    dy = S[top, L.PX + 1] - S[base, L.PX + 1] - oy
    dz = S[top, L.PX + 2] - S[base, L.PX + 2] - oz
    rx, ry, rz = rotate_inv(b0, b1, b2, b3, dx, dy, dz)
    t0, t1, t2, t3 = S[top, L.QW], S[top, L.QW + 1], S[top, L.QW + 2], S[top, L.QW + 3]
    xn = rotate(t0, t1, t2, t3, 1.0, 0.0, 0.0)
    zn = rotate(t0, t1, t2, t3, 0.0, 0.0, 1.0)
    xp = rotate_inv(b0, b1, b2, b3, xn[0], xn[1], xn[2])
    zp = rotate_inv(b0, b1, b2, b3, zn[0], zn[1], zn[2])
    yaw_err = math.atan2(xp[1], xp[0])
    tilt_err = math.acos(min(1.0, max(-1.0, -zp[2])))
    return rx, ry, rz, yaw_err, tilt_err


@jit
def top_gap_and_alignment(S: Arr, CP: Arr, G: Arr) -> tuple[bool, float, bool]:
    """(over the base's face, gap between the faces along z_P in m, within funnel tolerance)."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    rx, ry, rz, yaw_err, tilt_err = top_relative(S, CP, G)
    over = abs(rx) <= CP[base, L.CP_L] and abs(ry) <= 0.5 * CP[base, L.CP_W]
    b0, b1, b2, b3 = S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3]
    nx, ny, nz = rotate(b0, b1, b2, b3, 0.0, 0.0, 1.0)  # z_P in NED: up, away from the base
    reach = extent_below(
        S[top, L.QW], S[top, L.QW + 1], S[top, L.QW + 2], S[top, L.QW + 3], nx, ny, nz,
        CP[top, L.CP_L], CP[top, L.CP_W], CP[top, L.CP_FACE],
    )  # fmt: skip
    tol = G[L.G_FUNNEL_M]
    aligned = abs(rx) <= tol and abs(ry) <= tol and abs(yaw_err) <= G[L.G_FUNNEL_RAD]
    aligned = aligned and tilt_err <= G[L.G_FUNNEL_RAD]
    return over, rz - reach, aligned


@jit
def pem_pull_ned(S: Arr, CP: Arr, G: Arr) -> tuple[float, float, float]:
    """PEM force on a free top Cobot: the holding force towards the base within capture distance."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    S[top, L.PEM_FORCE] = 0.0
    if not (base_ready(S, G) and pems_engaged(S, G)):
        return 0.0, 0.0, 0.0
    over, gap, aligned = top_gap_and_alignment(S, CP, G)
    if not (over and aligned and gap <= G[L.G_CAPTURE]):
        return 0.0, 0.0, 0.0
    f = G[L.G_PEM_FORCE]
    S[top, L.PEM_FORCE] = f
    nx, ny, nz = rotate(S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3], 0.0, 0.0, 1.0)
    return -f * nx, -f * ny, -f * nz


@jit
def latch(S: Arr, CP: Arr, G: Arr, CNT: IArr) -> None:
    """The funnels centre the top on the base and the PEMs hold: one rigid pair, at rest."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    b = S.shape[0] - 1
    face = CP[base, L.CP_FACE]
    q0, q1, q2, q3 = S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3]
    ox, oy, oz = rotate(q0, q1, q2, q3, 0.0, 0.0, face)
    S[b, L.PX], S[b, L.PX + 1], S[b, L.PX + 2] = (
        S[base, L.PX] + ox,
        S[base, L.PX + 1] + oy,
        S[base, L.PX + 2] + oz,
    )
    S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3] = q0, q1, q2, q3
    for k in range(3):
        S[b, L.VX + k] = 0.0
        S[b, L.WX + k] = 0.0
        S[b, L.AX + k] = 0.0
        S[b, L.ALX + k] = 0.0
    S[b, L.MODE] = L.PAIR_ROLLING
    S[top, L.MODE] = L.MODE_DOCKED
    S[base, L.MODE] = L.MODE_DOCKED
    S[top, L.SUPPORT] = -1.0
    S[top, L.DOCK_POSE] = 0.0
    S[top, L.AIRBORNE] = 0.0
    S[base, L.AIRBORNE] = 0.0
    CNT[L.CNT_LATCHES] += 1
    sync_docked(S, CP, G)


@jit
def sync_docked(S: Arr, CP: Arr, G: Arr) -> None:
    """Write each docked Cobot's own pose, velocity, rates and accelerations from the pair row."""
    b = S.shape[0] - 1
    q0, q1, q2, q3 = S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3]
    wx, wy, wz = S[b, L.WX], S[b, L.WX + 1], S[b, L.WX + 2]
    ax, ay, az = S[b, L.ALX], S[b, L.ALX + 1], S[b, L.ALX + 2]
    for c, sign in ((int(G[L.G_TOP]), 1.0), (int(G[L.G_BASE]), -1.0)):
        rz = sign * CP[c, L.CP_FACE]  # CoM offset (0, 0, rz) in P
        # v = w x r, a = alpha x r + w x (w x r), r = (0, 0, rz)
        vx, vy = wy * rz, -wx * rz
        wxr = (wy * rz, -wx * rz, 0.0)
        cx = ay * rz + (wy * wxr[2] - wz * wxr[1])
        cy = -ax * rz + (wz * wxr[0] - wx * wxr[2])
        cz = wx * wxr[1] - wy * wxr[0]
        o = rotate(q0, q1, q2, q3, 0.0, 0.0, rz)
        v = rotate(q0, q1, q2, q3, vx, vy, 0.0)
        a = rotate(q0, q1, q2, q3, cx, cy, cz)
        for k in range(3):
            S[c, L.PX + k] = S[b, L.PX + k] + o[k]
            S[c, L.VX + k] = S[b, L.VX + k] + v[k]
            S[c, L.AX + k] = S[b, L.AX + k] + a[k]
        if sign > 0.0:  # the top is turned 180 deg about x_P
            q = mul(q0, q1, q2, q3, 0.0, 1.0, 0.0, 0.0)
            S[c, L.QW], S[c, L.QW + 1], S[c, L.QW + 2], S[c, L.QW + 3] = normalize4(q[0], q[1], q[2], q[3])
            S[c, L.WX], S[c, L.WX + 1], S[c, L.WX + 2] = wx, -wy, -wz
            S[c, L.ALX], S[c, L.ALX + 1], S[c, L.ALX + 2] = ax, -ay, -az
        else:
            S[c, L.QW], S[c, L.QW + 1], S[c, L.QW + 2], S[c, L.QW + 3] = q0, q1, q2, q3
            S[c, L.WX], S[c, L.WX + 1], S[c, L.WX + 2] = wx, wy, wz
            S[c, L.ALX], S[c, L.ALX + 1], S[c, L.ALX + 2] = ax, ay, az
        S[c, L.PEM_FORCE] = G[L.G_PEM_FORCE] if pems_engaged(S, G) else 0.0


@jit
def maybe_split(S: Arr, CP: Arr, G: Arr, TP: Arr, CNT: IArr, top_thrust_zP_N: float) -> bool:
    """Open the interface when the top pulls away harder than the PEMs hold (module doc)."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    b = S.shape[0] - 1
    hold = G[L.G_PEM_FORCE] if pems_engaged(S, G) else 0.0
    q0, q1, q2, q3 = S[b, L.QW], S[b, L.QW + 1], S[b, L.QW + 2], S[b, L.QW + 3]
    zx, zy, zz = rotate(q0, q1, q2, q3, 0.0, 0.0, 1.0)
    m = CP[top, L.CP_MASS]
    g = G[L.G_GRAV]
    a_z = S[b, L.AX] * zx + S[b, L.AX + 1] * zy + S[b, L.AX + 2] * zz
    pull = top_thrust_zP_N + m * g * zz - m * a_z
    if pull <= hold:
        return False
    was_rolling = S[b, L.MODE] == L.PAIR_ROLLING
    S[b, L.MODE] = L.PAIR_INACTIVE
    S[top, L.MODE] = L.MODE_FREE
    S[top, L.SUPPORT] = -1.0
    S[top, L.PEM_FORCE] = 0.0
    S[base, L.PEM_FORCE] = 0.0
    if was_rolling:
        gx, gy, gz, nx, ny, nz = terrain_plane(TP, S[base, L.PX], S[base, L.PX + 1])
        rest_hold(S, base, CP, gx, gy, gz, nx, ny, nz, True)
        S[base, L.SUPPORT] = -1.0
    else:
        S[base, L.MODE] = L.MODE_FREE
    CNT[L.CNT_SPLITS] += 1
    return True


@jit
def top_contact(S: Arr, CP: Arr, G: Arr, CNT: IArr) -> float:
    """After a free step of the top: touching the base's face either latches or rests on it.

    Returns the top's clearance above the base's face (inf when it is not over it), for the
    airborne flag; a rejected latch is counted only if the top was airborne (not for a top that
    left the face and touched it again while its thrust passes its weight)."""
    if not base_ready(S, G):
        return math.inf
    over, gap, aligned = top_gap_and_alignment(S, CP, G)
    if not over:
        return math.inf
    if gap > 0.0:
        return gap
    if aligned and pems_engaged(S, G):
        latch(S, CP, G, CNT)
        return 0.0
    top = int(G[L.G_TOP])
    if S[top, L.AIRBORNE] > 0.5:
        CNT[L.CNT_REJECTED_LATCH] += 1
    rest_on_base(S, CP, G)
    return 0.0


@jit
def rest_on_base(S: Arr, CP: Arr, G: Arr) -> None:
    """The top rests upright on the base's face where it touched it (no latch)."""
    top, base = int(G[L.G_TOP]), int(G[L.G_BASE])
    rx, ry, _, _, _ = top_relative(S, CP, G)
    q0, q1, q2, q3 = S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3]
    nx, ny, nz = rotate(q0, q1, q2, q3, 0.0, 0.0, 1.0)
    gx, gy, gz = rotate(q0, q1, q2, q3, rx, ry, CP[base, L.CP_FACE])
    rest_hold(
        S, top, CP, S[base, L.PX] + gx, S[base, L.PX + 1] + gy, S[base, L.PX + 2] + gz, nx, ny, nz, False
    )
    S[top, L.SUPPORT] = float(base)


@jit
def top_on_base_step(S: Arr, CP: Arr, G: Arr, CNT: IArr, f_ned: tuple[float, float, float]) -> bool:
    """A top resting on the base: latch if aligned with PEMs engaged; True if it lifts off."""
    base = int(G[L.G_BASE])
    _, _, aligned = top_gap_and_alignment(S, CP, G)
    if aligned and pems_engaged(S, G) and base_ready(S, G):
        latch(S, CP, G, CNT)
        return False
    nx, ny, nz = rotate(S[base, L.QW], S[base, L.QW + 1], S[base, L.QW + 2], S[base, L.QW + 3], 0.0, 0.0, 1.0)
    return lifts_off(f_ned, nx, ny, nz)
