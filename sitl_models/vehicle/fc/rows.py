"""The flight core's rows seen as the Python cascade's values: gains in, state and outputs out.

``pack_gains`` writes ``ControlGains`` (and the commander's parameters, ``pack_params``) into a K
row; the ``write_*`` / ``read_*`` pairs turn ``ControlState``, setpoints, ``Constraints`` and
``ControlOutput`` into the V row's columns and back (``fc.layout``). Used where Python meets the
compiled tick (the commander's properties, the telemetry's look at the cascade, the tests), never
per tick on the fast path. ``Column`` (``flag``, ``number``, ``integer``) is an attribute of a Python
object stored in the object's ``row``: how the commander and the direct motor commands keep their
state where the compiled tick reads it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, Generic, Protocol, TypeVar

import numpy as np
from numpy.typing import NDArray

from companion.airframe.params import Airframe
from sitl_models.vehicle.params import ParamStore

from . import layout as L  # noqa: N812
from .cascade import (
    AttitudeSetpoint,
    ControlGains,
    ControlOutput,
    ControlState,
    Idle,
    RateSetpoint,
    Setpoint,
    Stop,
)
from .position_control import Constraints, PositionState, TrajectorySetpoint
from .rate_control import RateState

Arr = NDArray[np.float64]
NAN = math.nan
T = TypeVar("T")


class HasRow(Protocol):
    row: Arr


class Column(Generic[T]):
    """An attribute stored in ``obj.row``: ``read(row)`` / ``write(row, value)``."""

    def __init__(self, read: Callable[[Arr], T], write: Callable[[Arr, T], None]) -> None:
        self._read, self._write = read, write

    def __get__(self, obj: HasRow, owner: Any = None) -> T:
        return self._read(obj.row)

    def __set__(self, obj: HasRow, value: T) -> None:
        self._write(obj.row, value)


def flag(col: int) -> Column[bool]:
    def write(r: Arr, v: bool) -> None:
        r[col] = 1.0 if v else 0.0

    return Column(lambda r: bool(r[col] != 0.0), write)


def number(col: int) -> Column[float]:
    def write(r: Arr, v: float) -> None:
        r[col] = v

    return Column(lambda r: float(r[col]), write)


def integer(col: int) -> Column[int]:
    def write(r: Arr, v: int) -> None:
        r[col] = float(v)

    return Column(lambda r: int(r[col]), write)


def vec3(col: int) -> Column[tuple[float, float, float]]:
    def write(r: Arr, v: tuple[float, float, float]) -> None:
        r[col : col + 3] = v

    return Column(lambda r: (float(r[col]), float(r[col + 1]), float(r[col + 2])), write)


def new_rows(count: int) -> tuple[Arr, Arr]:
    """(V, K) for ``count`` Cobots: nothing sensed, disarmed, no setpoint (a stop), state reset."""
    v = np.zeros((count, L.NV))
    v[:, L.C_LAND_SINCE] = NAN
    v[:, L.C_LANDED] = 1.0
    v[:, L.C_OFB_T] = -math.inf
    v[:, L.C_CON_UP] = math.inf
    v[:, L.C_CON_TMIN] = NAN
    v[:, L.C_CON_TILT] = NAN
    v[:, L.SP_KIND] = L.SP_STOP
    v[:, L.X_YAW_HOLD] = NAN
    v[:, L.S_Q] = 1.0
    v[:, L.M_LAST_T] = -math.inf
    return v, np.zeros((count, L.NK))


def pack_gains(k: Arr, g: ControlGains) -> None:
    """ControlGains into K_P_XY .. K_GYRO_CUTOFF."""
    p = g.position
    k[L.K_P_XY : L.K_THR_XY_MARG + 1] = (
        p.p_xy, p.p_z, p.vel_p_xy, p.vel_i_xy, p.vel_d_xy, p.vel_p_z, p.vel_i_z, p.vel_d_z,
        p.vel_max_xy_m_s, p.vel_max_up_m_s, p.vel_max_dn_m_s, p.tilt_max_rad, p.thrust_min_N,
        p.thrust_max_N, p.thrust_xy_margin_N,
    )  # fmt: skip
    k[L.K_DRAG_FF : L.K_DRAG_FF + 3] = p.drag_ff_N_s2_m2
    k[L.K_ATT_P : L.K_ATT_P + 3] = g.attitude.p
    k[L.K_RATE_MAX : L.K_RATE_MAX + 3] = g.attitude.rate_max_rad_s
    r = g.rate
    for col, vals in ((L.K_RATE_P, r.p), (L.K_RATE_I, r.i), (L.K_RATE_D, r.d), (L.K_RATE_FF, r.ff)):
        k[col : col + 3] = vals
    k[L.K_RATE_INT_LIM : L.K_RATE_INT_LIM + 3] = r.int_lim_rad_s2
    m = g.mixer
    k[L.K_MIX_A : L.K_MIX_A + 16] = [x for row in m.a_rows for x in row]
    k[L.K_MIX_AINV : L.K_MIX_AINV + 16] = [x for row in m.a_inv_rows for x in row]
    k[L.K_MIX_KT], k[L.K_MIX_FMIN], k[L.K_MIX_FMAX] = m.k_t, m.f_min_N, m.f_max_N
    k[L.K_MIX_AIRMODE] = 1.0 if m.airmode else 0.0
    k[L.K_INERTIA : L.K_INERTIA + 3] = g.inertia_kg_m2
    k[L.K_MASS], k[L.K_GRAV] = g.mass_kg, g.gravity_m_s2
    k[L.K_IDLE_N], k[L.K_GYRO_CUTOFF] = g.idle_speed_rad_s, g.gyro_cutoff_hz


def pack_params(k: Arr, params: ParamStore, cfg: Airframe) -> None:
    """The commander's parameters (and the hover thrust, the rotor limits) into K_HOVER_N .. K_N_MAX."""
    g = params.get
    c, w = cfg.cobot, cfg.world
    k[L.K_HOVER_N] = c.mass_kg * w.gravity_m_s2
    names = (
        "COM_OF_LOSS_T", "BAT_LOW_THR", "BAT_CRIT_THR", "BAT_EMERGEN_THR", "COM_DISARM_LAND",
        "COM_DISARM_PRFLT", "COM_SPOOLUP_TIME", "MPC_TKO_SPEED", "MPC_TKO_RAMP_T", "MPC_Z_VEL_MAX_UP",
        "MPC_Z_VEL_P_ACC", "SIM_IDLE_FRAC",
    )  # fmt: skip
    k[L.K_OF_LOSS_T : L.K_IDLE_FRAC + 1] = [g(n) for n in names]
    k[L.K_TILT_LND] = math.radians(g("MPC_TILTMAX_LND"))
    more = (
        "MPC_XY_CRUISE", "MPC_XY_VEL_MAX", "MPC_Z_VEL_MAX_DN", "MPC_ACC_HOR", "MPC_ACC_UP_MAX",
        "MPC_ACC_DOWN_MAX", "MPC_LAND_SPEED", "SIM_MOTOR_TO",
    )  # fmt: skip
    k[L.K_XY_CRUISE : L.K_MOTOR_TO + 1] = [g(n) for n in more]
    k[L.K_N_MIN], k[L.K_N_MAX] = c.min_rotor_speed_rad_s, c.max_rotor_speed_rad_s(w)


