"""The leading IMU's gyro bias, learnt while the docked pair is at rest (pure).

While DOCKED with the motors held at zero the pair does not turn, so the mean gyro reading is its
bias (plus noise that the mean averages out). ``RestBias`` keeps an exponential mean with time
constant ``tau_s`` over rest samples and offers it once ``min_rest_s`` of rest has been seen; a
mean larger than ``max_bias_rad_s`` on any axis is not a bias (the pair is moving: pushed, on a
slope) and is refused. The controller subtracts the bias from every reading, so the commanded
rate and the rolled distance (omega l dt) are not skewed by it.
"""

from __future__ import annotations

from dataclasses import dataclass

Vec3 = tuple[float, float, float]


@dataclass(slots=True)
class RestBias:
    tau_s: float = 0.5
    min_rest_s: float = 0.5
    max_bias_rad_s: float = 0.03
    _mean: Vec3 = (0.0, 0.0, 0.0)
    _rest_s: float = 0.0
    bias_P_rad_s: Vec3 = (0.0, 0.0, 0.0)  # the value in use
    refused: int = 0

    def rest_sample(self, omega_raw_P_rad_s: Vec3, dt_s: float) -> None:
        """One reading while the pair is known to be at rest."""
        if dt_s <= 0.0:
            return
        k = min(1.0, dt_s / self.tau_s) if self._rest_s > 0.0 else 1.0
        m = self._mean
        w = omega_raw_P_rad_s
        self._mean = (m[0] + k * (w[0] - m[0]), m[1] + k * (w[1] - m[1]), m[2] + k * (w[2] - m[2]))
        self._rest_s += dt_s
        if self._rest_s >= self.min_rest_s:
            if max(abs(x) for x in self._mean) <= self.max_bias_rad_s:
                self.bias_P_rad_s = self._mean
            else:
                self.refused += 1

    def interrupt(self) -> None:
        """The rest ended (rolling, undocking): the next rest starts a fresh mean."""
        self._rest_s = 0.0

    def correct(self, omega_raw_P_rad_s: Vec3) -> Vec3:
        b = self.bias_P_rad_s
        w = omega_raw_P_rad_s
        return (w[0] - b[0], w[1] - b[1], w[2] - b[2])
