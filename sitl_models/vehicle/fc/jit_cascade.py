"""The cascade compiled: position -> velocity -> attitude -> rate -> mixer on one Cobot's row.

Twins of ``position_control.position_step``, ``attitude_control.attitude_rate_sp``,
``rate_control.rate_step``, ``mixer.allocate`` and ``cascade.control_step`` (whose
docstrings hold the equations and PX4's names), written on scalar floats so that numba compiles
them: the same operations in the same order, so they give the Python functions' numbers
(``tests/test_fc_equivalence.py`` checks both on random states). ``control_step`` reads the sensed
values, the setpoint, this tick's constraints and the land flag from the row ``r`` (columns in
``fc.layout``), the gains from ``k``, and writes the cascade's state and outputs back into ``r``.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .jit import jit
from .jit_quat import (
    cross,
    from_dcm_columns,
    from_two_vectors,
    normalized,
    q_canonical,
    q_mul,
    rotate,
    yaw_of,
)

Arr = NDArray[np.float64]
V3 = tuple[float, float, float]

_I_FADE_RAD_S = math.radians(400.0)
_VDOT_TAU_S = 1.0 / (2.0 * math.pi * 5.0)


@jit
def _add_if_not_nan(a: float, b: float) -> float:
    if math.isnan(a):
        return b
    if math.isnan(b):
        return a
    return a + b


@jit
def _zero_if_nan(a: float) -> float:
    return 0.0 if math.isnan(a) else a


@jit
def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


@jit
def constrain_xy(v0x: float, v0y: float, v1x: float, v1y: float, vmax: float) -> tuple[float, float]:
    """position_control.constrain_xy."""
    sx, sy = v0x + v1x, v0y + v1y
    if math.hypot(sx, sy) <= vmax:
        return (sx, sy)
    n0 = math.hypot(v0x, v0y)
    if n0 >= vmax:
        return (v0x / n0 * vmax, v0y / n0 * vmax)
    n1 = math.hypot(v1x, v1y)
    if n1 < 0.001:
        if n0 > 0.0:
            return (v0x / n0 * vmax, v0y / n0 * vmax)
        return (0.0, 0.0)
    if n0 < 0.001:
        return (v1x / n1 * vmax, v1y / n1 * vmax)
    u1x, u1y = v1x / n1, v1y / n1
    m = u1x * v0x + u1y * v0y
    c = v0x * v0x + v0y * v0y - vmax * vmax
    s = -m + math.sqrt(max(m * m - c, 0.0))
    return (v0x + u1x * s, v0y + u1y * s)


@jit
def limit_tilt(bx: float, by: float, bz: float, tilt_max_rad: float) -> V3:
    """position_control.limit_tilt."""
    d = min(max(bz, -1.0), 1.0)
    angle = min(math.acos(d), tilt_max_rad)
    rx, ry = bx, by
    n = math.hypot(rx, ry)
    if n < 1e-7:
        rx, ry, n = 1.0, 0.0, 1.0
    s = math.sin(angle) / n
    return (rx * s, ry * s, math.cos(angle))


@jit
def body_z_to_attitude(zx: float, zy: float, zz: float, yaw_rad: float) -> tuple[float, float, float, float]:
    """position_control.body_z_to_attitude."""
    bzx, bzy, bzz = normalized(zx, zy, zz)
    if bzx == 0.0 and bzy == 0.0 and bzz == 0.0:
        bzz = 1.0
    bxx, bxy, bxz = cross(-math.sin(yaw_rad), math.cos(yaw_rad), 0.0, bzx, bzy, bzz)
    if bzz < 0.0:
        bxx, bxy, bxz = -bxx, -bxy, -bxz
    if abs(bzz) < 1e-6:
        bxx, bxy, bxz = 0.0, 0.0, 1.0
    bxx, bxy, bxz = normalized(bxx, bxy, bxz)
    byx, byy, byz = cross(bzx, bzy, bzz, bxx, bxy, bxz)
    return from_dcm_columns(bxx, bxy, bxz, byx, byy, byz, bzx, bzy, bzz)


@jit
def drag_feedforward(k: Arr, vx: float, vy: float, vz: float, yaw_rad: float, mass_kg: float) -> V3:
    """position_control.drag_feedforward_m_s2 with the coefficients K_DRAG_FF."""
    speed = math.sqrt(vx * vx + vy * vy + vz * vz)
    if speed < 1e-6 or not math.isfinite(speed):
        return (0.0, 0.0, 0.0)
    c, s = 1.0, 0.0
    if math.isfinite(yaw_rad):
        c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    fwd, side = c * vx + s * vy, -s * vx + c * vy
    cd = L.K_DRAG_FF
    f = (k[cd] * abs(fwd) + k[cd + 1] * abs(side) + k[cd + 2] * abs(vz)) / mass_kg
    return (f * vx, f * vy, f * vz)


@jit
def position_step(r: Arr, k: Arr, yaw_sp_rad: float, dt_s: float) -> tuple[float, float, float, float, float]:
    """position_control.position_step: updates the row's X_VEL_INT, X_V_PREV, X_V_DOT and returns
    (thrust_N, q_sp). Setpoint from SP (trajectory), constraints C_CON_*, estimate S_P / S_V."""
    g = k[L.K_GRAV]
    mass = k[L.K_MASS]
    vx, vy, vz = r[L.S_V], r[L.S_V + 1], r[L.S_V + 2]
    v = (vx, vy, vz)
    vd = (r[L.X_V_DOT], r[L.X_V_DOT + 1], r[L.X_V_DOT + 2])
    if r[L.X_V_PREV_OK] != 0.0 and dt_s > 0.0:
        a_lp = dt_s / (dt_s + _VDOT_TAU_S)
        vd = (
            vd[0] + a_lp * ((vx - r[L.X_V_PREV]) / dt_s - vd[0]),
            vd[1] + a_lp * ((vy - r[L.X_V_PREV + 1]) / dt_s - vd[1]),
            vd[2] + a_lp * ((vz - r[L.X_V_PREV + 2]) / dt_s - vd[2]),
        )
    sp = L.SP
    kp = (k[L.K_P_XY], k[L.K_P_XY], k[L.K_P_Z])
    vel_pos = [(r[sp + j] - r[L.S_P + j]) * kp[j] for j in range(3)]
    vel_sp = [_add_if_not_nan(r[sp + 3 + j], vel_pos[j]) for j in range(3)]
    vp0 = [_zero_if_nan(x) for x in vel_pos]
    if not math.isnan(vel_sp[0]) and not math.isnan(vel_sp[1]):
        vel_sp[0], vel_sp[1] = constrain_xy(
            vp0[0], vp0[1], vel_sp[0] - vp0[0], vel_sp[1] - vp0[1], k[L.K_VEL_MAX_XY]
        )
    if not math.isnan(vel_sp[2]):
        up = min(k[L.K_VEL_MAX_UP], r[L.C_CON_UP])
        vel_sp[2] = min(max(vel_sp[2], -up), max(k[L.K_VEL_MAX_DN], -up))
    vi = [r[L.X_VEL_INT], r[L.X_VEL_INT + 1], min(max(r[L.X_VEL_INT + 2], -g), g)]
    kvp = (k[L.K_VEL_P_XY], k[L.K_VEL_P_XY], k[L.K_VEL_P_Z])
    kvi = (k[L.K_VEL_I_XY], k[L.K_VEL_I_XY], k[L.K_VEL_I_Z])
    kvd = (k[L.K_VEL_D_XY], k[L.K_VEL_D_XY], k[L.K_VEL_D_Z])
    vel_err = [vel_sp[j] - v[j] for j in range(3)]
    acc_sp = [
        _zero_if_nan(_add_if_not_nan(r[sp + 6 + j], vel_err[j] * kvp[j] + vi[j] - vd[j] * kvd[j]))
        for j in range(3)
    ]
    if k[L.K_DRAG_FF] > 0.0 or k[L.K_DRAG_FF + 1] > 0.0 or k[L.K_DRAG_FF + 2] > 0.0:
        ff = drag_feedforward(k, vx, vy, vz, yaw_sp_rad, mass)
        acc_sp = [acc_sp[0] + ff[0], acc_sp[1] + ff[1], acc_sp[2] + ff[2]]
    tilt_max = k[L.K_TILT_MAX] if math.isnan(r[L.C_CON_TILT]) else r[L.C_CON_TILT]
    t_max = k[L.K_THR_MAX]
    t_min = k[L.K_THR_MIN] if math.isnan(r[L.C_CON_TMIN]) else r[L.C_CON_TMIN]
    nbx, nby, nbz = normalized(-acc_sp[0], -acc_sp[1], g)
    bx, by, bz = limit_tilt(nbx, nby, nbz, tilt_max)
    collective = min(mass * (acc_sp[2] - g) / bz, -t_min)
    thr = [bx * collective, by * collective, bz * collective]
    if (thr[2] >= -t_min and vel_err[2] >= 0.0) or (thr[2] <= -t_max and vel_err[2] <= 0.0):
        vel_err[2] = 0.0
    txy = math.hypot(thr[0], thr[1])
    alloc_h = min(txy, k[L.K_THR_XY_MARG])
    thr[2] = max(thr[2], -math.sqrt(max(t_max * t_max - alloc_h * alloc_h, 0.0)))
    txy_max2 = t_max * t_max - thr[2] * thr[2]
    txy_max = math.sqrt(txy_max2) if txy_max2 > 0.0 else 0.0
    if txy > txy_max and txy > 0.0:
        thr[0], thr[1] = thr[0] / txy * txy_max, thr[1] / txy * txy_max
    apx, apy = thr[0] / mass, thr[1] / mass
    arw = 2.0 / k[L.K_VEL_P_XY] if k[L.K_VEL_P_XY] > 0.0 else 0.0
    if acc_sp[0] ** 2 + acc_sp[1] ** 2 > apx**2 + apy**2:
        lim_x, lim_y = apx, apy
    else:
        lim_x, lim_y = acc_sp[0], acc_sp[1]
    vel_err[0] -= arw * (acc_sp[0] - lim_x)
    vel_err[1] -= arw * (acc_sp[1] - lim_y)
    for j in range(3):
        r[L.X_VEL_INT + j] = vi[j] + _zero_if_nan(vel_err[j]) * kvi[j] * dt_s
        r[L.X_V_PREV + j] = v[j]
        r[L.X_V_DOT + j] = vd[j]
    r[L.X_V_PREV_OK] = 1.0
    thrust = math.sqrt(thr[0] ** 2 + thr[1] ** 2 + thr[2] ** 2)
    zx, zy, zz = 0.0, 0.0, 1.0
    if thrust > 1e-9:
        zx, zy, zz = normalized(-thr[0], -thr[1], -thr[2])
    qw, qx, qy, qz = body_z_to_attitude(zx, zy, zz, yaw_sp_rad)
    return thrust, qw, qx, qy, qz


@jit
def attitude_rate_sp(
    k: Arr, q: tuple[float, float, float, float], qd: tuple[float, float, float, float], yaw_ff: float
) -> V3:
    """attitude_control.attitude_rate_sp (gains K_ATT_P, K_RATE_MAX)."""
    e_z = rotate(q[0], q[1], q[2], q[3], 0.0, 0.0, 1.0)
    e_z_d = rotate(qd[0], qd[1], qd[2], qd[3], 0.0, 0.0, 1.0)
    red = from_two_vectors(e_z[0], e_z[1], e_z[2], e_z_d[0], e_z_d[1], e_z_d[2])
    if abs(red[1]) > 1.0 - 1e-5 or abs(red[2]) > 1.0 - 1e-5:
        red = qd
    else:
        red = q_mul(red[0], red[1], red[2], red[3], q[0], q[1], q[2], q[3])
    mix = q_canonical(*q_mul(red[0], -red[1], -red[2], -red[3], qd[0], qd[1], qd[2], qd[3]))
    p0, p1, p2 = k[L.K_ATT_P], k[L.K_ATT_P + 1], k[L.K_ATT_P + 2]
    yaw_w = min(max(p2 / p0, 0.0), 1.0) if p0 > 0.0 else 0.0
    w = min(max(mix[0], -1.0), 1.0)
    z = min(max(mix[3], -1.0), 1.0)
    qd2 = q_mul(
        red[0],
        red[1],
        red[2],
        red[3],
        math.cos(yaw_w * math.acos(w)),
        0.0,
        0.0,
        math.sin(yaw_w * math.asin(z)),
    )
    qe = q_canonical(*q_mul(q[0], -q[1], -q[2], -q[3], qd2[0], qd2[1], qd2[2], qd2[3]))
    rx, ry, rz = 2.0 * qe[1] * p0, 2.0 * qe[2] * p1, 2.0 * qe[3] * p2
    if yaw_ff != 0.0 and math.isfinite(yaw_ff):
        fx, fy, fz = rotate(q[0], -q[1], -q[2], -q[3], 0.0, 0.0, 1.0)
        rx, ry, rz = rx + fx * yaw_ff, ry + fy * yaw_ff, rz + fz * yaw_ff
    lim = L.K_RATE_MAX
    return (
        _clamp(rx, -k[lim], k[lim]),
        _clamp(ry, -k[lim + 1], k[lim + 1]),
        _clamp(rz, -k[lim + 2], k[lim + 2]),
    )


@jit
def rate_step(r: Arr, k: Arr, sp: V3, w: V3, dt_s: float, sat_rp: bool, sat_yaw: bool, landed: bool) -> V3:
    """rate_control.rate_step: updates X_RATE_INT and X_W_PREV, returns tau_cmd_B_Nm."""
    prev = (r[L.X_W_PREV], r[L.X_W_PREV + 1], r[L.X_W_PREV + 2]) if r[L.X_W_PREV_OK] != 0.0 else w
    inv_dt = 1.0 / dt_s if dt_s > 0.0 else 0.0
    sat = (sat_rp, sat_rp, sat_yaw)
    alpha = [0.0, 0.0, 0.0]
    for j in range(3):
        e = sp[j] - w[j]
        integral = r[L.X_RATE_INT + j]
        if not landed and dt_s > 0.0:
            if not sat[j]:
                fade = max(0.0, 1.0 - (e / _I_FADE_RAD_S) ** 2)
                lim = k[L.K_RATE_INT_LIM + j]
                integral = min(max(integral + k[L.K_RATE_I + j] * fade * e * dt_s, -lim), lim)
        elif landed:
            integral = 0.0
        r[L.X_RATE_INT + j] = integral
        alpha[j] = (
            k[L.K_RATE_P + j] * e + integral - k[L.K_RATE_D + j] * (w[j] - prev[j]) * inv_dt
            + k[L.K_RATE_FF + j] * sp[j]
        )  # fmt: skip
        r[L.X_W_PREV + j] = w[j]
    r[L.X_W_PREV_OK] = 1.0
    jx, jy, jz = k[L.K_INERTIA], k[L.K_INERTIA + 1], k[L.K_INERTIA + 2]
    gx, gy, gz = cross(w[0], w[1], w[2], jx * w[0], jy * w[1], jz * w[2])
    return (jx * alpha[0] + gx, jy * alpha[1] + gy, jz * alpha[2] + gz)


@jit
def _headroom(f: list[float], d: list[float], lo: float, hi: float) -> float:
    s = 1.0
    for j in range(4):
        if d[j] > 1e-15:
            s = min(s, max(0.0, (hi - f[j]) / d[j]))
        elif d[j] < -1e-15:
            s = min(s, max(0.0, (lo - f[j]) / d[j]))
    return s


@jit
def allocate(r: Arr, k: Arr, thrust_N: float, tau: V3) -> None:
    """mixer.allocate: writes O_N, O_THRUST, O_TORQUE and the saturation flags X_SAT_*."""
    t = thrust_N if math.isfinite(thrust_N) else 0.0
    tx = tau[0] if math.isfinite(tau[0]) else 0.0
    ty = tau[1] if math.isfinite(tau[1]) else 0.0
    tz = tau[2] if math.isfinite(tau[2]) else 0.0
    lo, hi = k[L.K_MIX_FMIN], k[L.K_MIX_FMAX]
    t = min(max(t, 4.0 * lo), 4.0 * hi)
    ai = L.K_MIX_AINV  # a_inv_rows[j][c] at ai + 4 j + c
    u_t = [k[ai + 4 * j] for j in range(4)]
    f_rp = [k[ai + 4 * j + 1] * tx + k[ai + 4 * j + 2] * ty for j in range(4)]
    base = [t * u_t[j] for j in range(4)]
    sat_rp = False
    if k[L.K_MIX_AIRMODE] == 0.0:
        s = _headroom(base, f_rp, lo, hi)
        if s < 1.0:
            f_rp = [f_rp[j] * s for j in range(4)]
            sat_rp = True
        f = [base[j] + f_rp[j] for j in range(4)]
    else:
        span = max(f_rp[0], f_rp[1], f_rp[2], f_rp[3]) - min(f_rp[0], f_rp[1], f_rp[2], f_rp[3])
        if span > hi - lo:
            s = (hi - lo) / span
            f_rp = [f_rp[j] * s for j in range(4)]
            sat_rp = True
        f = [base[j] + f_rp[j] for j in range(4)]
        f_lo, f_hi = min(f[0], f[1], f[2], f[3]), max(f[0], f[1], f[2], f[3])
        u_min = min(u_t[0], u_t[1], u_t[2], u_t[3])
        shift = 0.0
        if f_lo < lo:
            shift = (lo - f_lo) / u_min
        elif f_hi > hi:
            shift = (hi - f_hi) / u_min
        if shift != 0.0:
            f = [f[j] + shift * u_t[j] for j in range(4)]
    f = [min(max(f[j], lo), hi) for j in range(4)]
    d_y = [k[ai + 4 * j + 3] * tz for j in range(4)]
    s_y = _headroom(f, d_y, lo, hi)
    f = [min(max(f[j] + s_y * d_y[j], lo), hi) for j in range(4)]
    a = L.K_MIX_A
    kt = k[L.K_MIX_KT]
    for j in range(4):
        r[L.O_N + j] = math.sqrt(f[j] / kt)
    r[L.O_THRUST] = k[a] * f[0] + k[a + 1] * f[1] + k[a + 2] * f[2] + k[a + 3] * f[3]
    for j in range(3):
        b = a + 4 * (j + 1)
        r[L.O_TORQUE + j] = k[b] * f[0] + k[b + 1] * f[1] + k[b + 2] * f[2] + k[b + 3] * f[3]
    r[L.X_SAT_RP] = 1.0 if sat_rp else 0.0
    r[L.X_SAT_YAW] = 1.0 if (s_y < 1.0 - 1e-9 and abs(tz) > 0.0) else 0.0


@jit
def gyro_lowpass(r: Arr, k: Arr, dt_s: float) -> V3:
    """cascade.gyro_lowpass of S_GYRO into X_GYRO_LP (the first sample passes)."""
    gx, gy, gz = r[L.S_GYRO], r[L.S_GYRO + 1], r[L.S_GYRO + 2]
    cutoff = k[L.K_GYRO_CUTOFF]
    if r[L.X_GYRO_LP_OK] != 0.0 and dt_s > 0.0 and cutoff > 0.0:
        a = dt_s / (dt_s + 1.0 / (2.0 * math.pi * cutoff))
        px, py, pz = r[L.X_GYRO_LP], r[L.X_GYRO_LP + 1], r[L.X_GYRO_LP + 2]
        gx, gy, gz = px + a * (gx - px), py + a * (gy - py), pz + a * (gz - pz)
    r[L.X_GYRO_LP], r[L.X_GYRO_LP + 1], r[L.X_GYRO_LP + 2] = gx, gy, gz
    r[L.X_GYRO_LP_OK] = 1.0
    return (gx, gy, gz)


@jit
def reset_state(r: Arr) -> None:
    """cascade.reset: integrators, derivatives and held yaw cleared, gyro filter kept."""
    for c in range(L.X_VEL_INT, L.X_GYRO_LP_OK):
        r[c] = 0.0
    r[L.X_YAW_HOLD] = math.nan
    r[L.X_SAT_RP] = 0.0
    r[L.X_SAT_YAW] = 0.0


@jit
def _zero_output(r: Arr, n: float) -> None:
    for j in range(4):
        r[L.O_N + j] = n
    for c in range(L.O_THRUST, L.O_THRUST_SP + 1):
        r[c] = 0.0


@jit
def control_step(r: Arr, k: Arr, dt_s: float) -> None:
    """cascade.control_step for the setpoint in SP_KIND / SP (stop, idle, trajectory,
    attitude or rates), with this tick's constraints C_CON_* and the land flag C_LANDED."""
    kind = r[L.SP_KIND]
    gyro = gyro_lowpass(r, k, dt_s)
    if kind in (L.SP_STOP, L.SP_IDLE):
        reset_state(r)
        _zero_output(r, k[L.K_IDLE_N] if kind == L.SP_IDLE and k[L.K_IDLE_N] > 0.0 else 0.0)
        return
    q = (r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3])
    sp = L.SP
    q_ok = 1.0
    qs = (1.0, 0.0, 0.0, 0.0)
    yaw_hold = math.nan
    if kind == L.SP_TRAJECTORY:
        held = r[L.X_YAW_HOLD] if math.isfinite(r[L.X_YAW_HOLD]) else yaw_of(q[0], q[1], q[2], q[3])
        yawspeed = r[sp + 10] if math.isfinite(r[sp + 10]) else 0.0
        yaw_hold = r[sp + 9] if math.isfinite(r[sp + 9]) else held + yawspeed * dt_s
        thrust, qw, qx, qy, qz = position_step(r, k, yaw_hold, dt_s)
        qs = (qw, qx, qy, qz)
        rate_sp = attitude_rate_sp(k, q, qs, yawspeed)
    elif kind == L.SP_ATTITUDE:
        qs = (r[sp], r[sp + 1], r[sp + 2], r[sp + 3])
        thrust = r[sp + 4]
        rate_sp = attitude_rate_sp(k, q, qs, r[sp + 5])
    else:
        rate_sp = (r[sp], r[sp + 1], r[sp + 2])
        thrust = r[sp + 3]
        q_ok = 0.0
    tau = rate_step(
        r, k, rate_sp, gyro, dt_s, r[L.X_SAT_RP] != 0.0, r[L.X_SAT_YAW] != 0.0, r[L.C_LANDED] != 0.0
    )
    allocate(r, k, thrust, tau)
    r[L.X_YAW_HOLD] = yaw_hold
    r[L.O_RATE_SP], r[L.O_RATE_SP + 1], r[L.O_RATE_SP + 2] = rate_sp
    r[L.O_Q_SP_OK] = q_ok
    r[L.O_Q_SP], r[L.O_Q_SP + 1], r[L.O_Q_SP + 2], r[L.O_Q_SP + 3] = qs
    r[L.O_THRUST_SP] = thrust
