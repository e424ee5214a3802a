"""The rolling safety stop: when the pair must stop, how it is brought to rest, what is said.

While the rolling loop runs (ROLLING, DOCKED holding, UNDOCKING uprighting), each periodic pass
asks :meth:`SafetyStop.fault` (``control.safety.PairWatch``: a link or the leading IMU lost,
judged on missing samples). On a fault the pair falls back to DOCKED with ``safety_stop`` set
(SHAPESHIFTER_CONFIGURATION, HEARTBEAT MAV_STATE_CRITICAL, STATUSTEXT CRITICAL) and:

* **brakes** while at least one Cobot's IMU is reachable (the leading one if it still is, else
  the other): the rate setpoint is ramped from the measured rate to zero with the PI running on
  that IMU and motor commands to both Cobots (``Phase.BRAKING``);
* once at rest, **zero torque** (ZERO_TORQUE, ``Phase.ZERO``); if the pair then rolls away
  without torque (faster than ``LoopLimits.creep_rate_rad_s``: a slope the ground does not
  hold), it is braked again and **held** at rest (``Phase.HOLDING``, omega = 0) on that IMU;
* **zero torque** at once when no Cobot's IMU is reachable (nothing to brake on; the vehicles'
  own motor-command timeout then brakes each one if it hears nothing).

It stays stopped until the operator asks to roll or undock; when the links and the leading IMU
are back, :meth:`recovery` says so once.
"""

from __future__ import annotations

from enum import Enum

from companion.control.safety import PairWatch, WatchdogLimits

RECOVERED = (
    "safety stop: links and leading IMU back; the pair stays stopped until the operator asks "
    "to roll (SET_CONFIGURATION ROLLING, ROLL_DISTANCE) or undock"
)


class Phase(Enum):
    NONE = "none"
    BRAKING = "braking"  # ramp to rest on a reachable IMU
    ZERO = "zero"  # zero torque (the IMU in use, if any, still watches for creep)
    HOLDING = "holding"  # omega = 0 held on a reachable IMU (the pair rolled away without torque)


class SafetyStop:
    def __init__(self, limits: WatchdogLimits, sysids: tuple[int, ...]) -> None:
        self.limits = limits
        self.sysids = sysids
        self.watch = PairWatch(limits, sysids)
        self.phase = Phase.NONE
        self.reason = ""
        self.source: int | None = None  # Cobot index whose IMU the brake runs on
        self.count = 0
        self._recovery_reported = False  # "links back" said for the current stop

    @property
    def active(self) -> bool:
        return self.phase is not Phase.NONE

    @property
    def braking(self) -> bool:
        """Braking or holding: the PI runs on ``source``."""
        return self.phase is Phase.BRAKING or self.phase is Phase.HOLDING

    def fault(self, now_s: float, lead: int) -> str | None:
        """Why the rolling loop must stop now, or None."""
        return self.watch.fault(now_s, lead)

    def _reachable(self, now_s: float, first: int) -> int | None:
        for i in (first, *(k for k in range(len(self.sysids)) if k != first)):
            if self.watch.reachable(i, now_s):
                return i
        return None

    def trigger(self, why: str, now_s: float, lead: int) -> str:
        """Start a stop; returns what to tell the operator."""
        self.reason = why
        self.count += 1
        self._recovery_reported = False
        self.source = self._reachable(now_s, lead)
        if self.source is None:
            self.phase = Phase.ZERO
            return f"{why}: zero torque to both (no Cobot's IMU to brake on)"
        self.phase = Phase.BRAKING
        return f"{why}: braking to rest on Cobot {self.sysids[self.source]}'s IMU"

    def check_source(self, now_s: float) -> str | None:
        """Move to another IMU if the one in use is lost; zero torque if none is left."""
        if self.source is None or self.watch.reachable(self.source, now_s):
            return None
        other = self._reachable(now_s, self.source)
        if other is None or other == self.source:
            was_braking = self.braking
            self.phase = Phase.ZERO
            self.source = None
            return (
                "safety stop: no Cobot's IMU left to brake on: zero torque to both" if was_braking else None
            )
        self.source = other
        return f"safety stop: {self.phase.value} on Cobot {self.sysids[other]}'s IMU"

    def at_rest(self, rolled_m: float) -> str:
        self.phase = Phase.ZERO
        return f"safety stop: the pair is at rest, {abs(rolled_m):.2f} m after the stop: zero torque to both"

    def creeping(self, omega_y_rad_s: float) -> str:
        self.phase = Phase.HOLDING
        name = "?" if self.source is None else str(self.sysids[self.source])
        return (
            f"safety stop: the pair rolls without torque ({omega_y_rad_s:+.2f} rad/s: a slope); "
            f"holding it at rest on Cobot {name}'s IMU"
        )

    def clear(self) -> None:
        self.phase = Phase.NONE
        self.source = None

    def recovery(self, now_s: float, lead: int) -> str | None:
        """In a stop: the report, once, when the links and the leading IMU are back."""
        if self._recovery_reported or self.fault(now_s, lead) is not None:
            return None
        self._recovery_reported = True
        return RECOVERED

    def clock(self, lead: int) -> int:
        """Whose IMU clocks the motor commands now: the brake's, else the leading one."""
        return lead if self.source is None else self.source
