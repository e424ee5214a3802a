"""MAV_CMD_DO_ORBIT flown as PX4's FlightTaskOrbit (``flight_mode_manager/tasks/Orbit``), pure.

Command: param1 radius [m] (its sign the direction: > 0 clockwise seen from above; clipped to
[``RADIUS_MIN_M``, ``RADIUS_MAX_M``]; NaN keeps it), param2 tangential speed [m/s] (NaN keeps
it, 1 m/s at first), param3 ORBIT_YAW_BEHAVIOUR (NaN keeps it, 0 at first), param5/6 the
centre (NaN: ``radius`` south of the vehicle, as PX4's activate puts it, so the vehicle starts on
the circle), param7 the altitude AMSL (NaN: the current one). The speed must stay below
MPC_XY_VEL_MAX and v^2 < a r with a = MPC_ACC_HOR (PX4's checkAcceleration); a radius that is too
small for the speed lowers the speed to sqrt(a r) (setRadius: "small radius is more important").

Flying: first the approach, straight to the closest point of the circle at MPC_XY_CRUISE, heading
toward it; then around at the speed: velocity tangent plus the radial error, centripetal
acceleration v^2 / r fed forward, the altitude held; yaw front to the centre (0, with the yaw rate
v / r fed forward), the initial heading (1), uncontrolled (2) or tangent (3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from sitl_models.vehicle.fc.quat import Vec3

RADIUS_MIN_M = 1.0
RADIUS_MAX_M = 1000.0  # MC_ORBIT_RAD_MAX
APPROACH_TOL_M = 0.1
HOLD_FRONT_TO_CENTER, HOLD_INITIAL_HEADING, UNCONTROLLED, HOLD_FRONT_TANGENT = 0, 1, 2, 3


@dataclass(frozen=True, slots=True)
class Orbit:
    center_ne_m: tuple[float, float]
    radius_m: float
    speed_m_s: float  # signed: > 0 clockwise
    yaw_behaviour: int
    z_ned_m: float
    initial_yaw_rad: float
    approach: bool = True


@dataclass(frozen=True, slots=True)
class OrbitSetpoint:
    """Velocity control around the circle (position NaN horizontally), or the approach target."""

    approach_target_ned_m: Vec3 | None
    v_ne_m_s: tuple[float, float]
    a_ne_m_s2: tuple[float, float]
    z_ned_m: float
    yaw_rad: float
    yawspeed_rad_s: float


def command(
    prev: Orbit | None,
    radius: float,
    speed: float,
    yaw_behaviour: float,
    center_ne_m: tuple[float, float] | None,
    z_ned_m: float | None,
    p_ned_m: Vec3,
    yaw_rad: float,
    v_max_m_s: float,
    a_max_m_s2: float,
) -> Orbit | str:
    """The orbit a DO_ORBIT asks for (applyCommandParameters), or why it is refused."""
    r = prev.radius_m if prev is not None else RADIUS_MIN_M
    v = abs(prev.speed_m_s) if prev is not None else 1.0
    clockwise = prev.speed_m_s > 0.0 if prev is not None else True
    if math.isfinite(radius):
        clockwise = radius > 0.0
        r = min(max(abs(radius), RADIUS_MIN_M), RADIUS_MAX_M)
        if v * v >= a_max_m_s2 * r:
            v = math.sqrt(a_max_m_s2 * r) * 0.999
    if math.isfinite(speed):
        if abs(speed) >= v_max_m_s or speed * speed >= a_max_m_s2 * r:
            return (
                f"Orbit: {abs(speed):g} m/s is too fast for a {r:g} m radius "
                f"(below {min(v_max_m_s, math.sqrt(a_max_m_s2 * r)):.2f} m/s)"
            )
        v = abs(speed)
    behaviour = prev.yaw_behaviour if prev is not None else HOLD_FRONT_TO_CENTER
    if math.isfinite(yaw_behaviour):
        behaviour = int(yaw_behaviour)
    if center_ne_m is None:
        center_ne_m = prev.center_ne_m if prev is not None else (p_ned_m[0] - r, p_ned_m[1])
    z = z_ned_m if z_ned_m is not None else (prev.z_ned_m if prev is not None else p_ned_m[2])
    return Orbit(center_ne_m, r, v if clockwise else -v, behaviour, z, yaw_rad, approach=True)


def step(o: Orbit, p_ned_m: Vec3, approach_done: bool) -> tuple[Orbit, OrbitSetpoint]:
    """This tick's setpoint; ``approach_done``: the approach reference has reached its target."""
    dn, de = p_ned_m[0] - o.center_ne_m[0], p_ned_m[1] - o.center_ne_m[1]
    dist = math.hypot(dn, de)
    un, ue = (dn / dist, de / dist) if dist > 1e-6 else (1.0, 0.0)
    if o.approach and approach_done:
        o = replace(o, approach=False)
    if o.approach:
        target = (o.center_ne_m[0] + un * o.radius_m, o.center_ne_m[1] + ue * o.radius_m, o.z_ned_m)
        yaw = (
            math.atan2(target[1] - p_ned_m[1], target[0] - p_ned_m[0])
            if abs(dist - o.radius_m) > 0.5
            else math.nan
        )
        return o, OrbitSetpoint(target, (0.0, 0.0), (0.0, 0.0), o.z_ned_m, yaw, math.nan)
    v, r = o.speed_m_s, o.radius_m
    err = r - dist
    vn, ve = -ue * v + err * un, un * v + err * ue
    an, ae = -un * v * v / r, -ue * v * v / r
    if o.yaw_behaviour == HOLD_INITIAL_HEADING:
        yaw, yawspeed = o.initial_yaw_rad, math.nan
    elif o.yaw_behaviour == UNCONTROLLED:
        yaw, yawspeed = math.nan, math.nan
    elif o.yaw_behaviour == HOLD_FRONT_TANGENT:
        s = 1.0 if v > 0 else -1.0
        yaw, yawspeed = math.atan2(s * dn, -s * de), v / r
    else:
        yaw, yawspeed = math.atan2(-de, -dn), v / r
    return o, OrbitSetpoint(None, (vn, ve), (an, ae), o.z_ned_m, yaw, yawspeed)
