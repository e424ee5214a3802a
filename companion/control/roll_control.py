"""The paper's centralized rolling controller: PI on the pair's body rates, then the allocation.

Paper, "Motion control strategies", rolling Shapeshifter::

    e = omega_des - omega_hat            (frame P = the paper's B)
    tau_cmd = K_p e + K_i integral(e dt)

with diagonal K_p, K_i, plus an optional feedforward torque (the companion passes J_c alpha_cmd
for its rate ramp, J_c = J_y + m l^2 the inertia about the contact line). Anti-windup
(conditional integration): when the allocation has to scale the torque down (saturation), an
axis whose error pushes its torque further in the direction it already points stops
integrating; and |K_i integral| never exceeds ``integral_limit_Nm`` per axis.

Sign conventions: omega_P about y_P positive rolls the pair toward +x_P, v = omega_y l.
The step is pure: state in, state and output out; no clock, no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .allocation import AllocationError, PairAllocation, RotorCommand, allocate

Vec3 = tuple[float, float, float]

MAX_DT_S = 0.05  # an IMU gap longer than this integrates as if it were this long


class RollInputError(ValueError):
    """A NaN or infinite rate, or a bad time step; the message names it."""


@dataclass(frozen=True, slots=True)
class RollGains:
    """Diagonal PI gains on the body rates of the pair in P, and the integral's torque limit."""

    kp_Nm_s_rad: Vec3 = (0.15, 0.6, 0.15)
    # No integral on x_P and z_P by default: rolling on the ground, the contact holds those rates
    # at zero, so their integrators would only wind up on the residual gyro bias and spend
    # torque (energy) pushing against the ground.
    ki_Nm_rad: Vec3 = (0.0, 1.5, 0.0)
    integral_limit_Nm: Vec3 = (0.3, 1.0, 0.1)

    def __post_init__(self) -> None:
        for name in ("kp_Nm_s_rad", "ki_Nm_rad", "integral_limit_Nm"):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(x) and x >= 0.0 for x in v):
                raise RollInputError(f"gain {name} must be three finite values >= 0, got {v}")


@dataclass(frozen=True, slots=True)
class RollPIState:
    """The integral of the rate error, rad (per axis of P)."""

    integral_rad: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class RollOutput:
    error_P_rad_s: Vec3
    tau_cmd_P_Nm: Vec3  # PI output plus feedforward, before saturation
    rotors: RotorCommand  # allocation of tau_cmd (tau_applied = scale * tau_cmd)


def delay_scaled(gains: RollGains, loop_delay_s: float, ref_delay_s: float, min_scale: float) -> RollGains:
    """The gains for a loop whose round trip (measurement -> command -> rotors) is ``loop_delay_s``.

    A delay T costs the loop omega_c T of phase at its crossover omega_c (~ K_p / J), so above
    ``ref_delay_s`` the crossover is brought down with it: K_p x s, s = ref / T (at least
    ``min_scale``), and K_i x s^2 so that the PI's zero stays as far below the crossover. At
    ``ref_delay_s`` or less the gains are the given ones. (The default gains oscillated at +-4
    rad/s with 50 +- 20 ms each way; scaled, they track 1.5 rad/s within 0.01 rad/s rms.)
    """
    if not (math.isfinite(loop_delay_s) and loop_delay_s > ref_delay_s):
        return gains
    s = max(min_scale, ref_delay_s / loop_delay_s)
    kp, ki = gains.kp_Nm_s_rad, gains.ki_Nm_rad
    return RollGains(
        kp_Nm_s_rad=(kp[0] * s, kp[1] * s, kp[2] * s),
        ki_Nm_rad=(ki[0] * s * s, ki[1] * s * s, ki[2] * s * s),
        integral_limit_Nm=gains.integral_limit_Nm,
    )


def _finite3(name: str, v: Vec3) -> None:
    if len(v) != 3 or not all(math.isfinite(x) for x in v):
        raise RollInputError(f"{name} must be three finite values, got {v}")


def _pi(gains: RollGains, e: Vec3, integral: Vec3) -> Vec3:
    kp, ki = gains.kp_Nm_s_rad, gains.ki_Nm_rad
    return (
        kp[0] * e[0] + ki[0] * integral[0],
        kp[1] * e[1] + ki[1] * integral[1],
        kp[2] * e[2] + ki[2] * integral[2],
    )


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _clamp_integral(gains: RollGains, integral: Vec3) -> Vec3:
    out = []
    for k in range(3):
        ki = gains.ki_Nm_rad[k]
        if ki <= 0.0:
            out.append(0.0)
            continue
        lim = gains.integral_limit_Nm[k] / ki
        out.append(min(lim, max(-lim, integral[k])))
    return (out[0], out[1], out[2])


def roll_step(
    gains: RollGains,
    alloc: PairAllocation,
    state: RollPIState,
    omega_des_P_rad_s: Vec3,
    omega_meas_P_rad_s: Vec3,
    dt_s: float,
    tau_ff_P_Nm: Vec3 = (0.0, 0.0, 0.0),
) -> tuple[RollPIState, RollOutput]:
    """One control step: PI with anti-windup (plus a feedforward torque), then the allocation.

    ``dt_s`` is the time since the previous measurement (vehicle time); it must be finite and
    >= 0, and is capped at ``MAX_DT_S`` for integration. ``tau_ff_P_Nm`` is added to the PI's
    torque (the setpoint ramp's J_c alpha; zero gives the paper's pure PI).
    """
    _finite3("omega_des_P_rad_s", omega_des_P_rad_s)
    _finite3("omega_meas_P_rad_s", omega_meas_P_rad_s)
    _finite3("tau_ff_P_Nm", tau_ff_P_Nm)
    ff = tau_ff_P_Nm
    if not (math.isfinite(dt_s) and dt_s >= 0.0):
        raise RollInputError(f"dt_s must be finite and >= 0, got {dt_s}")
    dt = min(dt_s, MAX_DT_S)
    e = (
        omega_des_P_rad_s[0] - omega_meas_P_rad_s[0],
        omega_des_P_rad_s[1] - omega_meas_P_rad_s[1],
        omega_des_P_rad_s[2] - omega_meas_P_rad_s[2],
    )
    old = state.integral_rad
    trial = _clamp_integral(gains, (old[0] + e[0] * dt, old[1] + e[1] * dt, old[2] + e[2] * dt))
    tau = _add(_pi(gains, e, trial), ff)
    try:
        rotors = allocate(alloc, tau)
    except AllocationError as exc:  # unreachable with finite inputs and gains; kept explicit
        raise RollInputError(str(exc)) from exc
    if rotors.scale < 1.0:
        # Conditional integration: freeze the axes whose error drives the saturated output further.
        kept = tuple(old[k] if e[k] * tau[k] > 0.0 else trial[k] for k in range(3))
        integral: Vec3 = (kept[0], kept[1], kept[2])
        if integral != trial:
            tau = _add(_pi(gains, e, integral), ff)
            rotors = allocate(alloc, tau)
    else:
        integral = trial
    return RollPIState(integral), RollOutput(e, tau, rotors)
