"""What the rolling controller is asked to do, and how far the pair has rolled (pure).

Two ways to command a roll (both from the GCS):

* SHAPESHIFTER_ROLL_SETPOINT, a body rate in P streamed at >= 2 Hz; the last one holds for
  ``setpoint_timeout_s`` (1 s), then the roll stops (``timed_out`` if it was moving: the
  companion then waits for the operator to ask again).
* MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE (distance d, rate r): roll at omega_y = sign(d) r until the
  distance rolled since the command reaches |d|, then stop.

The rate handed to the PI is the requested one slew-limited to ``accel_rad_s2`` (a ramp), and the
ramp's acceleration ``alpha_cmd_y_rad_s2`` feeds a torque feedforward (``roll_control``): the
error stays small, so the integral does not wind up on a start or a stop and the pair neither
overshoots its rate nor rolls back after stopping. A distance roll starts braking when the
remaining distance is the ramp's stopping distance, w^2 l / (2 a), plus ``brake_lead_s`` of
travel for the PI's lag, so the pair comes to rest on the goal.

Distance and angle are integrated from the measured rate about y_P (no slip: ds = omega_y l dt;
positive omega_y rolls toward +x_P). "Stop" ramps the rate to zero; the roll is over once
|omega| < ``rest_rate_rad_s`` for ``rest_time_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class RollLimits:
    max_rate_rad_s: float = 4.0
    accel_rad_s2: float = 3.0
    setpoint_timeout_s: float = 1.0
    brake_lead_s: float = 0.0
    rest_rate_rad_s: float = 0.05
    rest_time_s: float = 0.3


def _toward(current: float, target: float, step: float) -> float:
    if target > current:
        return min(target, current + step)
    return max(target, current - step)


class RollSupervisor:
    def __init__(self, radius_m: float, limits: RollLimits) -> None:
        if not radius_m > 0.0:
            raise ValueError("cylinder radius must be > 0")
        if not limits.accel_rad_s2 > 0.0:
            raise ValueError("roll acceleration limit must be > 0")
        self.radius_m = radius_m
        self.limits = limits
        self.distance_m = 0.0  # since docking, signed along +x_P
        self.angle_rad = 0.0  # about y_P since docking (0: top Cobot above)
        self.mode = "idle"  # idle | setpoint | distance | stopping
        self.omega_target: Vec3 = ZERO3  # what was asked
        self.omega_cmd: Vec3 = ZERO3  # the ramped rate handed to the PI
        self.alpha_cmd_y_rad_s2 = 0.0  # the ramp's acceleration (for the feedforward)
        self.goal_m = 0.0
        self.direction = 0.0
        self.start_distance_m = 0.0
        self.start_s = 0.0
        self.last_setpoint_s = 0.0
        self._last_update_s: float | None = None
        self._rest_since_s: float | None = None
        self.last_result = ""
        self.timed_out = False  # the last setpoint roll stopped for want of setpoints (not asked)

    def reset(self) -> None:
        self.distance_m = 0.0
        self.angle_rad = 0.0
        self.idle()

    def idle(self) -> None:
        self.mode = "idle"
        self.timed_out = False
        self.omega_target = ZERO3
        self.omega_cmd = ZERO3
        self.alpha_cmd_y_rad_s2 = 0.0
        self._last_update_s = None

    def integrate(self, omega_y_P_rad_s: float, dt_s: float) -> None:
        self.angle_rad += omega_y_P_rad_s * dt_s
        self.distance_m += omega_y_P_rad_s * self.radius_m * dt_s

    def check_rate(self, omega_P: Vec3) -> str | None:
        """Why a commanded rate is refused, or None."""
        if len(omega_P) != 3 or not all(math.isfinite(w) for w in omega_P):
            return f"roll setpoint refused: not finite {omega_P}"
        peak = max(abs(w) for w in omega_P)
        if peak > self.limits.max_rate_rad_s:
            return f"roll setpoint refused: {peak:.2f} rad/s above the {self.limits.max_rate_rad_s:.2f} limit"
        return None

    def check_distance(self, distance_m: float, rate_rad_s: float) -> str | None:
        """Why a ROLL_DISTANCE is refused, or None."""
        if not (math.isfinite(distance_m) and math.isfinite(rate_rad_s)):
            return "roll distance refused: distance and rate must be finite"
        if distance_m == 0.0 or rate_rad_s <= 0.0:
            return "roll distance refused: distance must be non-zero and rate > 0"
        if rate_rad_s > self.limits.max_rate_rad_s:
            limit = self.limits.max_rate_rad_s
            return f"roll distance refused: rate {rate_rad_s:.2f} above the {limit:.2f} rad/s limit"
        return None

    def set_rate(self, omega_P: Vec3, now_s: float) -> str | None:
        bad = self.check_rate(omega_P)
        if bad:
            return bad
        if self.mode != "setpoint":
            self.start_s = now_s
            self.start_distance_m = self.distance_m
        self.mode = "setpoint"
        self.timed_out = False
        self.omega_target = omega_P
        self.last_setpoint_s = now_s
        self._rest_since_s = None
        return None

    def roll_distance(self, distance_m: float, rate_rad_s: float, now_s: float) -> str | None:
        bad = self.check_distance(distance_m, rate_rad_s)
        if bad:
            return bad
        self.mode = "distance"
        self.timed_out = False
        self.direction = 1.0 if distance_m > 0 else -1.0
        self.goal_m = self.distance_m + distance_m
        self.start_distance_m = self.distance_m
        self.start_s = now_s
        self.omega_target = (0.0, self.direction * rate_rad_s, 0.0)
        self._rest_since_s = None
        return None

    def stop(self, now_s: float, why: str) -> None:
        if self.mode in ("setpoint", "distance"):
            self.last_result = why
        self.mode = "stopping"
        self.omega_target = ZERO3
        self._rest_since_s = None

    def brake(self, omega_meas_y_rad_s: float) -> None:
        """Ramp to rest from the measured rate (a safety stop: whatever was asked, the pair stops).

        The ramp starts where the pair is, not where the last command was, so the brake's
        feedforward and error start from the truth; it ends at zero like any stop.
        """
        if self.mode in ("setpoint", "distance"):
            self.last_result = "roll stopped by a safety stop"
        self.mode = "stopping"
        self.timed_out = False
        self.omega_target = ZERO3
        self.omega_cmd = (0.0, omega_meas_y_rad_s, 0.0)
        self.alpha_cmd_y_rad_s2 = 0.0
        self._last_update_s = None
        self._rest_since_s = None

    def stopping_distance_m(self, omega_y_rad_s: float) -> float:
        w = abs(omega_y_rad_s)
        return (
            w * w * self.radius_m / (2.0 * self.limits.accel_rad_s2)
            + w * self.radius_m * self.limits.brake_lead_s
        )

    def update(self, now_s: float, omega_meas_y_rad_s: float) -> Vec3:
        """The (ramped) rate to command now; switches to stopping on a goal or a setpoint timeout."""
        if self.mode == "setpoint" and now_s - self.last_setpoint_s > self.limits.setpoint_timeout_s:
            # Stopping at a zero setpoint changes nothing: only a stop from a moving target counts.
            moving = self.omega_target != ZERO3
            self.stop(now_s, f"roll stopped: no ROLL_SETPOINT for {self.limits.setpoint_timeout_s:.1f} s")
            self.timed_out = moving
        elif self.mode == "distance":
            remaining = (self.goal_m - self.distance_m) * self.direction
            if remaining <= self.stopping_distance_m(self.omega_cmd[1]):
                rolled = self.goal_m - self.start_distance_m
                self.stop(now_s, f"roll done: {rolled:.2f} m goal, {now_s - self.start_s:.1f} s")
        dt = 0.0 if self._last_update_s is None else max(0.0, now_s - self._last_update_s)
        self._last_update_s = now_s
        step = self.limits.accel_rad_s2 * min(dt, 0.1)
        c, t = self.omega_cmd, self.omega_target
        self.omega_cmd = (_toward(c[0], t[0], step), _toward(c[1], t[1], step), _toward(c[2], t[2], step))
        self.alpha_cmd_y_rad_s2 = (self.omega_cmd[1] - c[1]) / dt if dt > 0.0 else 0.0
        return self.omega_cmd

    def at_rest(self, now_s: float, omega_meas_y_rad_s: float) -> bool:
        """True once stopping, the ramp is at zero and |omega| stayed below the rest bound."""
        if self.mode != "stopping" or self.omega_cmd != ZERO3:
            return False
        if abs(omega_meas_y_rad_s) >= self.limits.rest_rate_rad_s:
            self._rest_since_s = None
            return False
        if self._rest_since_s is None:
            self._rest_since_s = now_s
        return now_s - self._rest_since_s >= self.limits.rest_time_s
