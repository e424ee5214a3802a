"""The contract between the physics (``sitl_models.world.World``) and its users (the vehicle face,
benchmarks, the energy validation). Value objects are frozen; units and frames are in the names.

Frames: world NED (x north, y east, z down, origin at the Home-base on the terrain's surface
height 0 datum), Cobot body FRD, pair frame P (docs/frames.md, ``companion.airframe.geometry``). Quaternions
are (w, x, y, z), Hamilton, rotating body vectors into NED: v_ned = q * v_B * q^-1.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Vec4 = tuple[float, float, float, float]


class DockPhase(Enum):
    """Mechanical state of the pair as the physics sees it (the companion has its own machine)."""

    APART = "apart"
    DOCKED = "docked"


@dataclass(frozen=True, slots=True)
class BatteryState:
    voltage_V: float
    current_A: float
    energy_used_J: float
    energy_remaining_J: float
    remaining_fraction: float  # 0..1
    power_W: float  # electrical power drawn by the rotors now (paper's model)


@dataclass(frozen=True, slots=True)
class CobotState:
    """Ground truth of one Cobot (when docked: its own pose on the rigid pair)."""

    t_s: float
    p_ned_m: Vec3
    v_ned_m_s: Vec3
    q_ned_frd: Quat
    omega_B_rad_s: Vec3
    specific_force_B_m_s2: Vec3  # what an ideal accelerometer reads (gravity excluded: a - g)
    rotor_speed_rad_s: Vec4  # actual speeds after the motor lag, PX4 motor order
    on_ground: bool  # resting on the terrain (landed, or the docked pair touching it)
    dock_pose: bool  # lying on its shell, propellers down (ready to be docked onto)
    docked: bool
    partner_index: int  # -1 if not docked
    height_above_ground_m: float
    battery: BatteryState


@dataclass(frozen=True, slots=True)
class ImuSample:
    """Noisy IMU of one Cobot in its FRD frame (seeded: same seed, same samples)."""

    t_s: float
    gyro_B_rad_s: Vec3
    accel_B_m_s2: Vec3


@dataclass(frozen=True, slots=True)
class Estimate:
    """Position/velocity/attitude estimate as PX4's EKF would give (truth plus seeded noise)."""

    t_s: float
    p_ned_m: Vec3
    v_ned_m_s: Vec3
    q_ned_frd: Quat


@dataclass(frozen=True, slots=True)
class PemSideState:
    engaged: bool  # True: unpowered, holding
    contact: bool
    holding_force_N: float


@dataclass(frozen=True, slots=True)
class DockStatus:
    sides: tuple[PemSideState, PemSideState]
    partner_index: int  # -1 if none
    docked: bool
    dock_pose: bool


@dataclass(frozen=True, slots=True)
class Refusal:
    """Why the physics refused a request, in words an operator can act on."""

    reason: str


class WorldLike(Protocol):
    """What the vehicle face and the benchmarks call. ``World`` implements it; no I/O inside."""

    nan_commands: int  # rotor commands with NaN/inf entries (treated as 0)

    @property
    def S(self) -> NDArray[np.float64]:
        """The flat state (``physics.layout``); the compiled vehicle tick writes rotor commands
        (columns C0..C3, clamped) into it, and nothing else."""

    def sense(self, out: NDArray[np.float64], indices: NDArray[np.int64]) -> None:
        """What Cobots ``indices`` sense now, into ``out[j, :physics.sense.NSENSE]`` (compiled)."""

    @property
    def t_s(self) -> float: ...

    @property
    def cobot_count(self) -> int: ...

    def step(self, dt_s: float) -> None:
        """Advance the simulation by dt_s (integrates in fixed internal steps of ``dt_s``)."""

    def set_rotor_speed_cmd(self, index: int, n_cmd_rad_s: Vec4) -> None:
        """Command the four rotor speeds of Cobot ``index`` (PX4 motor order, rad/s, >= 0).

        Values are clamped to [min, max] rotor speed; NaN is treated as 0 and counted.
        """

    def cobot_state(self, index: int) -> CobotState: ...

    def imu(self, index: int) -> ImuSample: ...

    def estimate(self, index: int) -> Estimate: ...

    def dock_status(self, index: int) -> DockStatus: ...

    def set_pem(self, index: int, engage: bool) -> Refusal | None:
        """Engage (unpower, hold) or release (power) Cobot ``index``'s PEMs; None if done."""

    def set_dock_pose(self, index: int, dock_pose: bool) -> Refusal | None:
        """Turn a landed, stopped Cobot onto its shell (True) or back on its feet (False)."""

    def terrain_height_m(self, north_m: float, east_m: float) -> float:
        """Ground height above the datum (positive up) at a point."""

    @property
    def phase(self) -> DockPhase: ...
