"""Position and velocity loops as PX4's mc_pos_control (PositionControl.cpp), in physical units.

A setpoint has NED position, velocity and acceleration; a NaN component is "not controlled" (the
PX4 trajectory-setpoint convention): position error drives a velocity setpoint that adds to the
velocity feedforward, velocity error (PID) drives an acceleration that adds to the acceleration
feedforward. Then, as PX4's ``_accelerationControl``:

    body_z = normalize(-a_x, -a_y, g)  (tilt limited to tilt_max; the body's z axis in NED)
    F_z = m (a_z - g)                  (NED, negative is up; PX4 uses hover thrust / g for m)
    T = min(F_z / cos(tilt), -T_min)   (collective thrust projected on body_z; negative = up)
    F_sp = body_z T

with vertical priority under the thrust limit, a horizontal margin, and PX4's anti-windup
(vertical: stop integrating into saturation; horizontal: Rundqwist tracking, gain 2 / P).
Gravity g and the mass come from the configuration (Titan's 1.352 m/s^2 by default).

Not in PX4: the air drag the Cobot feels at its estimated velocity is fed forward,

    a_sp += 1/2 C_d rho A(u) |v| v / m,   A(u) = w h |u_x| + 2l h |u_y| + 2l w |u_z|

(u the unit velocity in the heading frame; the box the physics uses, docs/physics.md), scaled by
SIM_DRAG_FF. On Earth this is small; in Titan's air a Cobot climbing at 1.5 m/s feels twice its
weight in drag, more than PX4's integrator (clamped at one weight) can hold, so without it the
climb falls short of MPC_TKO_SPEED and the wound-up integrator overshoots at the top.

``Constraints`` are PX4's per-cycle limits on top of the gains (vehicle_constraints and the
takeoff ramp): an upward speed limit (negative during the ramp's start: a descent setpoint, so
the thrust starts from zero), a thrust floor and a tilt limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .quat import Quat, Vec3, cross, from_dcm_columns, normalized

NAN = float("nan")
NAN3: Vec3 = (NAN, NAN, NAN)


@dataclass(frozen=True, slots=True)
class TrajectorySetpoint:
    """PX4's trajectory setpoint: NaN components are not controlled. Yaw NaN: keep heading."""

    p_ned_m: Vec3 = NAN3
    v_ned_m_s: Vec3 = NAN3
    a_ned_m_s2: Vec3 = NAN3
    yaw_rad: float = NAN
    yawspeed_rad_s: float = NAN


@dataclass(frozen=True, slots=True)
class PositionGains:
    """PX4 MPC_* equivalents. Gains are in acceleration units, so they hold on any world."""

    p_xy: float = 0.95  # MPC_XY_P [1/s]
    p_z: float = 1.0  # MPC_Z_P [1/s]
    vel_p_xy: float = 1.8  # MPC_XY_VEL_P_ACC [1/s]
    vel_i_xy: float = 0.4  # MPC_XY_VEL_I_ACC [1/s^2]
    vel_d_xy: float = 0.2  # MPC_XY_VEL_D_ACC [-]
    vel_p_z: float = 4.0  # MPC_Z_VEL_P_ACC
    vel_i_z: float = 2.0  # MPC_Z_VEL_I_ACC
    vel_d_z: float = 0.0  # MPC_Z_VEL_D_ACC
    vel_max_xy_m_s: float = 12.0  # MPC_XY_VEL_MAX
    vel_max_up_m_s: float = 3.0  # MPC_Z_VEL_MAX_UP
    vel_max_dn_m_s: float = 1.5  # MPC_Z_VEL_MAX_DN
    tilt_max_rad: float = math.radians(45.0)  # MPC_TILTMAX_AIR
    thrust_min_N: float = 0.16  # MPC_THR_MIN x max thrust
    thrust_max_N: float = 32.0  # MPC_THR_MAX x max thrust
    thrust_xy_margin_N: float = 9.6  # MPC_THR_XY_MARG x max thrust
    # 1/2 C_d rho x the box's areas (w h, 2l h, 2l w) x SIM_DRAG_FF [N s^2/m^2]; 0: no drag feedforward
    drag_ff_N_s2_m2: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class Constraints:
    """Limits of this cycle (PX4 vehicle_constraints, takeoff ramp). NaN / inf: the gains' own."""

    speed_up_m_s: float = math.inf  # upward velocity limit (also below the gains'); < 0 asks a descent
    thrust_min_N: float = NAN  # collective thrust floor
    tilt_max_rad: float = NAN


