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
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.rows import Column, flag, new_rows, number

Vec4 = tuple[float, float, float, float]
Arr = NDArray[np.float64]


@dataclass(frozen=True, slots=True)
class MotorRefusal:
    reason: str
    well_formed: bool = False  # valid values, refused for the vehicle's state (still an offboard signal)


def _write_speeds(r: Arr, n: Vec4) -> None:
    r[L.M_N : L.M_N + 4] = n


class MotorDirect:
    """Direct rotor commands of one Cobot. ``active``, ``stopped``, ``speeds_rad_s`` and ``last_t_s``
    live in the Cobot's flight-core row (M_* columns), where the compiled tick applies them."""

    active = flag(L.M_ACTIVE)  # direct commands own the rotors
    stopped = flag(L.M_STOPPED)  # timed out: rotors held at zero
    speeds_rad_s: Column[Vec4] = Column(
        lambda r: (float(r[L.M_N]), float(r[L.M_N + 1]), float(r[L.M_N + 2]), float(r[L.M_N + 3])),
        _write_speeds,
    )
    last_t_s = number(L.M_LAST_T)

    def __init__(self, n_max_rad_s: float, row: Arr | None = None) -> None:
        self.row = new_rows(1)[0][0] if row is None else row
        self.n_max_rad_s = n_max_rad_s
        self.last_seq: int | None = None
        self.lost = 0  # gaps in SHAPESHIFTER_MOTOR_COMMAND.seq
        self.accepted = 0
        self.timeouts = 0
        self.counters: dict[str, int] = {}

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
