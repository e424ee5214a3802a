"""The top Cobot's path to its approach point: a moving setpoint with its speed fed forward.

A position setpoint that jumps far (the docking's approach point is 1-2 m from where the top
hovers) saturates the vehicle's loops on Titan: descending at MPC_Z_VEL_MAX_DN asks for more
downward acceleration than g, the collective sits at the thrust floor and leaves no horizontal
thrust, PX4's horizontal tracking anti-windup then winds the velocity integrator (to 0.3 m/s^2,
away from the target, measured), and the position loop's slowest pole, the integrator's (-0.22 1/s with PX4's
MPC_XY_P 0.95, MPC_XY_VEL_P_ACC 1.8, MPC_XY_VEL_I_ACC 0.4: s^3 + Kv s^2 + (Ki + Kv Kp) s + Ki Kp),
then drains that for 10 s and more: the top creeps over its last 10-15 cm at 1-2 cm/s. PX4's own
flight tasks never jump: they move the setpoint along a speed- and acceleration-limited path and
feed its velocity forward, which is what this does for offboard.

``approach_step`` moves the reference along the straight line to the target at a trapezoidal
speed: up at ``accel`` to ``speed``, and down so as to stop at the target
(``min(speed, sqrt(2 accel d))``, d the distance left). The target may move from one step to the
next (it comes from both Cobots' estimates); once the reference has reached it, it follows the
target with no feedforward (``arrived``). Pure: no clock, no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class ApproachReference:
    """The setpoint (local NED) and its velocity feedforward; ``arrived``: it is the target."""

    p_ned_m: Vec3
    v_ned_m_s: Vec3 = ZERO3
    arrived: bool = False


def approach_step(
    ref: ApproachReference, target_ned_m: Vec3, speed_m_s: float, accel_m_s2: float, dt_s: float
) -> ApproachReference:
    """The reference ``dt_s`` later on its way to ``target_ned_m`` (module doc)."""
    if speed_m_s <= 0.0 or accel_m_s2 <= 0.0:
        raise ValueError(f"approach speed and acceleration must be > 0, got {speed_m_s}, {accel_m_s2}")
    if ref.arrived:
        return ApproachReference(target_ned_m, ZERO3, True)
    p = ref.p_ned_m
    d = (target_ned_m[0] - p[0], target_ned_m[1] - p[1], target_ned_m[2] - p[2])
    dist = math.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    v_now = math.sqrt(sum(v * v for v in ref.v_ned_m_s))
    speed = min(speed_m_s, math.sqrt(2.0 * accel_m_s2 * dist), v_now + accel_m_s2 * dt_s)
    step = speed * dt_s
    if dist < 1e-6 or step >= dist:
        return ApproachReference(target_ned_m, ZERO3, True)
    u = (d[0] / dist, d[1] / dist, d[2] / dist)
    return ApproachReference(
        (p[0] + u[0] * step, p[1] + u[1] * step, p[2] + u[2] * step),
        (u[0] * speed, u[1] * speed, u[2] * speed),
    )
