"""The commander's per-tick work compiled: land detector, take-off handling, auto reference, setpoint.

``commander_tick`` is the twin of ``Commander.update`` (commander.py) for the ticks on which
nothing discrete happens: it reads the commander's state from the row (the columns the Python
``Commander`` keeps there), runs ``land_detect``, ``takeoff_step`` and ``advance`` (twins of
``fc/land_detector.py``, ``fc/takeoff.py`` and ``fc/auto_reference.py``, whose docstrings hold the
rules) and writes the new state, this tick's constraints and the setpoint for the cascade. When the
Python commander would do something discrete this tick (a battery level reached, offboard lost,
"Landing detected", an auto-disarm, take-off complete, a Return phase done, an auto mode without
its reference; every tick of AUTO.MISSION) it returns False and changes nothing: the caller runs
``Commander.update`` instead, which then does exactly that. Everything is computed into locals
first and written at the end.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812
from .jit import jit
from .jit_quat import yaw_of

Arr = NDArray[np.float64]
V3 = tuple[float, float, float]
INF = math.inf
NAN = math.nan


@jit
def land_detect(
    landed: bool,
    since: float,
    t_s: float,
    engaged: bool,
    on_ground: bool,
    vz: float,
    thrust: float,
    hover: float,
) -> tuple[bool, float]:
    """land_detector.land_detect (trigger 0.3 s): the new (landed, since)."""
    if landed:
        cond = engaged and not on_ground
        hold = 0.1
    else:
        low_thrust = (not engaged) or thrust < 0.9 * hover
        cond = on_ground and abs(vz) < 0.3 and low_thrust
        hold = 0.3
    if not cond:
        return landed, NAN
    s = since if math.isfinite(since) else t_s
    if t_s - s >= hold - 1e-9:
        return (not landed), NAN
    return landed, s


@jit
def takeoff_step(
    k: Arr,
    phase: float,
    armed_t: float,
    progress: float,
    t_s: float,
    dt_s: float,
    landed: bool,
    want: bool,
    skip: bool,
    takeoff_mode: bool,
) -> tuple[float, float, float, float, float, float]:
    """takeoff.takeoff_step (armed): (phase, armed_t, progress, speed_up, thrust_min, tilt_max)."""
    if phase == L.TKO_DISARMED:
        phase, armed_t = L.TKO_SPOOLUP, t_s
    if phase == L.TKO_SPOOLUP and t_s - armed_t >= k[L.K_SPOOLUP] - 1e-9:
        phase = L.TKO_READY
    if phase == L.TKO_READY and want:
        phase, progress = L.TKO_RAMPUP, 0.0
    if phase == L.TKO_RAMPUP and progress >= 1.0:
        phase = L.TKO_FLIGHT
    if phase == L.TKO_FLIGHT and landed:
        phase = L.TKO_READY
    if skip:
        phase = L.TKO_FLIGHT
    v_climb = k[L.K_TKO_SPEED] if takeoff_mode else k[L.K_Z_VEL_MAX_UP]
    v_init = -k[L.K_GRAV] / max(k[L.K_Z_VEL_P_ACC], 0.01)
    if phase < L.TKO_RAMPUP:
        speed_up = v_init
    elif phase == L.TKO_FLIGHT:
        speed_up = v_climb
    else:
        ramp = k[L.K_TKO_RAMP]
        p = progress + dt_s / ramp if ramp > dt_s else 1.0
        progress = min(p, 1.0)
        speed_up = v_init + p * (v_climb - v_init) if p < 1.0 else v_climb
    if phase == L.TKO_FLIGHT:
        return phase, armed_t, progress, (speed_up if takeoff_mode else INF), NAN, NAN
    f = k[L.K_IDLE_FRAC]
    return phase, armed_t, progress, speed_up, k[L.K_HOVER_N] * f * f, k[L.K_TILT_LND]


@jit
def advance(
    r: Arr,
    tx: float,
    ty: float,
    tz: float,
    v_xy: float,
    v_up: float,
    v_dn: float,
    a_xy: float,
    a_z: float,
    dt: float,
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """auto_reference.advance of the row's reference C_REF_*: the new (p, v, a)."""
    px, py, pz = r[L.C_REF_P], r[L.C_REF_P + 1], r[L.C_REF_P + 2]
    v0, v1, v2 = r[L.C_REF_V], r[L.C_REF_V + 1], r[L.C_REF_V + 2]
    dx, dy = tx - px, ty - py
    d = math.hypot(dx, dy)
    vdx, vdy = 0.0, 0.0
    if d > 1e-6:
        s = min(v_xy, math.sqrt(2.0 * a_xy * d))
        vdx, vdy = dx / d * s, dy / d * s
    ex, ey = vdx - v0, vdy - v1
    e = math.hypot(ex, ey)
    dv = a_xy * dt
    if e > dv:
        vx, vy = v0 + ex / e * dv, v1 + ey / e * dv
    else:
        vx, vy = vdx, vdy
    dz = tz - pz
    vmax = v_dn if dz > 0.0 else v_up
    vdz = math.copysign(min(vmax, math.sqrt(2.0 * a_z * abs(dz))), dz)
    dvz = a_z * dt
    if vdz > v2 + dvz:
        vz = v2 + dvz
    elif vdz < v2 - dvz:
        vz = v2 - dvz
    else:
        vz = vdz
    nx, ny, nz = px + vx * dt, py + vy * dt, pz + vz * dt
    if d > 1e-6 and (nx - px) * dx + (ny - py) * dy > d * d:
        nx, ny = tx, ty
        vx, vy = 0.0, 0.0
    if (nz - tz) * (pz - tz) < 0.0:
        nz = tz
        vz = 0.0
    ax, ay, az = 0.0, 0.0, 0.0
    if dt > 0.0:
        ax = min(max((vx - v0) / dt, -a_xy), a_xy)
        ay = min(max((vy - v1) / dt, -a_xy), a_xy)
        az = min(max((vz - v2) / dt, -a_z), a_z)
    return nx, ny, nz, vx, vy, vz, ax, ay, az


