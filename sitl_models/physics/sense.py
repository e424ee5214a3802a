"""What each Cobot's flight controller senses after a step, for many Cobots in one compiled call.

``sense`` is ``World.imu`` + ``World.estimate`` + the contact and battery flags of
``World.cobot_state`` (sensors.py holds the noise model; the same seeded streams, three numbers per
call each, so the samples are those the Python read-outs would draw), written into the first
``NSENSE`` columns of one output row per Cobot. The flight core's row starts with the same columns
(``vehicle.fc.layout``), so the vehicles read their sensors without a Python object per tick.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .jit import jit
from .quat import rotate_inv

Arr = NDArray[np.float64]
IArr = NDArray[np.int64]

# --- columns of an output row ---------------------------------------------------------------------
SENSE_T = 0  # vehicle time, s
SENSE_P = 1  # estimated position NED (3)
SENSE_V = 4  # estimated velocity NED (3)
SENSE_Q = 7  # estimated attitude q_ned_frd (4)
SENSE_GYRO = 11  # IMU gyro FRD (3)
SENSE_ACC = 14  # IMU specific force FRD (3)
SENSE_ON_GROUND = 17
SENSE_DOCKED = 18
SENSE_DOCK_POSE = 19
SENSE_BATTERY = 20  # remaining fraction
NSENSE = 21

# --- noise streams per Cobot (sensors.CobotSensors), and their standard deviations ---------------
STREAM_GYRO = 0
STREAM_ACCEL = 1
STREAM_POS = 2
STREAM_VEL = 3
STREAM_ATT = 4
NSTREAM = 5


@jit
def perturb(
    qw: float, qx: float, qy: float, qz: float, rx: float, ry: float, rz: float
) -> tuple[float, float, float, float]:
    """sensors._perturb: q times the small body rotation exp(r), normalised with w >= 0."""
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    k = math.sin(0.5 * angle) / angle if angle > 1e-12 else 0.5
    bw, bx, by, bz = math.cos(0.5 * angle), rx * k, ry * k, rz * k
    w = qw * bw - qx * bx - qy * by - qz * bz
    x = qw * bx + qx * bw + qy * bz - qz * by
    y = qw * by - qx * bz + qy * bw + qz * bx
    z = qw * bz + qx * by - qy * bx + qz * bw
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        norm = -norm
    return w / norm, x / norm, y / norm, z / norm


@jit
def sense(
    S: Arr,
    G: Arr,
    NZ: Arr,
    NPOS: IArr,
    SD: Arr,
    BIAS: Arr,
    idx: IArr,
    out: Arr,
    t_s: float,
    capacity_J: float,
) -> None:
    """Fill ``out[j, :NSENSE]`` for Cobot ``idx[j]``; draws three numbers from each of its streams.

    NZ[i, stream, k]: the streams' current blocks (the caller refills exhausted blocks first),
    NPOS[i, stream] their read positions; SD[stream] the standard deviations, BIAS[i] the gyro (3)
    and accelerometer (3) turn-on biases."""
    pair_rolling = S[S.shape[0] - 1, L.MODE] == L.PAIR_ROLLING
    for j in range(idx.shape[0]):
        i = idx[j]
        r = out[j]
        n = [0.0] * (3 * NSTREAM)
        for s in range(NSTREAM):
            p = NPOS[i, s]
            for c in range(3):
                n[3 * s + c] = NZ[i, s, p + c]
            NPOS[i, s] = p + 3
        q0, q1, q2, q3 = S[i, L.QW], S[i, L.QW + 1], S[i, L.QW + 2], S[i, L.QW + 3]
        fx, fy, fz = rotate_inv(q0, q1, q2, q3, S[i, L.AX], S[i, L.AX + 1], S[i, L.AX + 2] - G[L.G_GRAV])
        f = (fx, fy, fz)
        r[SENSE_T] = t_s
        for c in range(3):
            r[SENSE_GYRO + c] = S[i, L.WX + c] + BIAS[i, c] + SD[STREAM_GYRO] * n[3 * STREAM_GYRO + c]
            r[SENSE_ACC + c] = f[c] + BIAS[i, 3 + c] + SD[STREAM_ACCEL] * n[3 * STREAM_ACCEL + c]
            r[SENSE_P + c] = S[i, L.PX + c] + SD[STREAM_POS] * n[3 * STREAM_POS + c]
            r[SENSE_V + c] = S[i, L.VX + c] + SD[STREAM_VEL] * n[3 * STREAM_VEL + c]
        a = SD[STREAM_ATT]
        a0, a1, a2 = 3 * STREAM_ATT, 3 * STREAM_ATT + 1, 3 * STREAM_ATT + 2
        r[SENSE_Q], r[SENSE_Q + 1], r[SENSE_Q + 2], r[SENSE_Q + 3] = perturb(
            q0, q1, q2, q3, a * n[a0], a * n[a1], a * n[a2]
        )
        mode = S[i, L.MODE]
        docked = mode == L.MODE_DOCKED
        on_ground = mode in (L.MODE_LANDED, L.MODE_FLIPPING) or (docked and pair_rolling)
        r[SENSE_ON_GROUND] = 1.0 if on_ground else 0.0
        r[SENSE_DOCKED] = 1.0 if docked else 0.0
        r[SENSE_DOCK_POSE] = 1.0 if (S[i, L.DOCK_POSE] > 0.5 and mode != L.MODE_FLIPPING) else 0.0
        r[SENSE_BATTERY] = max(capacity_J - S[i, L.ENERGY], 0.0) / capacity_J
