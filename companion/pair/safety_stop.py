"""The rolling safety stop: when the pair must stop, and what the operator is told.

While the rolling loop runs (ROLLING, DOCKED holding, UNDOCKING uprighting), each periodic pass
asks :meth:`SafetyStop.fault` (``control.safety.rolling_fault``: a quiet Cobot link, a stale
leading IMU). On a fault the pair commands zero speeds with ZERO_TORQUE to both Cobots, reports
it (STATUSTEXT CRITICAL, SHAPESHIFTER_CONFIGURATION.safety_stop = 1, HEARTBEAT
MAV_STATE_CRITICAL) and falls back to DOCKED; it stays stopped until the operator asks to roll
or undock. When the links and the leading IMU are back, :meth:`recovery` says so once.
"""

from __future__ import annotations

from collections.abc import Sequence

from companion.control.safety import WatchdogLimits, rolling_fault
from companion.px4.vehicle_view import CobotView

RECOVERED = (
    "safety stop: links and leading IMU back; the pair stays stopped (zero torque) until "
    "the operator asks to roll (SET_CONFIGURATION ROLLING, ROLL_DISTANCE) or undock"
)


class SafetyStop:
    def __init__(self, limits: WatchdogLimits) -> None:
        self.limits = limits
        self.active = False
        self.reason = ""
        self.count = 0
        self._recovery_reported = False  # "links back" said for the current stop

    def fault(self, now_s: float, views: Sequence[CobotView], lead: int) -> str | None:
        """Why the rolling loop must stop now, or None."""
        return rolling_fault(
            self.limits,
            now_s,
            [v.last_rx_s for v in views],
            [v.sysid for v in views],
            views[lead].last_imu_s,
            views[lead].sysid,
        )

    def trigger(self, why: str) -> None:
        self.active = True
        self.reason = why
        self.count += 1
        self._recovery_reported = False

    def clear(self) -> None:
        self.active = False

    def recovery(self, now_s: float, views: Sequence[CobotView], lead: int) -> str | None:
        """In a stop: the report, once, when the links and the leading IMU are back."""
        if self._recovery_reported or self.fault(now_s, views, lead) is not None:
            return None
        self._recovery_reported = True
        return RECOVERED

    def imu_stale(self, now_s: float, lead: CobotView) -> bool:
        """The leading IMU cannot clock the motor commands: the pair clocks zero speeds itself."""
        return lead.last_imu_s is None or now_s - lead.last_imu_s > self.limits.imu_timeout_s