FREE = Constraints()


@dataclass(frozen=True, slots=True)
class PositionState:
    vel_int_m_s2: Vec3 = (0.0, 0.0, 0.0)
    v_prev_ned_m_s: Vec3 | None = None
    v_dot_ned_m_s2: Vec3 = (0.0, 0.0, 0.0)  # low-passed derivative of the velocity estimate


@dataclass(frozen=True, slots=True)
class ThrustAttitude:
    """Output: collective thrust [N] along -z_B and the attitude that points it (q_ned_frd)."""

    thrust_N: float
    q_sp_ned_frd: Quat
    f_sp_ned_N: Vec3


def _add_if_not_nan(a: float, b: float) -> float:
    if math.isnan(a):
        return b
    if math.isnan(b):
        return a
    return a + b


def _zero_if_nan(a: float) -> float:
    return 0.0 if math.isnan(a) else a


def constrain_xy(v0: tuple[float, float], v1: tuple[float, float], vmax: float) -> tuple[float, float]:
    """PX4 ControlMath::constrainXY: |v0 + v1| <= vmax, keeping as much of v0 as possible."""
    sx, sy = v0[0] + v1[0], v0[1] + v1[1]
    if math.hypot(sx, sy) <= vmax:
        return (sx, sy)
    n0 = math.hypot(*v0)
    if n0 >= vmax:
        return (v0[0] / n0 * vmax, v0[1] / n0 * vmax)
    n1 = math.hypot(*v1)
    if n1 < 0.001:
        return (v0[0] / n0 * vmax, v0[1] / n0 * vmax) if n0 > 0.0 else (0.0, 0.0)
    if n0 < 0.001:
        return (v1[0] / n1 * vmax, v1[1] / n1 * vmax)
    u1 = (v1[0] / n1, v1[1] / n1)
    m = u1[0] * v0[0] + u1[1] * v0[1]
    c = v0[0] * v0[0] + v0[1] * v0[1] - vmax * vmax
    s = -m + math.sqrt(max(m * m - c, 0.0))
    return (v0[0] + u1[0] * s, v0[1] + u1[1] * s)


def limit_tilt(body_z: Vec3, tilt_max_rad: float) -> Vec3:
    """PX4 ControlMath::limitTilt against world z (down)."""
    d = min(max(body_z[2], -1.0), 1.0)
    angle = min(math.acos(d), tilt_max_rad)
    rej = (body_z[0], body_z[1], 0.0)
    n = math.hypot(rej[0], rej[1])
    if n < 1e-7:
        rej, n = (1.0, 0.0, 0.0), 1.0
    s = math.sin(angle) / n
    return (rej[0] * s, rej[1] * s, math.cos(angle))


def body_z_to_attitude(body_z: Vec3, yaw_rad: float) -> Quat:
    """PX4 ControlMath::bodyzToAttitude: the attitude with this body z axis and heading."""
    bz = normalized(body_z)
    if bz == (0.0, 0.0, 0.0):
        bz = (0.0, 0.0, 1.0)
    y_c = (-math.sin(yaw_rad), math.cos(yaw_rad), 0.0)
    bx = cross(y_c, bz)
    if bz[2] < 0.0:
        bx = (-bx[0], -bx[1], -bx[2])
    if abs(bz[2]) < 1e-6:
        bx = (0.0, 0.0, 1.0)
    bx = normalized(bx)
    by = cross(bz, bx)
    return from_dcm_columns(bx, by, bz)


