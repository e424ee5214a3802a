"""The rolling loop: the task that runs the control law once per IMU sample (PX4's modules/ half).

:meth:`RateLoop.step` takes a :class:`LoopInput` snapshot (the IMU sample that clocks the loop,
what the pair asks of the rotors, the configuration) and returns a :class:`LoopOutput`: the rotor
speeds for both Cobots (or none) and the events the pair acts on. No sockets, no clock, no
configuration of its own to change: the pair (``companion.pair.controller``) owns that.

    gyro (that Cobot's FRD) -> P (``top_to_pair_rate`` / ``base_to_pair_rate``) minus the gyro
    bias learnt at rest -> the rolled distance (omega_y l dt) -> what is asked (:class:`Demand`):
      ROLL   the supervisor's ramped rate (``roll_supervisor``) + feedforward J_c alpha
      RATE   a procedure's rate (uprighting before undocking)
      HOLD   omega = 0 (DOCKED with both armed: a brake, e.g. on a slope)
      -> PI + allocation (``control.roll_control``, the law: pure functions) -> 4 speeds per Cobot
      WAIT_ARMED  zero speeds: with one side disarmed the other would lift the pair
      DIRECT      a procedure's direct speeds (zero where none)
      ZERO_TORQUE zero speeds flagged ZERO_TORQUE (safety stop)

The snapshot and output types are named tuples (immutable like the frozen dataclasses elsewhere,
and built five times faster: one of each per IMU sample). The loop owns only its own dynamics:
the PI's integral, the gyro bias, the supervisor (what roll is asked, its ramp and the distance
rolled) and the time of the last sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from companion.airframe.params import Airframe
from companion.control.allocation import ZERO_SPEEDS, PairAllocation
from companion.control.gyro_bias import RestBias
from companion.control.roll_control import RollGains, RollInputError, RollPIState, roll_step
from companion.control.roll_supervisor import RollLimits, RollSupervisor
from companion.pair.state import PairConfig
from mavlink_dialect.pair_frames import base_to_pair_rate, top_to_pair_rate

Vec3 = tuple[float, float, float]
Speeds4 = tuple[float, float, float, float]


class Demand(Enum):
    """What the pair asks of the rotors for this sample."""

    NONE = "none"  # the companion holds no rotors: nothing to send
    ROLL = "roll"
    RATE = "rate"
    HOLD = "hold"
    WAIT_ARMED = "wait_armed"
    DIRECT = "direct"
    ZERO_TORQUE = "zero_torque"


@dataclass(frozen=True, slots=True)
class LoopLimits:
    """The loop's thresholds (``CompanionSettings.loop``)."""

    bias_settle_s: float = 0.3  # after entering DOCKED, before rest samples count for the bias
    bias_rest_rate_rad_s: float = 0.05  # |omega| below this (every axis) is a rest sample
    max_integrate_dt_s: float = 0.5  # a longer gap is not integrated into the rolled distance

    def __post_init__(self) -> None:
        for name in ("bias_settle_s", "bias_rest_rate_rad_s", "max_integrate_dt_s"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"loop limit {name} must be > 0, got {getattr(self, name)}")


class ImuSample(NamedTuple):
    time_us: int  # the vehicle's clock (stamps the motor commands)
    gyro_B_rad_s: Vec3  # in the FRD of the Cobot it came from
    received_s: float  # companion clock: the supervisor's ramp and timeouts run on it


class LoopInput(NamedTuple):
    imu: ImuSample
    demand: Demand
    configuration: PairConfig
    top: int  # Cobot index of the top (the other is the base)
    imu_from_top: bool  # the sample is the top Cobot's (its FRD is P turned about x)
    learn_bias: bool = False  # docked, rotors at zero, settled: rest samples may teach the bias
    rate_P_rad_s: Vec3 | None = None  # Demand.RATE
    direct_rad_s: tuple[Speeds4, Speeds4] = (ZERO_SPEEDS, ZERO_SPEEDS)  # Demand.DIRECT, by index


class MotorSpeeds(NamedTuple):
    """Four speeds per Cobot (PX4 order, rad/s), by Cobot index, and the ZERO_TORQUE flag."""

    speeds_rad_s: tuple[Speeds4, Speeds4]
    zero_torque: bool = False


@dataclass(frozen=True, slots=True)
class RollFinished:
    """The roll came to rest (goal reached, stopped, setpoint stream gone): enter DOCKED."""

    reason: str


@dataclass(frozen=True, slots=True)
class SetpointLost:
    """The setpoint stream went quiet mid-roll: the roll stops and waits for the operator."""

    reason: str