def _v3(r: Arr, col: int) -> tuple[float, float, float]:
    return (float(r[col]), float(r[col + 1]), float(r[col + 2]))


def _q(r: Arr, col: int) -> tuple[float, float, float, float]:
    return (float(r[col]), float(r[col + 1]), float(r[col + 2]), float(r[col + 3]))


def write_state(r: Arr, s: ControlState) -> None:
    p, rt = s.position, s.rate
    r[L.X_VEL_INT : L.X_VEL_INT + 3] = p.vel_int_m_s2
    r[L.X_V_PREV_OK] = 0.0 if p.v_prev_ned_m_s is None else 1.0
    r[L.X_V_PREV : L.X_V_PREV + 3] = p.v_prev_ned_m_s or (0.0, 0.0, 0.0)
    r[L.X_V_DOT : L.X_V_DOT + 3] = p.v_dot_ned_m_s2
    r[L.X_RATE_INT : L.X_RATE_INT + 3] = rt.integral_rad_s2
    r[L.X_W_PREV_OK] = 0.0 if rt.omega_prev_rad_s is None else 1.0
    r[L.X_W_PREV : L.X_W_PREV + 3] = rt.omega_prev_rad_s or (0.0, 0.0, 0.0)
    r[L.X_GYRO_LP_OK] = 0.0 if s.gyro_lp_rad_s is None else 1.0
    r[L.X_GYRO_LP : L.X_GYRO_LP + 3] = s.gyro_lp_rad_s or (0.0, 0.0, 0.0)
    r[L.X_YAW_HOLD] = s.yaw_hold_rad
    r[L.X_SAT_RP] = 1.0 if s.saturated_rp else 0.0
    r[L.X_SAT_YAW] = 1.0 if s.saturated_yaw else 0.0


