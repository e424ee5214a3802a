"""Take-off handling as PX4's mc_pos_control TakeoffHandling: spool-up, ramp-up, flight.

    disarmed --arm--> spoolup --COM_SPOOLUP_TIME--> ready --wants to climb--> rampup
        --MPC_TKO_RAMP_T--> flight --landed--> ready                  (disarm: back to disarmed)

While spooling up (and ready, not asked to climb) the rotors idle. During the ramp-up the upward
velocity limit of the position controller grows linearly from v_init = -g / MPC_Z_VEL_P_ACC
(a descent setpoint whose velocity-P output cancels gravity, so the thrust starts from zero and
the rotors from idle) to the climb speed over MPC_TKO_RAMP_T: the thrust rises smoothly through
the weight and the Cobot lifts off without a jump. Setpoints that do not control the climb rate
(attitude, body rates) skip the take-off handling, as in PX4. Pure: state in, state out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

from sitl_models.vehicle.params import ParamStore

from .position_control import FREE, NAN, Constraints, TrajectorySetpoint


class TakeoffPhase(IntEnum):
    DISARMED = 0
    SPOOLUP = 1
    READY = 2
    RAMPUP = 3
    FLIGHT = 4


@dataclass(frozen=True, slots=True)
class TakeoffState:
    phase: TakeoffPhase = TakeoffPhase.DISARMED
    armed_t_s: float = 0.0
    ramp_progress: float = 0.0  # 0 .. 1 over MPC_TKO_RAMP_T


def update_phase(
    st: TakeoffState,
    t_s: float,
    armed: bool,
    landed: bool,
    want_takeoff: bool,
    spoolup_s: float,
    skip_takeoff: bool = False,
) -> TakeoffState:
    """PX4 TakeoffHandling::updateTakeoffState (its fall-through transitions in one call)."""
    if not armed:
        return TakeoffState()
    phase, armed_t, progress = st.phase, st.armed_t_s, st.ramp_progress
    if phase is TakeoffPhase.DISARMED:
        phase, armed_t = TakeoffPhase.SPOOLUP, t_s
    if phase is TakeoffPhase.SPOOLUP and t_s - armed_t >= spoolup_s - 1e-9:
        phase = TakeoffPhase.READY
    if phase is TakeoffPhase.READY and want_takeoff:
        phase, progress = TakeoffPhase.RAMPUP, 0.0
    if phase is TakeoffPhase.RAMPUP and progress >= 1.0:
        phase = TakeoffPhase.FLIGHT
    if phase is TakeoffPhase.FLIGHT and landed:
        phase = TakeoffPhase.READY
    if skip_takeoff:
        phase = TakeoffPhase.FLIGHT
    return TakeoffState(phase, armed_t, progress)


def ramp_speed_up(
    st: TakeoffState, dt_s: float, ramp_s: float, v_init_m_s: float, v_climb_m_s: float
) -> tuple[TakeoffState, float]:
    """PX4 TakeoffHandling::updateRamp: this cycle's upward speed limit [m/s, up positive]."""
    if st.phase < TakeoffPhase.RAMPUP:
        return st, v_init_m_s
    if st.phase is TakeoffPhase.FLIGHT:
        return st, v_climb_m_s
    progress = st.ramp_progress + dt_s / ramp_s if ramp_s > dt_s else 1.0
    st = TakeoffState(st.phase, st.armed_t_s, min(progress, 1.0))
    if progress < 1.0:
        return st, v_init_m_s + progress * (v_climb_m_s - v_init_m_s)
    return st, v_climb_m_s


def takeoff_step(
    st: TakeoffState,
    params: ParamStore,
    t_s: float,
    dt_s: float,
    landed: bool,
    want_takeoff: bool,
    skip_takeoff: bool,
    takeoff_mode: bool,
    hover_thrust_N: float,
    gravity_m_s2: float,
) -> tuple[TakeoffState, Constraints]:
    """One tick of the take-off handling: the new state and the flight controller's limits.

    Climb speed: MPC_TKO_SPEED in the Takeoff mode (which it also limits after the ramp, as PX4's
    navigator constrains a take-off), MPC_Z_VEL_MAX_UP otherwise. Before and during the ramp the
    thrust floor is the idle thrust (the rotors do not drop below idle) and the tilt limit
    MPC_TILTMAX_LND."""
    g = params.get
    st = update_phase(st, t_s, True, landed, want_takeoff, g("COM_SPOOLUP_TIME"), skip_takeoff)
    v_climb = g("MPC_TKO_SPEED") if takeoff_mode else g("MPC_Z_VEL_MAX_UP")
    v_init = -gravity_m_s2 / max(g("MPC_Z_VEL_P_ACC"), 0.01)
    st, speed_up = ramp_speed_up(st, dt_s, g("MPC_TKO_RAMP_T"), v_init, v_climb)
    if st.phase is TakeoffPhase.FLIGHT:
        return st, Constraints(speed_up_m_s=speed_up) if takeoff_mode else FREE
    idle_frac = g("SIM_IDLE_FRAC")
    return st, Constraints(
        speed_up_m_s=speed_up,
        thrust_min_N=hover_thrust_N * idle_frac * idle_frac,  # thrust ~ speed^2
        tilt_max_rad=math.radians(g("MPC_TILTMAX_LND")),
    )


def on_the_ground(sp: TrajectorySetpoint, yaw_rad: float) -> TrajectorySetpoint:
    """A trajectory setpoint while the Cobot is still landed: vertical part only, heading held.

    PX4 drops the horizontal corrections before the ramp and with ground contact; here through the
    ramp too (until lift-off), as on Titan the estimate's noise alone would tilt the setpoint 1-2 deg
    (g is 7 times smaller) and a body held by the ground cannot follow it anyway."""
    return TrajectorySetpoint(
        (NAN, NAN, sp.p_ned_m[2]), (0.0, 0.0, sp.v_ned_m_s[2]), (0.0, 0.0, sp.a_ned_m_s2[2]), yaw_rad, 0.0
    )