LoopEvent = RollFinished | SetpointLost


class LoopOutput(NamedTuple):
    motors: MotorSpeeds | None  # None: nothing to send for this sample
    events: tuple[LoopEvent, ...] = ()


_ZERO = MotorSpeeds((ZERO_SPEEDS, ZERO_SPEEDS))
_ZERO_TORQUE = MotorSpeeds((ZERO_SPEEDS, ZERO_SPEEDS), zero_torque=True)
_DOCKED_CONFIGS = (PairConfig.DOCKED, PairConfig.ROLLING, PairConfig.UNDOCKING)


class RateLoop:
    def __init__(self, cfg: Airframe, gains: RollGains, roll: RollLimits, limits: LoopLimits) -> None:
        self.gains = gains
        self.limits = limits
        self.alloc = PairAllocation.from_config(cfg)
        self.bias = RestBias()
        self.pi = RollPIState()
        self.roll = RollSupervisor(cfg.pair.cylinder_radius_m, roll)
        # Inertia about the contact line (rolling without slip): J_y + m l^2, for the feedforward.
        self.j_contact_kg_m2 = (
            cfg.pair_inertia_kg_m2()[1] + cfg.pair_mass_kg() * cfg.pair.cylinder_radius_m**2
        )
        self.last_time_us: int | None = None  # of the last sample that clocked the loop
        self.omega_P: Vec3 | None = None  # the last bias-corrected rate in P
        self.steps = 0  # samples the PI ran on
        self.bad_samples = 0  # samples the law refused (not finite)

    def reset_pi(self) -> None:
        self.pi = RollPIState()

    def step(self, inp: LoopInput) -> LoopOutput:
        imu = inp.imu
        raw = top_to_pair_rate(imu.gyro_B_rad_s) if inp.imu_from_top else base_to_pair_rate(imu.gyro_B_rad_s)
        last = self.last_time_us
        dt = 0.0 if last is None else max(0.0, (imu.time_us - last) * 1e-6)
        self.last_time_us = imu.time_us
        if inp.learn_bias and max(abs(x) for x in raw) < self.limits.bias_rest_rate_rad_s:
            self.bias.rest_sample(raw, dt)
        else:
            self.bias.interrupt()
        omega = self.bias.correct(raw)
        self.omega_P = omega
        if inp.configuration in _DOCKED_CONFIGS and dt < self.limits.max_integrate_dt_s:
            self.roll.integrate(omega[1], dt)
        d = inp.demand
        if d == Demand.NONE:
            return LoopOutput(None)
        if d == Demand.WAIT_ARMED:
            return LoopOutput(_ZERO)
        if d == Demand.ZERO_TORQUE:
            return LoopOutput(_ZERO_TORQUE)
        if d == Demand.DIRECT:
            return LoopOutput(MotorSpeeds(inp.direct_rad_s))
        return self._control(inp, omega, dt)

    def _control(self, inp: LoopInput, omega: Vec3, dt: float) -> LoopOutput:
        events: list[LoopEvent] = []
        ff: Vec3 = (0.0, 0.0, 0.0)
        now_s = inp.imu.received_s
        if inp.demand == Demand.ROLL:
            omega_des = self.roll.update(now_s, omega[1])
            ff = (0.0, self.j_contact_kg_m2 * self.roll.alpha_cmd_y_rad_s2, 0.0)
            if self.roll.timed_out:  # the setpoint stream went quiet mid-roll
                self.roll.timed_out = False
                events.append(SetpointLost(self.roll.last_result))
        elif inp.demand == Demand.RATE:
            assert inp.rate_P_rad_s is not None
            omega_des = inp.rate_P_rad_s
        else:
            omega_des = (0.0, 0.0, 0.0)
        try:
            self.pi, out = roll_step(self.gains, self.alloc, self.pi, omega_des, omega, dt, ff)
        except RollInputError:
            self.bad_samples += 1
            return LoopOutput(None, tuple(events))
        self.steps += 1
        top = out.rotors.n_top_px4_rad_s
        base = out.rotors.n_base_px4_rad_s
        motors = MotorSpeeds((top, base) if inp.top == 0 else (base, top))
        if inp.demand == Demand.ROLL and self.roll.at_rest(now_s, omega[1]):
            rolled = self.roll.distance_m - self.roll.start_distance_m
            events.append(RollFinished(f"{self.roll.last_result or 'roll stopped'}; rolled {rolled:.2f} m"))
            self.roll.idle()
        return LoopOutput(motors, tuple(events))
