"""Offboard setpoint messages -> controller setpoints, with PX4's type_mask and frame rules.

SET_POSITION_TARGET_LOCAL_NED: type_mask bits 1,2,4 ignore x,y,z; 8,16,32 vx,vy,vz;
64,128,256 afx,afy,afz; 512 "force" (not supported: refused, as PX4); 1024 ignore yaw;
2048 ignore yaw rate. An ignored component becomes NaN, "not controlled", so position with
velocity is position control with a velocity feedforward (PX4's trajectory setpoint). Frames:
LOCAL_NED, LOCAL_OFFSET_NED (position relative to the current one), BODY_NED and BODY_FRD
(velocity/acceleration rotated by the current heading), BODY_OFFSET_NED (position offset rotated by
the heading). SET_ATTITUDE_TARGET: the attitude (unless bit 128) or the body rates (bits 1,2,4),
with ``thrust`` as collective thrust normalised to the Cobot's maximum (PX4); bit 64 (throttle
ignore) and bit 32 (3D thrust) are refused.

A setpoint with a non-finite or out-of-range value in a field it uses is refused as a whole
(``Refused`` with the reason): it does not refresh the offboard timeout, so a stream of bad
setpoints fails safe the same way as no stream.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc.cascade import AttitudeSetpoint, RateSetpoint
from sitl_models.vehicle.fc.position_control import NAN, TrajectorySetpoint
from sitl_models.vehicle.fc.quat import Vec3, q_normalized

MAX_POSITION_M = 1.0e6
MAX_VELOCITY_M_S = 100.0
MAX_ACCEL_M_S2 = 100.0
MAX_RATE_RAD_S = 50.0

F_LOCAL_NED = mavlink.MAV_FRAME_LOCAL_NED
F_LOCAL_OFFSET_NED = mavlink.MAV_FRAME_LOCAL_OFFSET_NED
F_BODY_NED = mavlink.MAV_FRAME_BODY_NED
F_BODY_OFFSET_NED = mavlink.MAV_FRAME_BODY_OFFSET_NED
F_BODY_FRD = mavlink.MAV_FRAME_BODY_FRD


@dataclass(frozen=True, slots=True)
class Refused:
    reason: str


def _group(
    vals: tuple[float, float, float], mask: int, bits: tuple[int, int, int], limit: float, what: str
) -> Vec3 | Refused:
    out = []
    for v, b in zip(vals, bits, strict=True):
        if mask & b:
            out.append(NAN)
            continue
        if not math.isfinite(v):
            return Refused(f"{what} is not finite ({v})")
        if abs(v) > limit:
            return Refused(f"{what} {v:g} out of range (|x| <= {limit:g})")
        out.append(float(v))
    return (out[0], out[1], out[2])


def _rot_yaw(v: Vec3, yaw: float) -> Vec3:
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def _add(a: Vec3, b: Vec3) -> Vec3:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def position_target(msg: Any, p_ned_m: Vec3, yaw_rad: float) -> TrajectorySetpoint | Refused:
    """SET_POSITION_TARGET_LOCAL_NED -> a trajectory setpoint in NED, or why not."""
    mask = int(msg.type_mask)
    frame = int(msg.coordinate_frame)
    if frame not in (F_LOCAL_NED, F_LOCAL_OFFSET_NED, F_BODY_NED, F_BODY_OFFSET_NED, F_BODY_FRD):
        return Refused(f"coordinate frame {frame} not supported")
    if mask & 512:
        return Refused("force setpoints (type_mask bit 512) not supported")
    p = _group((msg.x, msg.y, msg.z), mask, (1, 2, 4), MAX_POSITION_M, "position")
    if isinstance(p, Refused):
        return p
    v = _group((msg.vx, msg.vy, msg.vz), mask, (8, 16, 32), MAX_VELOCITY_M_S, "velocity")
    if isinstance(v, Refused):
        return v
    a = _group((msg.afx, msg.afy, msg.afz), mask, (64, 128, 256), MAX_ACCEL_M_S2, "acceleration")
    if isinstance(a, Refused):
        return a
    if all(math.isnan(x) for x in (*p, *v, *a)):
        return Refused("type_mask ignores position, velocity and acceleration")
    yaw = NAN
    if not mask & 1024:
        if not math.isfinite(msg.yaw):
            return Refused(f"yaw is not finite ({msg.yaw})")
        yaw = float(msg.yaw)
    yaw_rate = NAN
    if not mask & 2048:
        if not math.isfinite(msg.yaw_rate) or abs(msg.yaw_rate) > MAX_RATE_RAD_S:
            return Refused(f"yaw rate {msg.yaw_rate} not finite or out of range")
        yaw_rate = float(msg.yaw_rate)
    if frame == F_LOCAL_OFFSET_NED:
        p = _add(p, p_ned_m)
    elif frame in (F_BODY_NED, F_BODY_FRD):
        v, a = _rot_yaw(v, yaw_rad), _rot_yaw(a, yaw_rad)
        if math.isfinite(yaw):
            yaw = yaw_rad + yaw
    elif frame == F_BODY_OFFSET_NED:
        p = _add(_rot_yaw(p, yaw_rad), p_ned_m)
        v, a = _rot_yaw(v, yaw_rad), _rot_yaw(a, yaw_rad)
        if math.isfinite(yaw):
            yaw = yaw_rad + yaw
    return TrajectorySetpoint(p_ned_m=p, v_ned_m_s=v, a_ned_m_s2=a, yaw_rad=yaw, yawspeed_rad_s=yaw_rate)


def attitude_target(msg: Any, max_thrust_N: float) -> AttitudeSetpoint | RateSetpoint | Refused:
    """SET_ATTITUDE_TARGET -> attitude or rate setpoint with collective thrust in N, or why not."""
    mask = int(msg.type_mask)
    if mask & 64:
        return Refused("throttle ignore (type_mask bit 64) not supported")
    if mask & 32:
        return Refused("3D thrust_body (type_mask bit 32) not supported")
    thrust = float(msg.thrust)
    if not math.isfinite(thrust) or not 0.0 <= thrust <= 1.0:
        return Refused(f"thrust {thrust} outside [0, 1]")
    rates = (msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate)
    for k, r in enumerate(rates):
        if not mask & (1 << k) and (not math.isfinite(r) or abs(r) > MAX_RATE_RAD_S):
            return Refused(f"body rate {r} not finite or out of range")
    if not mask & 128:
        q = tuple(float(x) for x in msg.q)
        if not all(math.isfinite(x) for x in q):
            return Refused("attitude quaternion is not finite")
        n = math.sqrt(sum(x * x for x in q))
        if abs(n - 1.0) > 0.1:
            return Refused(f"attitude quaternion norm {n:.3f} is not 1")
        yaw_ff = 0.0 if mask & 4 else float(rates[2])
        return AttitudeSetpoint(q_normalized((q[0], q[1], q[2], q[3])), thrust * max_thrust_N, yaw_ff)
    if mask & 7 == 7:
        return Refused("type_mask ignores attitude and all body rates")
    omega = tuple(0.0 if mask & (1 << k) else float(rates[k]) for k in range(3))
    return RateSetpoint((omega[0], omega[1], omega[2]), thrust * max_thrust_N)
