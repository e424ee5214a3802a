"""Direct rotor commands: SHAPESHIFTER_MOTOR_COMMAND and PX4 <= 1.13's SET_ACTUATOR_CONTROL_TARGET.

Accepted only while armed and (in Offboard or docked / in dock pose); the speeds go straight to
the rotors, bypassing the flight controller. A well-formed command refused only for the state
(disarmed, not yet in Offboard) still counts as the offboard signal, as PX4 <= 1.13 counted
actuator controls: that is how a client streams before the switch to Offboard. A timeout of the
vehicle's own (SIM_MOTOR_TO, vehicle time) stops the motors and says so; they stay stopped until
the next accepted command, a mode change or disarming. The legacy message maps controls[0..3]
in [0, 1] linearly onto [0, n_max] (PX4's SITL motor model: speed proportional to the output).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

Vec4 = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class MotorRefusal:
    reason: str
    well_formed: bool = False  # valid values, refused for the vehicle's state (still an offboard signal)


@dataclass(slots=True)
class MotorDirect:
    n_max_rad_s: float
    active: bool = False  # direct commands own the rotors
    stopped: bool = False  # timed out: rotors held at zero
    speeds_rad_s: Vec4 = (0.0, 0.0, 0.0, 0.0)
    last_t_s: float = -math.inf
    last_seq: int | None = None
    lost: int = 0  # gaps in SHAPESHIFTER_MOTOR_COMMAND.seq
    accepted: int = 0
    timeouts: int = 0
    counters: dict[str, int] = field(default_factory=dict)

    def _check(self, speeds: tuple[float, ...], armed: bool, allowed_mode: bool) -> MotorRefusal | None:
        if len(speeds) != 4 or not all(math.isfinite(x) for x in speeds):
            return MotorRefusal("motor command refused: non-finite rotor speed")
        if any(x < 0.0 or x > 1.05 * self.n_max_rad_s for x in speeds):
            return MotorRefusal(f"motor command refused: speed outside [0, {self.n_max_rad_s:.0f}] rad/s")
        if not armed:
            return MotorRefusal("motor command refused: disarmed", well_formed=True)
        if not allowed_mode:
            return MotorRefusal("motor command refused: needs Offboard or docked", well_formed=True)
        return None

    def command(
        self,
        speeds_rad_s: tuple[float, ...],
        t_s: float,
        armed: bool,
        allowed_mode: bool,
        seq: int | None = None,
    ) -> MotorRefusal | None:
        """Apply a speed command (PX4 motor order, rad/s); None if accepted."""
        refusal = self._check(speeds_rad_s, armed, allowed_mode)
        if refusal is not None:
            return refusal
        n = self.n_max_rad_s
        s = tuple(min(x, n) for x in speeds_rad_s)
        self.speeds_rad_s = (s[0], s[1], s[2], s[3])
        self.active = True
        self.stopped = False
        self.last_t_s = t_s
        self.accepted += 1
        if seq is not None:
            if self.last_seq is not None:
                gap = (seq - self.last_seq - 1) % (1 << 32)
                if gap < (1 << 31):
                    self.lost += gap
            self.last_seq = seq
        return None

    def legacy(self, msg: Any, t_s: float, armed: bool, allowed_mode: bool) -> MotorRefusal | None:
        """SET_ACTUATOR_CONTROL_TARGET group 0: controls[0..3] in [0, 1] -> speed."""
        if int(msg.group_mlx) != 0:
            return MotorRefusal(f"actuator control group {msg.group_mlx} not supported (only 0)")
        c = [float(x) for x in msg.controls[:4]]
        if not all(math.isfinite(x) and 0.0 <= x <= 1.0 for x in c):
            return MotorRefusal("actuator controls refused: outside [0, 1] or not finite")
        return self.command(tuple(x * self.n_max_rad_s for x in c), t_s, armed, allowed_mode)

    def tick(self, t_s: float, timeout_s: float) -> str | None:
        """Check the timeout; returns a message when it just fired."""
        if self.active and not self.stopped and t_s - self.last_t_s > timeout_s:
            self.stopped = True
            self.timeouts += 1
            self.speeds_rad_s = (0.0, 0.0, 0.0, 0.0)
            return f"Motor command timeout ({timeout_s:.2f} s): motors stopped"
        return None

    def release(self) -> None:
        """Hand the rotors back to the flight controller (mode change, disarm)."""
        self.active = False
        self.stopped = False
        self.speeds_rad_s = (0.0, 0.0, 0.0, 0.0)