def read_state(r: Arr) -> ControlState:
    position = PositionState(
        vel_int_m_s2=_v3(r, L.X_VEL_INT),
        v_prev_ned_m_s=_v3(r, L.X_V_PREV) if r[L.X_V_PREV_OK] else None,
        v_dot_ned_m_s2=_v3(r, L.X_V_DOT),
    )
    rate = RateState(_v3(r, L.X_RATE_INT), _v3(r, L.X_W_PREV) if r[L.X_W_PREV_OK] else None)
    return ControlState(
        position,
        rate,
        _v3(r, L.X_GYRO_LP) if r[L.X_GYRO_LP_OK] else None,
        float(r[L.X_YAW_HOLD]),
        bool(r[L.X_SAT_RP]),
        bool(r[L.X_SAT_YAW]),
    )


def encode_setpoint(sp: Setpoint | None) -> tuple[int, list[float]]:
    """(SP_* kind, NSP values) of a setpoint (None: SP_NONE)."""
    vals = [NAN] * L.NSP
    if sp is None:
        return L.SP_NONE, vals
    if isinstance(sp, TrajectorySetpoint):
        vals = [*sp.p_ned_m, *sp.v_ned_m_s, *sp.a_ned_m_s2, sp.yaw_rad, sp.yawspeed_rad_s]
        return L.SP_TRAJECTORY, vals
    if isinstance(sp, AttitudeSetpoint):
        vals[:6] = [*sp.q_sp_ned_frd, sp.thrust_N, sp.yawspeed_ff_rad_s]
        return L.SP_ATTITUDE, vals
    if isinstance(sp, RateSetpoint):
        vals[:4] = [*sp.omega_sp_B_rad_s, sp.thrust_N]
        return L.SP_RATES, vals
    return (L.SP_IDLE if isinstance(sp, Idle) else L.SP_STOP), vals


def decode_setpoint(kind: float, v: Arr) -> Setpoint | None:
    """Inverse of ``encode_setpoint`` (``v`` the NSP values)."""
    k = int(kind)
    if k == L.SP_TRAJECTORY:
        return TrajectorySetpoint(_v3(v, 0), _v3(v, 3), _v3(v, 6), float(v[9]), float(v[10]))
    if k == L.SP_ATTITUDE:
        return AttitudeSetpoint(_q(v, 0), float(v[4]), float(v[5]))
    if k == L.SP_RATES:
        return RateSetpoint(_v3(v, 0), float(v[3]))
    if k == L.SP_IDLE:
        return Idle()
    if k == L.SP_STOP:
        return Stop()
    return None


def write_setpoint(r: Arr, sp: Setpoint) -> None:
    kind, vals = encode_setpoint(sp)
    r[L.SP_KIND] = kind
    r[L.SP : L.SP + L.NSP] = vals


def read_setpoint(r: Arr) -> Setpoint | None:
    return decode_setpoint(r[L.SP_KIND], r[L.SP : L.SP + L.NSP])


def write_constraints(r: Arr, c: Constraints) -> None:
    r[L.C_CON_UP], r[L.C_CON_TMIN], r[L.C_CON_TILT] = c.speed_up_m_s, c.thrust_min_N, c.tilt_max_rad


def read_constraints(r: Arr) -> Constraints:
    return Constraints(float(r[L.C_CON_UP]), float(r[L.C_CON_TMIN]), float(r[L.C_CON_TILT]))


def write_sensed(
    r: Arr,
    p_ned_m: tuple[float, float, float],
    v_ned_m_s: tuple[float, float, float],
    q_ned_frd: tuple[float, float, float, float],
    gyro_B_rad_s: tuple[float, float, float],
) -> None:
    r[L.S_P : L.S_P + 3] = p_ned_m
    r[L.S_V : L.S_V + 3] = v_ned_m_s
    r[L.S_Q : L.S_Q + 4] = q_ned_frd
    r[L.S_GYRO : L.S_GYRO + 3] = gyro_B_rad_s


def read_output(r: Arr) -> ControlOutput:
    n = r[L.O_N : L.O_N + 4]
    return ControlOutput(
        (float(n[0]), float(n[1]), float(n[2]), float(n[3])),
        float(r[L.O_THRUST]),
        _v3(r, L.O_TORQUE),
        _v3(r, L.O_RATE_SP),
        _q(r, L.O_Q_SP) if r[L.O_Q_SP_OK] else None,
        float(r[L.O_THRUST_SP]),
    )
