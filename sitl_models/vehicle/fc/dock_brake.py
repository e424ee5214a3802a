"""The docked vehicle's own brake: when its direct motor commands stop, it holds the pair's roll.

The companion drives a docked Cobot's rotors directly (SHAPESHIFTER_MOTOR_COMMAND). When those
commands stop for SIM_MOTOR_TO (the companion died, its link is cut) while the Cobot is docked
and armed, the vehicle does not let the pair roll on with its rotors at zero (it coasted 14.8 s
and 1.9 m on flat Titan from 1.5 rad/s, and would roll down any slope steeper than its rolling
resistance): it brakes the roll with its own rotors, as PX4's rate controller would with a
pitch-rate setpoint slewed to zero and no collective thrust.

The pair rolls about its own axis, which is every docked Cobot's body y axis (the top's is
-y_P, the base's +y_P: each brakes its own y rate, and the two add). The law, per vehicle tick:

* the rate setpoint starts at the measured rate and is slewed to zero at ``accel_rad_s2``
  (SIM_DOCK_BRK_A), then held at zero; ``e = w_sp - w`` (filtered gyro, body y);
* ``tau = P e + I integral(e dt)`` (SIM_DOCK_BRK_P, SIM_DOCK_BRK_I), the integral clamped to the
  largest torque the vehicle can give (it holds the pair on a slope);
* the torque is about the **contact line**, not the Cobot's centre: a rotor at x_i (body) with
  thrust f along -z_B gives ``f (x_i + l u_x)`` about the line where the cylinder of radius l
  touches the ground (u = the world's up in the body frame, from the attitude estimate): once
  the pair has rolled a quarter turn the thrust's moment about that line outweighs its arm.
  The torque goes on the two rotors on one side (front or rear pair: opposite spins, so no yaw;
  opposite y, so no roll torque) whose arm ``x_i + l u_x`` has the torque's sign and is the
  longest; their force is capped at ``max_force_N`` (SIM_DOCK_BRK_F x the Cobot's weight), so
  one Cobot alone never lifts the pair (twice its weight). With both Cobots braking the two
  opposite thrusts cancel largely, as the companion's allocation does with f_cmd = 0.
* at rest (|w| < ``rest_rate_rad_s`` for ``rest_time_s``) the rotors stop and the integral is
  cleared: the ground holds the pair on flat ground. If it then moves again (|w| > 2
  ``rest_rate_rad_s``: a slope steeper than its rolling resistance holds), it is braked again
  from where it is and from then on **held** with the PI (the integral takes the slope); the
  rotors stop then only while the torque asked is below ``deadband_Nm`` (SIM_DOCK_BRK_DB).

Limits: each vehicle brakes on its own gyro, whose bias (about 2 mrad/s in the SITL) it does not
know; two vehicles holding a slope then creep at most at that bias (0.4 mm/s with l = 0.2 m)
and their integrals drift apart within the clamp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]
ZERO4: Vec4 = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class DockBrakeGains:
    p_Nm_s_rad: float
    i_Nm_rad: float
    accel_rad_s2: float
    max_force_N: float  # both rotors together
    deadband_Nm: float
    radius_m: float  # l: the contact line is l below the pair's axis
    k_t: float  # f = k_t n^2
    rotor_x_m: Vec4  # each rotor's x in the body frame (PX4 order)
    rest_rate_rad_s: float = 0.03
    rest_time_s: float = 0.5


@dataclass(frozen=True, slots=True)
class DockBrakeState:
    omega_sp_rad_s: float  # the slewed setpoint
    integral_rad: float = 0.0
    rest_s: float = 0.0  # time at rest so far
    idle: bool = False  # at rest, rotors stopped
    holding: bool = False  # it moved again after a stop: hold it from now on


@dataclass(frozen=True, slots=True)
class DockBrakeOutput:
    rotor_speed_rad_s: Vec4
    tau_cmd_Nm: float  # asked (about the contact line, body y)
    tau_Nm: float  # given


def dock_brake_start(omega_y_B_rad_s: float) -> DockBrakeState:
    """The brake's state when the motor-command timeout fires: slew from where the pair is."""
    return DockBrakeState(omega_sp_rad_s=omega_y_B_rad_s)


def _toward_zero(x: float, step: float) -> float:
    return max(0.0, x - step) if x > 0.0 else min(0.0, x + step)


def dock_brake_step(
    g: DockBrakeGains, s: DockBrakeState, omega_y_B_rad_s: float, up_B: Vec3, dt_s: float
) -> tuple[DockBrakeState, DockBrakeOutput]:
    """One tick: the rate error about body y -> torque about the contact line -> two rotors."""
    w = omega_y_B_rad_s
    rest_s = s.rest_s + dt_s if abs(w) < g.rest_rate_rad_s else 0.0
    idle, holding = s.idle, s.holding
    sp = s.omega_sp_rad_s
    if idle and abs(w) > 2.0 * g.rest_rate_rad_s:
        idle, holding, sp = False, True, w  # moving again without torque: brake, then hold
    sp = _toward_zero(sp, g.accel_rad_s2 * dt_s)
    e = sp - w
    arms = [x + g.radius_m * up_B[0] for x in g.rotor_x_m]
    tau_max = g.max_force_N * max(abs(a) for a in arms)
    i_lim = tau_max / g.i_Nm_rad if g.i_Nm_rad > 0.0 else 0.0
    integral = max(-i_lim, min(i_lim, s.integral_rad + e * dt_s)) if g.i_Nm_rad > 0.0 else 0.0
    tau_cmd = g.p_Nm_s_rad * e + g.i_Nm_rad * integral
    if rest_s >= g.rest_time_s and (not holding or abs(tau_cmd) < g.deadband_Nm):
        if not idle and not holding:
            integral = 0.0  # the first stop: the ground holds it, nothing to keep
        idle = True
    if idle:
        state = DockBrakeState(sp, integral if not holding else s.integral_rad, rest_s, True, holding)
        return state, DockBrakeOutput(ZERO4, tau_cmd, 0.0)
    # The side (front or rear pair) whose arm about the contact line has the torque's sign and is
    # the longest; no side at all only if the torque is zero.
    sign = 1.0 if tau_cmd >= 0.0 else -1.0
    best = max(range(4), key=lambda k: sign * arms[k])
    arm = arms[best]
    if sign * arm <= 0.0 or tau_cmd == 0.0:
        return DockBrakeState(sp, integral, rest_s, False, holding), DockBrakeOutput(ZERO4, tau_cmd, 0.0)
    force = min(abs(tau_cmd) / abs(arm), g.max_force_N)  # both rotors of that side together
    if force >= g.max_force_N and e * tau_cmd > 0.0:
        integral = s.integral_rad  # saturated: do not wind up further
    n = math.sqrt(0.5 * force / g.k_t)
    side = [k for k in range(4) if math.isclose(g.rotor_x_m[k], g.rotor_x_m[best])]
    speeds = tuple(n if k in side else 0.0 for k in range(4))
    out = DockBrakeOutput((speeds[0], speeds[1], speeds[2], speeds[3]), tau_cmd, sign * force * abs(arm))
    return DockBrakeState(sp, integral, rest_s, False, holding), out
