"""Rolling watchdog (pure): a quiet Cobot link or a stale leading IMU means zero torque to both.

While ROLLING, every loop pass asks :func:`rolling_fault`. A reason (not None) makes the
companion command zero speeds with SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE to both Cobots, report it
(STATUSTEXT CRITICAL and SHAPESHIFTER_CONFIGURATION.safety_stop = 1) and fall back to DOCKED.
If the companion itself dies, each vehicle's own motor-command timeout stops its motors.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class WatchdogLimits:
    link_timeout_s: float = 0.2  # any message from a Cobot
    imu_timeout_s: float = 0.05  # the leading Cobot's HIGHRES_IMU (streamed at 250 Hz)

    def __post_init__(self) -> None:
        if not (self.link_timeout_s > 0.0 and self.imu_timeout_s > 0.0):
            raise ValueError("watchdog timeouts must be > 0")


def rolling_fault(
    limits: WatchdogLimits,
    now_s: float,
    last_rx_s: Sequence[float | None],
    sysids: Sequence[int],
    last_leading_imu_s: float | None,
    leading_sysid: int,
) -> str | None:
    """Why rolling must stop now, or None."""
    for t, sysid in zip(last_rx_s, sysids, strict=True):
        if t is None:
            return f"safety stop: no message from Cobot {sysid} yet"
        quiet = now_s - t
        if quiet > limits.link_timeout_s:
            limit = limits.link_timeout_s
            return f"safety stop: link to Cobot {sysid} quiet for {quiet:.2f} s (limit {limit:.2f})"
    if last_leading_imu_s is None:
        return f"safety stop: no IMU from leading Cobot {leading_sysid}"
    stale = now_s - last_leading_imu_s
    if stale > limits.imu_timeout_s:
        limit = limits.imu_timeout_s
        return f"safety stop: IMU of leading Cobot {leading_sysid} stale {stale:.3f} s (limit {limit:.3f})"
    return None
