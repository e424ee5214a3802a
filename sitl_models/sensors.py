"""Seeded sensor models: the IMU of each Cobot and the position/velocity/attitude estimate.

IMU (FRD, at the Cobot's CoM): gyro = w_B + b_g + n_g, accel = (a - g)_B + b_a + n_a, with a
constant turn-on bias b drawn once per Cobot and white noise n per sample (Gaussian, standard
deviations in ``SensorNoise``). Estimate: truth plus white noise on position and velocity and a
small random rotation on the attitude (what PX4's EKF delivers, without its dynamics).

Each (seed, Cobot, stream) has its own generator (``numpy.random.default_rng([seed, i, stream])``),
so the same seed and the same calls give identical samples, and reading the estimate does not
change the IMU's samples. Noise never feeds back into the physics: the truth is seed-independent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .world_api import Estimate, ImuSample, Quat, Vec3

BLOCK = _BLOCK = 3 * 2048  # numbers per drawn block (a multiple of 3: every read takes three)


@dataclass(frozen=True, slots=True)
class SensorNoise:
    """Standard deviations (1 sigma). Defaults: a Pixhawk-class IMU at 1 kHz, a GNSS/VIO-aided EKF."""

    gyro_noise_rad_s: float = 0.003
    gyro_bias_rad_s: float = 0.002
    accel_noise_m_s2: float = 0.03
    accel_bias_m_s2: float = 0.02
    position_noise_m: float = 0.01
    velocity_noise_m_s: float = 0.005
    attitude_noise_rad: float = 0.001

    def __post_init__(self) -> None:
        for name in self.__slots__:
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"SensorNoise.{name} must be finite and >= 0, got {value}")


def _perturb(q: Quat, rx: float, ry: float, rz: float) -> Quat:
    """q times the small body rotation exp(r), normalised with w >= 0 (plain Python: hot path)."""
    angle = math.sqrt(rx * rx + ry * ry + rz * rz)
    k = math.sin(0.5 * angle) / angle if angle > 1e-12 else 0.5
    bw, bx, by, bz = math.cos(0.5 * angle), rx * k, ry * k, rz * k
    aw, ax, ay, az = q
    w = aw * bw - ax * bx - ay * by - az * bz
    x = aw * bx + ax * bw + ay * bz - az * by
    y = aw * by - ax * bz + ay * bw + az * bx
    z = aw * bz + ax * by - ay * bx + az * bw
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        norm = -norm
    return w / norm, x / norm, y / norm, z / norm


class _Stream:
    """Standard normal numbers drawn in blocks from one seeded generator.

    The block and the read position live in arrays the world hands in (``buf``: one row of
    ``NZ[i, stream]``, ``pos``: a one-element view of ``NPOS``), so that the compiled
    ``physics.sense.sense`` draws from the same stream, in the same order."""

    def __init__(
        self, seed: int, index: int, stream: int, buf: NDArray[np.float64], pos: NDArray[np.int64]
    ) -> None:
        self._rng = np.random.default_rng([seed, index, stream])
        self._buf = buf
        self._pos = pos
        self.refill()

    def refill(self) -> None:
        self._buf[:] = self._rng.standard_normal(_BLOCK)
        self._pos[0] = 0

    def left(self) -> int:
        """Draws of three left in the block."""
        return (_BLOCK - int(self._pos[0])) // 3

    def three(self) -> tuple[float, float, float]:
        p = int(self._pos[0])
        if p + 3 > _BLOCK:
            self.refill()
            p = 0
        self._pos[0] = p + 3
        b = self._buf
        return float(b[p]), float(b[p + 1]), float(b[p + 2])


class CobotSensors:
    """The IMU and estimate of one Cobot. ``noise_blocks`` (5 x BLOCK) and ``positions`` (5) hold its
    streams' numbers and read positions (own arrays unless the world shares them with
    ``physics.sense``)."""

    def __init__(
        self,
        noise: SensorNoise,
        seed: int,
        index: int,
        noise_blocks: NDArray[np.float64] | None = None,
        positions: NDArray[np.int64] | None = None,
    ) -> None:
        self.noise = noise
        bias = np.random.default_rng([seed, index, 0]).standard_normal(6)
        self.gyro_bias_B_rad_s: Vec3 = (
            float(bias[0]) * noise.gyro_bias_rad_s,
            float(bias[1]) * noise.gyro_bias_rad_s,
            float(bias[2]) * noise.gyro_bias_rad_s,
        )
        self.accel_bias_B_m_s2: Vec3 = (
            float(bias[3]) * noise.accel_bias_m_s2,
            float(bias[4]) * noise.accel_bias_m_s2,
            float(bias[5]) * noise.accel_bias_m_s2,
        )
        blocks = np.empty((5, _BLOCK)) if noise_blocks is None else noise_blocks
        pos = np.zeros(5, dtype=np.int64) if positions is None else positions
        self.streams = [_Stream(seed, index, k + 1, blocks[k], pos[k : k + 1]) for k in range(5)]
        self._gyro, self._accel, self._pos, self._vel, self._att = self.streams

    def triples_left(self) -> int:
        """Reads left before a stream needs a new block (``World.sense`` refills at 0)."""
        return min(s.left() for s in self.streams)

    def refill_exhausted(self) -> None:
        for s in self.streams:
            if s.left() == 0:
                s.refill()

    def imu(self, t_s: float, omega_B_rad_s: Vec3, specific_force_B_m_s2: Vec3) -> ImuSample:
        n = self.noise
        g, a = self._gyro.three(), self._accel.three()
        bg, ba = self.gyro_bias_B_rad_s, self.accel_bias_B_m_s2
        return ImuSample(
            t_s=t_s,
            gyro_B_rad_s=(
                omega_B_rad_s[0] + bg[0] + n.gyro_noise_rad_s * g[0],
                omega_B_rad_s[1] + bg[1] + n.gyro_noise_rad_s * g[1],
                omega_B_rad_s[2] + bg[2] + n.gyro_noise_rad_s * g[2],
            ),
            accel_B_m_s2=(
                specific_force_B_m_s2[0] + ba[0] + n.accel_noise_m_s2 * a[0],
                specific_force_B_m_s2[1] + ba[1] + n.accel_noise_m_s2 * a[1],
                specific_force_B_m_s2[2] + ba[2] + n.accel_noise_m_s2 * a[2],
            ),
        )

    def estimate(self, t_s: float, p_ned_m: Vec3, v_ned_m_s: Vec3, q_ned_frd: Quat) -> Estimate:
        n = self.noise
        dp, dv, da = self._pos.three(), self._vel.three(), self._att.three()
        s = n.attitude_noise_rad
        qn = _perturb(q_ned_frd, s * da[0], s * da[1], s * da[2])
        return Estimate(
            t_s=t_s,
            p_ned_m=(
                p_ned_m[0] + n.position_noise_m * dp[0],
                p_ned_m[1] + n.position_noise_m * dp[1],
                p_ned_m[2] + n.position_noise_m * dp[2],
            ),
            v_ned_m_s=(
                v_ned_m_s[0] + n.velocity_noise_m_s * dv[0],
                v_ned_m_s[1] + n.velocity_noise_m_s * dv[1],
                v_ned_m_s[2] + n.velocity_noise_m_s * dv[2],
            ),
            q_ned_frd=qn,
        )