def drag_feedforward_m_s2(coeff_N_s2_m2: Vec3, v_ned_m_s: Vec3, yaw_rad: float, mass_kg: float) -> Vec3:
    """The acceleration that cancels the air drag at ``v_ned_m_s`` (NED, along v): module doc.

    ``coeff`` holds 1/2 C_d rho A for the box's front (x), side (y) and top (z) faces; the
    velocity is taken in the heading frame (the Cobot flies near level)."""
    vx, vy, vz = v_ned_m_s
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed < 1e-6 or not math.isfinite(speed):
        return (0.0, 0.0, 0.0)
    c, s = (math.cos(yaw_rad), math.sin(yaw_rad)) if math.isfinite(yaw_rad) else (1.0, 0.0)
    fwd, side = c * vx + s * vy, -s * vx + c * vy
    k = (coeff_N_s2_m2[0] * abs(fwd) + coeff_N_s2_m2[1] * abs(side) + coeff_N_s2_m2[2] * abs(vz)) / mass_kg
    return (k * vx, k * vy, k * vz)


def position_step(
    gains: PositionGains,
    state: PositionState,
    sp: TrajectorySetpoint,
    p_ned_m: Vec3,
    v_ned_m_s: Vec3,
    yaw_sp_rad: float,
    mass_kg: float,
    gravity_m_s2: float,
    dt_s: float,
    limits: Constraints = FREE,
) -> tuple[PositionState, ThrustAttitude]:
    """One position/velocity/acceleration step (PX4 PositionControl::update)."""
    g = gravity_m_s2
    # velocity derivative estimate (PX4 takes it from the EKF's acceleration), 1st-order LPF 5 Hz
    if state.v_prev_ned_m_s is not None and dt_s > 0.0:
        raw = tuple((v_ned_m_s[k] - state.v_prev_ned_m_s[k]) / dt_s for k in range(3))
        a_lp = dt_s / (dt_s + 1.0 / (2.0 * math.pi * 5.0))
        v_dot = tuple(state.v_dot_ned_m_s2[k] + a_lp * (raw[k] - state.v_dot_ned_m_s2[k]) for k in range(3))
    else:
        v_dot = state.v_dot_ned_m_s2
    # position loop
    kp = (gains.p_xy, gains.p_xy, gains.p_z)
    vel_pos = [(sp.p_ned_m[k] - p_ned_m[k]) * kp[k] for k in range(3)]
    vel_sp = [_add_if_not_nan(sp.v_ned_m_s[k], vel_pos[k]) for k in range(3)]
    vp0 = [_zero_if_nan(x) for x in vel_pos]
    if not math.isnan(vel_sp[0]) and not math.isnan(vel_sp[1]):
        vx, vy = constrain_xy(
            (vp0[0], vp0[1]), (vel_sp[0] - vp0[0], vel_sp[1] - vp0[1]), gains.vel_max_xy_m_s
        )
        vel_sp[0], vel_sp[1] = vx, vy
    if not math.isnan(vel_sp[2]):
        up = min(gains.vel_max_up_m_s, limits.speed_up_m_s)
        vel_sp[2] = min(max(vel_sp[2], -up), max(gains.vel_max_dn_m_s, -up))
    # velocity loop
    vi = list(state.vel_int_m_s2)
    vi[2] = min(max(vi[2], -g), g)
    kvp = (gains.vel_p_xy, gains.vel_p_xy, gains.vel_p_z)
    kvi = (gains.vel_i_xy, gains.vel_i_xy, gains.vel_i_z)
    kvd = (gains.vel_d_xy, gains.vel_d_xy, gains.vel_d_z)
    vel_err = [vel_sp[k] - v_ned_m_s[k] for k in range(3)]
    acc_vel = [vel_err[k] * kvp[k] + vi[k] - v_dot[k] * kvd[k] for k in range(3)]
    acc_sp = [sp.a_ned_m_s2[k] for k in range(3)]
    acc_sp = [_add_if_not_nan(acc_sp[k], acc_vel[k]) for k in range(3)]
    acc_sp = [_zero_if_nan(a) for a in acc_sp]
    cd = gains.drag_ff_N_s2_m2
    if cd[0] > 0.0 or cd[1] > 0.0 or cd[2] > 0.0:
        ff = drag_feedforward_m_s2(cd, v_ned_m_s, yaw_sp_rad, mass_kg)
        acc_sp = [acc_sp[0] + ff[0], acc_sp[1] + ff[1], acc_sp[2] + ff[2]]
    # acceleration -> thrust vector (decoupled horizontal and vertical, PX4's default)
    tilt_max = gains.tilt_max_rad if math.isnan(limits.tilt_max_rad) else limits.tilt_max_rad
    t_max = gains.thrust_max_N
    t_min = gains.thrust_min_N if math.isnan(limits.thrust_min_N) else limits.thrust_min_N
    bz = normalized((-acc_sp[0], -acc_sp[1], g))
    bz = limit_tilt(bz, tilt_max)
    f_ned_z = mass_kg * (acc_sp[2] - g)
    cos_tilt = bz[2]
    collective = min(f_ned_z / cos_tilt, -t_min)
    thr = [bz[0] * collective, bz[1] * collective, bz[2] * collective]
    if (thr[2] >= -t_min and vel_err[2] >= 0.0) or (thr[2] <= -t_max and vel_err[2] <= 0.0):
        vel_err[2] = 0.0
    # vertical priority, horizontal margin
    txy = math.hypot(thr[0], thr[1])
    alloc_h = min(txy, gains.thrust_xy_margin_N)
    tz_max2 = t_max * t_max - alloc_h * alloc_h
    thr[2] = max(thr[2], -math.sqrt(max(tz_max2, 0.0)))
    txy_max2 = t_max * t_max - thr[2] * thr[2]
    txy_max = math.sqrt(txy_max2) if txy_max2 > 0.0 else 0.0
    if txy > txy_max and txy > 0.0:
        thr[0], thr[1] = thr[0] / txy * txy_max, thr[1] / txy * txy_max
    # horizontal tracking anti-windup
    acc_prod = (thr[0] / mass_kg, thr[1] / mass_kg)
    arw = 2.0 / gains.vel_p_xy if gains.vel_p_xy > 0.0 else 0.0
    if acc_sp[0] ** 2 + acc_sp[1] ** 2 > acc_prod[0] ** 2 + acc_prod[1] ** 2:
        lim_xy = acc_prod
    else:
        lim_xy = (acc_sp[0], acc_sp[1])
    vel_err[0] -= arw * (acc_sp[0] - lim_xy[0])
    vel_err[1] -= arw * (acc_sp[1] - lim_xy[1])
    vel_err = [_zero_if_nan(e) for e in vel_err]
    vi = [vi[k] + vel_err[k] * kvi[k] * dt_s for k in range(3)]
    thrust_N = math.sqrt(thr[0] ** 2 + thr[1] ** 2 + thr[2] ** 2)
    # thr points up (negative z); the body's z axis (down) points the other way (PX4 thrustToAttitude)
    body_z = normalized((-thr[0], -thr[1], -thr[2])) if thrust_N > 1e-9 else (0.0, 0.0, 1.0)
    q_sp = body_z_to_attitude(body_z, yaw_sp_rad)
    new_state = PositionState(
        vel_int_m_s2=(vi[0], vi[1], vi[2]),
        v_prev_ned_m_s=v_ned_m_s,
        v_dot_ned_m_s2=(v_dot[0], v_dot[1], v_dot[2]),
    )
    return new_state, ThrustAttitude(thrust_N, q_sp, (thr[0], thr[1], thr[2]))
