"""The cascade of one Cobot: position -> velocity -> attitude -> rate -> mixer, as PX4 runs it.

``control_step`` is pure: (gains, state, setpoint, estimate, gyro, dt) -> (state, rotor speeds).
The setpoint decides where the cascade is entered (PX4's trajectory, attitude or rate setpoint);
``Idle`` spins the rotors at idle (armed on the ground) and ``Stop`` holds them still.
Rates come from the gyro through a first-order low-pass (PX4 IMU_GYRO_CUTOFF); position,
velocity and attitude from the estimate (PX4's EKF output).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .attitude_control import AttitudeGains, attitude_rate_sp
from .mixer import Mixer, MixerOutput, allocate
from .position_control import (
    FREE,
    Constraints,
    PositionGains,
    PositionState,
    TrajectorySetpoint,
    position_step,
)
from .quat import Quat, Vec3, yaw_of
from .rate_control import RateGains, RateState, rate_step

Vec4 = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class AttitudeSetpoint:
    """Attitude (q_ned_frd) and collective thrust [N] along -z_B, optional yaw-rate feedforward."""

    q_sp_ned_frd: Quat
    thrust_N: float
    yawspeed_ff_rad_s: float = 0.0


@dataclass(frozen=True, slots=True)
class RateSetpoint:
    """Body rates (FRD, rad/s) and collective thrust [N]."""

    omega_sp_B_rad_s: Vec3
    thrust_N: float


@dataclass(frozen=True, slots=True)
class Idle:
    """Armed on the ground: every rotor at the idle speed."""


@dataclass(frozen=True, slots=True)
class Stop:
    """Rotors commanded to zero (disarmed, terminated, or a motor timeout)."""


Setpoint = TrajectorySetpoint | AttitudeSetpoint | RateSetpoint | Idle | Stop


@dataclass(frozen=True, slots=True)
class ControlGains:
    position: PositionGains
    attitude: AttitudeGains
    rate: RateGains
    mixer: Mixer
    inertia_kg_m2: Vec3
    mass_kg: float
    gravity_m_s2: float
    idle_speed_rad_s: float
    gyro_cutoff_hz: float = 40.0


@dataclass(frozen=True, slots=True)
class ControlState:
    position: PositionState = field(default_factory=PositionState)
    rate: RateState = field(default_factory=RateState)
    gyro_lp_rad_s: Vec3 | None = None
    yaw_hold_rad: float = math.nan
    saturated_rp: bool = False
    saturated_yaw: bool = False


@dataclass(frozen=True, slots=True)
class ControlOutput:
    rotor_speed_rad_s: Vec4
    thrust_N: float  # what the allocation delivers (airmode may raise it above the setpoint)
    torque_B_Nm: Vec3
    rate_sp_B_rad_s: Vec3
    q_sp_ned_frd: Quat | None
    thrust_sp_N: float = 0.0  # the collective thrust the cascade asked for


_ZERO4: Vec4 = (0.0, 0.0, 0.0, 0.0)


def gyro_lowpass(prev_B_rad_s: Vec3 | None, gyro_B_rad_s: Vec3, dt_s: float, cutoff_hz: float) -> Vec3:
    """First-order low-pass of the gyro (PX4 IMU_GYRO_CUTOFF); the first sample passes through.

    It runs every tick whoever flies the rotors: the rate loop and the ATTITUDE telemetry read it
    (also while direct motor commands bypass the cascade, e.g. on the docked, rolling pair)."""
    if prev_B_rad_s is None or dt_s <= 0.0 or cutoff_hz <= 0.0:
        return gyro_B_rad_s
    a = dt_s / (dt_s + 1.0 / (2.0 * math.pi * cutoff_hz))
    gp = prev_B_rad_s
    return (
        gp[0] + a * (gyro_B_rad_s[0] - gp[0]),
        gp[1] + a * (gyro_B_rad_s[1] - gp[1]),
        gp[2] + a * (gyro_B_rad_s[2] - gp[2]),
    )


def reset(state: ControlState) -> ControlState:
    """Clear the integrators and held yaw (on arming, landing, or a change of setpoint type)."""
    return ControlState(gyro_lp_rad_s=state.gyro_lp_rad_s)


def control_step(
    gains: ControlGains,
    state: ControlState,
    setpoint: Setpoint,
    p_ned_m: Vec3,
    v_ned_m_s: Vec3,
    q_ned_frd: Quat,
    gyro_B_rad_s: Vec3,
    dt_s: float,
    limits: Constraints = FREE,
    landed: bool = False,
) -> tuple[ControlState, ControlOutput]:
    """Run the cascade from the level the setpoint names down to the four rotor speeds.

    ``limits``: this cycle's constraints (takeoff ramp); ``landed``: the land detector's state,
    which holds the rate integrators at zero (PX4 RateControl does not integrate while landed)."""
    gyro = gyro_lowpass(state.gyro_lp_rad_s, gyro_B_rad_s, dt_s, gains.gyro_cutoff_hz)
    if isinstance(setpoint, Stop | Idle):
        n = gains.idle_speed_rad_s if isinstance(setpoint, Idle) else 0.0
        zero3 = (0.0, 0.0, 0.0)
        out = ControlOutput((n, n, n, n) if n > 0.0 else _ZERO4, 0.0, zero3, zero3, None)
        return ControlState(gyro_lp_rad_s=gyro), out
    q_sp: Quat | None = None
    pos_state = state.position
    yaw_hold = math.nan
    if isinstance(setpoint, TrajectorySetpoint):
        held = state.yaw_hold_rad if math.isfinite(state.yaw_hold_rad) else yaw_of(q_ned_frd)
        yawspeed = setpoint.yawspeed_rad_s if math.isfinite(setpoint.yawspeed_rad_s) else 0.0
        yaw_hold = setpoint.yaw_rad if math.isfinite(setpoint.yaw_rad) else held + yawspeed * dt_s
        pos_state, ta = position_step(
            gains.position,
            state.position,
            setpoint,
            p_ned_m,
            v_ned_m_s,
            yaw_hold,
            gains.mass_kg,
            gains.gravity_m_s2,
            dt_s,
            limits,
        )
        q_sp = ta.q_sp_ned_frd
        thrust = ta.thrust_N
        rate_sp = attitude_rate_sp(gains.attitude, q_ned_frd, q_sp, yawspeed)
    elif isinstance(setpoint, AttitudeSetpoint):
        q_sp = setpoint.q_sp_ned_frd
        thrust = setpoint.thrust_N
        rate_sp = attitude_rate_sp(gains.attitude, q_ned_frd, q_sp, setpoint.yawspeed_ff_rad_s)
    else:
        rate_sp = setpoint.omega_sp_B_rad_s
        thrust = setpoint.thrust_N
    rate_state, tau = rate_step(
        gains.rate,
        state.rate,
        gains.inertia_kg_m2,
        rate_sp,
        gyro,
        dt_s,
        saturated_rp=state.saturated_rp,
        saturated_yaw=state.saturated_yaw,
        landed=landed,
    )
    mix: MixerOutput = allocate(gains.mixer, thrust, tau)
    state = ControlState(pos_state, rate_state, gyro, yaw_hold, mix.saturated_rp, mix.saturated_yaw)
    return state, ControlOutput(mix.rotor_speed_rad_s, mix.thrust_N, mix.torque_B_Nm, rate_sp, q_sp, thrust)
