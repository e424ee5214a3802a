"""The rolling loop: the task that runs the control law once per IMU sample (PX4's modules/ half).

:meth:`RateLoop.step` takes a :class:`LoopInput` snapshot (the IMU sample that clocks the loop,
what the pair asks of the rotors, the configuration) and returns a :class:`LoopOutput`: the rotor
speeds for both Cobots (or none) and the events the pair acts on. No sockets, no clock, no
configuration of its own to change: the pair (``companion.pair.controller``) owns that.

    gyro (that Cobot's FRD) -> P (``top_to_pair_rate`` / ``base_to_pair_rate``) minus the gyro
    bias learnt at rest -> the rolled distance (omega_y l dt) -> what is asked (:class:`Demand`):
      ROLL   the supervisor's ramped rate (``roll_supervisor``) + feedforward J_c alpha
      RATE   a procedure's rate (uprighting before undocking)
      HOLD   omega = 0 (DOCKED with both armed: a brake, e.g. on a slope); a roll that comes to
             rest hands over with the PI's integral at zero (the ground holds the pair at rest)
      -> PI + allocation (``control.roll_control``, the law: pure functions) -> 4 speeds per Cobot
         (the PI's gains scaled down when the measured round trip exceeds ``ref_delay_s``)
      BRAKE  a safety stop: the ramp from the measured rate to rest, on whichever Cobot's IMU is
             still reachable; :class:`BrakeAtRest` once at rest (the pair then asks ZERO_TORQUE)
      WAIT_ARMED  zero speeds: with one side disarmed the other would lift the pair
      DIRECT      a procedure's direct speeds (zero where none)
      ZERO_TORQUE zero speeds flagged ZERO_TORQUE (safety stop); :class:`Creeping` if the pair
             turns faster than ``creep_rate_rad_s`` without torque (a slope: the pair then holds it)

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
from companion.control.roll_control import RollGains, RollInputError, RollPIState, delay_scaled, roll_step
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
    BRAKE = "brake"
    WAIT_ARMED = "wait_armed"
    DIRECT = "direct"
    ZERO_TORQUE = "zero_torque"


@dataclass(frozen=True, slots=True)
class LoopLimits:
    """The loop's thresholds (``CompanionSettings.loop``)."""

    bias_settle_s: float = 0.3  # after entering DOCKED, before rest samples count for the bias
    bias_rest_rate_rad_s: float = 0.05  # |omega| below this (every axis) is a rest sample
    max_integrate_dt_s: float = 0.5  # a longer gap is not integrated into the rolled distance
    # With zero torque after a safety stop's brake, a pair turning faster than this is rolling
    # away (a slope the ground does not hold): it is braked again and held.
    creep_rate_rad_s: float = 0.08
    # The loop round trip the gains are for; above it they are scaled down (``delay_scaled``).
    ref_delay_s: float = 0.04
    min_gain_scale: float = 0.25

    def __post_init__(self) -> None:
        for name in ("bias_settle_s", "bias_rest_rate_rad_s", "max_integrate_dt_s", "creep_rate_rad_s"):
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
    source: int  # Cobot index the sample is from (the leading one, or in a brake the reachable one)
    lead: bool = True  # it is the leading IMU's (whose gyro bias is learnt and removed)
    learn_bias: bool = False  # docked, rotors at zero, settled: rest samples may teach the bias
    rate_P_rad_s: Vec3 | None = None  # Demand.RATE
    direct_rad_s: tuple[Speeds4, Speeds4] = (ZERO_SPEEDS, ZERO_SPEEDS)  # Demand.DIRECT, by index
    loop_delay_s: float = 0.0  # the measured round trip to the Cobots (TIMESYNC, median)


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


@dataclass(frozen=True, slots=True)
class BrakeAtRest:
    """A safety stop's brake brought the pair to rest: zero torque from now on."""

    rolled_m: float  # since the brake started


