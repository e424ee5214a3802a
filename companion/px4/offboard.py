"""PX4 offboard streams of SET_POSITION_TARGET_LOCAL_NED (position or velocity), one per Cobot.

PX4 (>= 1.14) needs the setpoint stream before the switch to OFFBOARD (at least 2 Hz; we stream
at ``rate_hz``, 20-50 Hz) and fails safe after COM_OF_LOSS_T (1 s by default) without it. The
switch is MAV_CMD_DO_SET_MODE(param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, param2 = 6 (OFFBOARD),
param3 = 0), after which HEARTBEAT.custom_mode reads 6 << 16.

type_mask bits (POSITION_TARGET_TYPEMASK): 1, 2, 4 ignore x, y, z; 8, 16, 32 ignore vx, vy, vz;
64, 128, 256 ignore the accelerations; 1024 ignore yaw; 2048 ignore yaw rate. Frame MAV_FRAME_LOCAL_NED.
A position setpoint may carry a velocity feedforward (``v_ff_ned_m_s``: type_mask then keeps
vx, vy, vz), which PX4's position loop adds to its P term (``vel_sp = v_ff + MPC_XY_P (p_sp - p)``):
a setpoint moved along a path at the path's speed, with that speed fed forward, is followed
without a lag and without winding up the velocity integrator, as PX4's own flight tasks send them.
Setpoints are refused (ValueError) if not finite, before they can reach a vehicle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as d

Vec3 = tuple[float, float, float]

MASK_IGNORE_POS = 1 | 2 | 4
MASK_IGNORE_VEL = 8 | 16 | 32
MASK_IGNORE_ACC = 64 | 128 | 256
MASK_IGNORE_YAW = 1024
MASK_IGNORE_YAW_RATE = 2048
TYPE_MASK_POSITION = MASK_IGNORE_VEL | MASK_IGNORE_ACC | MASK_IGNORE_YAW_RATE  # 0x9F8
TYPE_MASK_VELOCITY = MASK_IGNORE_POS | MASK_IGNORE_ACC | MASK_IGNORE_YAW_RATE  # 0x9C7
TYPE_MASK_POSITION_VELOCITY = MASK_IGNORE_ACC | MASK_IGNORE_YAW_RATE  # 0x9C0


@dataclass(frozen=True, slots=True)
class OffboardSetpoint:
    """A position (``velocity`` False) or velocity setpoint in the vehicle's local NED, with yaw;
    a position setpoint may carry a velocity feedforward ``v_ff_ned_m_s`` (module doc)."""

    ned: Vec3  # position [m] or velocity [m/s]
    yaw_rad: float
    velocity: bool = False
    v_ff_ned_m_s: Vec3 | None = None

    def __post_init__(self) -> None:
        if not all(math.isfinite(v) for v in (*self.ned, self.yaw_rad)):
            raise ValueError(f"offboard setpoint must be finite, got {self.ned} yaw {self.yaw_rad}")
        if self.v_ff_ned_m_s is not None:
            if self.velocity:
                raise ValueError("a velocity feedforward needs a position setpoint, not a velocity one")
            if not all(math.isfinite(v) for v in self.v_ff_ned_m_s):
                raise ValueError(f"offboard velocity feedforward must be finite, got {self.v_ff_ned_m_s}")

    @property
    def type_mask(self) -> int:
        if self.velocity:
            return TYPE_MASK_VELOCITY
        return TYPE_MASK_POSITION if self.v_ff_ned_m_s is None else TYPE_MASK_POSITION_VELOCITY


def position_target_args(
    sp: OffboardSetpoint, time_boot_ms: int, target_system: int, target_component: int
) -> tuple[object, ...]:
    """Arguments of ``set_position_target_local_ned_encode`` for ``sp``."""
    x, y, z = sp.ned
    pos = (0.0, 0.0, 0.0) if sp.velocity else (x, y, z)
    vel = (x, y, z) if sp.velocity else (sp.v_ff_ned_m_s or (0.0, 0.0, 0.0))
    return (
        time_boot_ms & 0xFFFFFFFF,
        target_system,
        target_component,
        d.MAV_FRAME_LOCAL_NED,
        sp.type_mask,
        *pos,
        *vel,
        0.0,
        0.0,
        0.0,
        sp.yaw_rad,
        0.0,
    )


class OffboardStream:
    """Decides when the next setpoint of one Cobot's stream is due, and whether it was pre-streamed.

    ``set(sp, now)`` starts or retargets the stream (a retarget keeps the pre-stream time);
    ``stop()`` ends it. ``due(now)`` is True when a setpoint should go out now (then call
    ``sent(now)``). ``prestreamed(now)`` is True once setpoints flowed for ``prestream_s``.
    """

    def __init__(self, rate_hz: float = 25.0, prestream_s: float = 0.5) -> None:
        if not 2.0 <= rate_hz <= 200.0:
            raise ValueError(f"offboard rate must be within 2..200 Hz, got {rate_hz}")
        self.period_s = 1.0 / rate_hz
        self.prestream_s = prestream_s
        self.setpoint: OffboardSetpoint | None = None
        self.started_s: float | None = None
        self.last_sent_s: float | None = None
        self.sent_count = 0

    @property
    def active(self) -> bool:
        return self.setpoint is not None

    def set(self, sp: OffboardSetpoint, now_s: float) -> None:
        if self.setpoint is None:
            self.started_s = now_s
            self.last_sent_s = None
        self.setpoint = sp

    def stop(self) -> None:
        self.setpoint = None
        self.started_s = None
        self.last_sent_s = None

    def due(self, now_s: float) -> bool:
        if self.setpoint is None:
            return False
        return self.last_sent_s is None or now_s - self.last_sent_s >= self.period_s * 0.999

    def sent(self, now_s: float) -> None:
        # Keep the phase: the next one is due one period after the previous deadline.
        if self.last_sent_s is None or now_s - self.last_sent_s > 2 * self.period_s:
            self.last_sent_s = now_s
        else:
            self.last_sent_s += self.period_s
        self.sent_count += 1

    def prestreamed(self, now_s: float) -> bool:
        return (
            self.started_s is not None
            and self.last_sent_s is not None
            and now_s - self.started_s >= self.prestream_s
        )
