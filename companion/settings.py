"""Everything the companion is configured with (frozen), built from the CLI or by a test."""

from __future__ import annotations

from dataclasses import dataclass, field

from companion.control.ground_estimate import CrrSettings
from companion.control.roll_control import RollGains
from companion.control.roll_supervisor import RollLimits
from companion.control.safety import WatchdogLimits
from companion.pair.procedures import DockingParams
from companion.pair.rate_loop import LoopLimits
from companion.pair.state import Guards
from mavlink_dialect.generated import shapeshifter as d

MOTOR_MSG_DIALECT = "dialect"  # SHAPESHIFTER_MOTOR_COMMAND (PX4 >= 1.14 has no MAVLink message for it)
MOTOR_MSG_LEGACY = "legacy"  # SET_ACTUATOR_CONTROL_TARGET, as PX4 <= 1.13 took it


@dataclass(frozen=True, slots=True)
class CompanionSettings:
    own_sysid: int = 191
    own_compid: int = d.MAV_COMP_ID_ONBOARD_COMPUTER  # 191
    cobot_sysids: tuple[int, int] = (1, 2)
    top_index: int = 0  # the Cobot that flies onto the other (sysid 1)
    base_index: int = 1  # the Cobot that lands and is docked onto (sysid 2)
    imu_index: int = 0  # whose HIGHRES_IMU leads the rolling controller
    motor_message: str = MOTOR_MSG_DIALECT
    motor_echo_hz: float = 25.0  # copies of each Cobot's motor command to the GCS (0: none)
    offboard_rate_hz: float = 25.0
    heartbeat_period_s: float = 1.0
    configuration_period_s: float = 0.5  # 2 Hz
    procedure_period_s: float = 0.04
    hold_period_s: float = 0.02  # zero-speed commands when the leading IMU cannot clock them
    timesync_period_s: float = 1.0
    link_health_timeout_s: float = 0.5  # link_ok for guards and CONFIGURATION.link_ok
    # GCS datagrams handled per pass of the main loop (after the Cobot links); the excess of a
    # flood is dropped and counted. A pass runs at least per leading IMU sample (250 Hz).
    gcs_datagrams_per_pass: int = 16
    gains: RollGains = field(default_factory=RollGains)
    guards: Guards = field(default_factory=Guards)
    watchdog: WatchdogLimits = field(default_factory=WatchdogLimits)
    docking: DockingParams = field(default_factory=DockingParams)
    roll: RollLimits = field(default_factory=RollLimits)
    loop: LoopLimits = field(default_factory=LoopLimits)
    ground: CrrSettings = field(default_factory=CrrSettings)  # the C_rr learnt while rolling

    def __post_init__(self) -> None:
        if self.motor_message not in (MOTOR_MSG_DIALECT, MOTOR_MSG_LEGACY):
            raise ValueError(f"motor message must be {MOTOR_MSG_DIALECT!r} or {MOTOR_MSG_LEGACY!r}")
        if not (0.0 <= self.motor_echo_hz <= 1000.0):  # also refuses NaN
            raise ValueError(f"motor echo rate must be 0 (off) .. 1000 Hz, got {self.motor_echo_hz}")
        if {self.top_index, self.base_index} != {0, 1}:
            raise ValueError("top and base must be Cobot indices 0 and 1, one each")
        if not 1 <= self.gcs_datagrams_per_pass <= 4096:
            raise ValueError(f"GCS datagrams per pass must be 1..4096, got {self.gcs_datagrams_per_pass}")
        if self.imu_index not in (0, 1):
            raise ValueError("imu index must be 0 or 1")
        if len(set(self.cobot_sysids)) != 2 or self.own_sysid in self.cobot_sysids:
            raise ValueError("the Cobots and the companion need three distinct sysids")