@dataclass(frozen=True, slots=True)
class Creeping:
    """With zero torque the pair turns faster than ``creep_rate_rad_s``: the ground does not hold it."""

    omega_y_rad_s: float


LoopEvent = RollFinished | SetpointLost | BrakeAtRest | Creeping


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
        self._source: int | None = None  # whose sample that was
        self._demand = Demand.NONE  # the last sample's
        self._brake_from_m = 0.0  # rolled distance when the brake started
        self._delay_s = 0.0  # the loop delay the gains in use are scaled for
        self.gains_in_use = gains
        self.omega_P: Vec3 | None = None  # the last bias-corrected rate in P
        self.steps = 0  # samples the PI ran on
        self.bad_samples = 0  # samples the law refused (not finite)

    def reset_pi(self) -> None:
        self.pi = RollPIState()

    def step(self, inp: LoopInput) -> LoopOutput:
        imu = inp.imu
        gyro = imu.gyro_B_rad_s
        raw = top_to_pair_rate(gyro) if inp.source == inp.top else base_to_pair_rate(gyro)
        last = self.last_time_us
        same = inp.source == self._source  # a new source's clock is not comparable: dt 0
        dt = 0.0 if last is None or not same else max(0.0, (imu.time_us - last) * 1e-6)
        self.last_time_us = imu.time_us
        self._source = inp.source
        if not inp.lead:
            omega = raw  # the other Cobot's gyro: its bias is not known (a few mrad/s)
        else:
            if inp.learn_bias and max(abs(x) for x in raw) < self.limits.bias_rest_rate_rad_s:
                self.bias.rest_sample(raw, dt)
            else:
                self.bias.interrupt()
            omega = self.bias.correct(raw)
        self.omega_P = omega
        if inp.configuration in _DOCKED_CONFIGS and dt < self.limits.max_integrate_dt_s:
            self.roll.integrate(omega[1], dt)
        d = inp.demand
        if d is Demand.BRAKE and self._demand is not Demand.BRAKE:
            self.roll.brake(omega[1])
            self._brake_from_m = self.roll.distance_m
        self._demand = d
        if d == Demand.NONE:
            return LoopOutput(None)
        if d == Demand.WAIT_ARMED:
            return LoopOutput(_ZERO)
        if d == Demand.ZERO_TORQUE:
            if abs(omega[1]) > self.limits.creep_rate_rad_s:
                return LoopOutput(_ZERO_TORQUE, (Creeping(omega[1]),))
            return LoopOutput(_ZERO_TORQUE)
        if d == Demand.DIRECT:
            return LoopOutput(MotorSpeeds(inp.direct_rad_s))
        return self._control(inp, omega, dt)

    def _control(self, inp: LoopInput, omega: Vec3, dt: float) -> LoopOutput:
        events: list[LoopEvent] = []
        ff: Vec3 = (0.0, 0.0, 0.0)
        now_s = inp.imu.received_s
        if inp.demand in (Demand.ROLL, Demand.BRAKE):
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
        if inp.loop_delay_s != self._delay_s:
            self._delay_s = inp.loop_delay_s
            lim = self.limits
            self.gains_in_use = delay_scaled(
                self.gains, inp.loop_delay_s, lim.ref_delay_s, lim.min_gain_scale
            )
        try:
            self.pi, out = roll_step(self.gains_in_use, self.alloc, self.pi, omega_des, omega, dt, ff)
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
            # At rest the ground's static rolling resistance holds the pair (up to C_rr m g l): the
            # integral's rolling torque would only press the rotors against it (on soft ground,
            # 0.25, 2.7 W for nothing). HOLD starts from zero and builds what a slope needs.
            self.reset_pi()
        elif inp.demand == Demand.BRAKE and self.roll.at_rest(now_s, omega[1]):
            events.append(BrakeAtRest(self.roll.distance_m - self._brake_from_m))
            self.roll.idle()
            self.reset_pi()
        return LoopOutput(motors, tuple(events))