@jit
def reached(
    px: float, py: float, pz: float, vx: float, vy: float, vz: float, target: Arr, tol: float
) -> bool:
    """auto_reference.reached."""
    return bool(
        math.hypot(target[0] - px, target[1] - py) < tol
        and abs(target[2] - pz) < tol
        and math.sqrt(vx * vx + vy * vy + vz * vz) < 0.05
    )


@jit
def wants_lift(r: Arr, k: Arr, mode: float) -> bool:
    """Commander._wants_lift."""
    if mode == L.MODE_TAKEOFF:
        return True
    if mode != L.MODE_OFFBOARD:
        return False
    kind = r[L.C_OFB_KIND]
    o = L.C_OFB
    if kind == L.SP_TRAJECTORY:
        vz, z, az = r[o + 5], r[o + 2], r[o + 8]
        return (
            (math.isfinite(vz) and vz < -0.1)
            or (math.isfinite(z) and z < r[L.S_P + 2] - 0.2)
            or (math.isfinite(az) and az < -0.1)
        )
    if kind == L.SP_ATTITUDE:
        return bool(r[o + 4] > 1.05 * k[L.K_HOVER_N])
    if kind == L.SP_RATES:
        return bool(r[o + 3] > 1.05 * k[L.K_HOVER_N])
    return False


@jit
def _battery_level(k: Arr, f: float) -> int:
    if f < k[L.K_BAT_EMERG]:
        return 3
    if f < k[L.K_BAT_CRIT]:
        return 2
    if f < k[L.K_BAT_LOW]:
        return 1
    return 0


@jit
def _set_trajectory(sp: Arr, p: V3, v: V3, a: V3, yaw: float, yawspeed: float) -> None:
    sp[0], sp[1], sp[2] = p
    sp[3], sp[4], sp[5] = v
    sp[6], sp[7], sp[8] = a
    sp[9], sp[10] = yaw, yawspeed


@jit
def commander_tick(r: Arr, k: Arr, dt_s: float) -> bool:
    """Commander.update on the row, or False (nothing written) when the Python commander must run."""
    t = r[L.S_T]
    armed = r[L.C_ARMED] != 0.0
    mode = r[L.C_MODE]
    if mode >= L.MODE_MISSION:
        return False  # AUTO.MISSION and the orbit: the navigator is Python's
    engaged = r[L.C_ENGAGED] != 0.0
    if _battery_level(k, r[L.S_BATTERY]) > r[L.C_BAT_LEVEL]:
        return False
    if armed and mode == L.MODE_OFFBOARD and t - r[L.C_OFB_T] > k[L.K_OF_LOSS_T]:
        return False
    landed, since = land_detect(
        r[L.C_LANDED] != 0.0, r[L.C_LAND_SINCE], t, engaged, r[L.S_ON_GROUND] != 0.0,
        r[L.S_V + 2], r[L.C_LAST_THRUST], k[L.K_HOVER_N],
    )  # fmt: skip
    if not armed:
        r[L.C_LANDED], r[L.C_LAND_SINCE] = 1.0 if landed else 0.0, since
        r[L.C_CON_UP], r[L.C_CON_TMIN], r[L.C_CON_TILT] = INF, NAN, NAN
        r[L.C_ENGAGED] = 0.0
        r[L.C_TKO_PHASE], r[L.C_TKO_ARMED_T], r[L.C_TKO_PROGRESS] = L.TKO_DISARMED, 0.0, 0.0
        r[L.SP_KIND] = L.SP_STOP
        return True
    docked = r[L.S_DOCKED] != 0.0 or r[L.S_DOCK_POSE] != 0.0
    flown = r[L.C_FLOWN] != 0.0 or not landed
    wants = landed and not docked and wants_lift(r, k, mode)
    ofb_kind = r[L.C_OFB_KIND]
    skip = mode == L.MODE_OFFBOARD and ofb_kind in (L.SP_ATTITUDE, L.SP_RATES)
    phase, armed_t, progress, c_up, c_tmin, c_tilt = takeoff_step(
        k, r[L.C_TKO_PHASE], r[L.C_TKO_ARMED_T], r[L.C_TKO_PROGRESS], t, dt_s, landed, wants, skip,
        mode == L.MODE_TAKEOFF,
    )  # fmt: skip
    landed_t = r[L.C_LANDED_T]
    kind = L.SP_STOP
    sp = np.empty(L.NSP)
    ref_changed = False
    nref = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if docked:
        engaged = False
    else:
        if landed:
            run = wants and phase >= L.TKO_RAMPUP
            if engaged and not run:
                if flown:
                    return False  # "Landing detected"
                engaged = False
                landed_t = t
            else:
                engaged = run
        else:
            engaged = True
        if landed and not engaged:
            if flown:
                limit, since_t = k[L.K_DISARM_LAND], landed_t
            else:
                limit, since_t = k[L.K_DISARM_PRFLT], r[L.C_ARMED_T]
            if limit >= 0.0 and t - since_t >= limit:
                return False  # auto-disarm
            kind = L.SP_IDLE
        elif mode == L.MODE_OFFBOARD:
            kind = ofb_kind
            if kind == L.SP_NONE:
                kind = L.SP_TRAJECTORY
                _set_trajectory(
                    sp, (r[L.S_P], r[L.S_P + 1], r[L.S_P + 2]), (NAN, NAN, NAN), (NAN, NAN, NAN), NAN, NAN
                )
            else:
                for j in range(L.NSP):
                    sp[j] = r[L.C_OFB + j]
        else:
            if r[L.C_AUTO] == 0.0:
                return False  # the Python commander enters the mode (target and reference)
            cruise = mode in (L.MODE_RTL, L.MODE_HOLD)
            v_xy = min(k[L.K_XY_CRUISE] if cruise else k[L.K_XY_VEL_MAX], k[L.K_XY_VEL_MAX])
            v_up_lim = k[L.K_TKO_SPEED] if mode == L.MODE_TAKEOFF else k[L.K_Z_VEL_MAX_UP]
            a_z = min(k[L.K_ACC_UP], k[L.K_ACC_DOWN])
            tg = r[L.C_TARGET : L.C_TARGET + 3]
            kind = L.SP_TRAJECTORY
            if mode == L.MODE_LAND or r[L.C_RTL_PHASE] == L.RTL_LAND:
                v_xy = min(k[L.K_XY_VEL_MAX], k[L.K_XY_VEL_MAX])
                nref = advance(r, tg[0], tg[1], r[L.S_P + 2], v_xy, max(0.0, min(v_up_lim, INF)),
                               k[L.K_Z_VEL_MAX_DN], k[L.K_ACC_HOR], a_z, dt_s)  # fmt: skip
                _set_trajectory(sp, (nref[0], nref[1], NAN), (nref[3], nref[4], k[L.K_LAND_SPEED]),
                                (NAN, NAN, NAN), NAN, NAN)  # fmt: skip
            else:
                v_up = c_up if mode == L.MODE_TAKEOFF else INF
                nref = advance(r, tg[0], tg[1], tg[2], v_xy, max(0.0, min(v_up_lim, v_up)),
                               k[L.K_Z_VEL_MAX_DN], k[L.K_ACC_HOR], a_z, dt_s)  # fmt: skip
                done = reached(nref[0], nref[1], nref[2], nref[3], nref[4], nref[5], tg, 0.05)
                if mode == L.MODE_TAKEOFF and done and abs(r[L.S_P + 2] - tg[2]) < 0.3:
                    return False  # take-off complete
                if mode == L.MODE_RTL and done:
                    return False  # a Return phase done
                _set_trajectory(sp, (nref[0], nref[1], nref[2]), (nref[3], nref[4], nref[5]),
                                (NAN, NAN, nref[8]), NAN, NAN)  # fmt: skip
            ref_changed = True
        if landed and kind == L.SP_TRAJECTORY:  # tkf.on_the_ground
            q = (r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3])
            _set_trajectory(sp, (NAN, NAN, sp[2]), (0.0, 0.0, sp[5]), (0.0, 0.0, sp[8]),
                            yaw_of(q[0], q[1], q[2], q[3]), 0.0)  # fmt: skip
    # commit
    r[L.C_LANDED], r[L.C_LAND_SINCE] = 1.0 if landed else 0.0, since
    r[L.C_FLOWN] = 1.0 if flown else 0.0
    r[L.C_ENGAGED] = 1.0 if engaged else 0.0
    r[L.C_LANDED_T] = landed_t
    r[L.C_TKO_PHASE], r[L.C_TKO_ARMED_T], r[L.C_TKO_PROGRESS] = phase, armed_t, progress
    r[L.C_CON_UP], r[L.C_CON_TMIN], r[L.C_CON_TILT] = c_up, c_tmin, c_tilt
    if ref_changed:
        for j in range(9):
            r[L.C_REF_P + j] = nref[j]
    r[L.SP_KIND] = kind
    if kind not in (L.SP_STOP, L.SP_IDLE):
        for j in range(L.NSP):
            r[L.SP + j] = sp[j]
    return True
