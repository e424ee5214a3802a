"""Arming, flight modes and failsafes of one Cobot, in the manner of PX4's commander and navigator.

No I/O and no clock of its own: every call carries the vehicle time. Requests return an
``Outcome`` (a MAV_RESULT and, for refusals, the reason PX4 would print), and ``update`` turns
the mode into the setpoint for the flight controller. Messages for the operator collect in
``outbox`` as (MAV_SEVERITY, text).

Emulated: arm/disarm with PX4's refusals (no disarm in the air unless forced with 21196), PX4's
take-off handling (``takeoff.py``: idle for COM_SPOOLUP_TIME after arming, then a thrust ramp over
MPC_TKO_RAMP_T; ``constraints`` carries the ramp's limits to the flight controller), takeoff
to MIS_TAKEOFF_ALT (or a given AMSL altitude) at MPC_TKO_SPEED, Hold (loiter at the stopping point, or a
reposition target), Land (descend at MPC_LAND_SPEED, auto-disarm COM_DISARM_LAND after landing),
Return (climb to RTL_RETURN_ALT above home, fly home at MPC_XY_CRUISE, land), Offboard (needs a
fresh setpoint stream to enter; falls back to COM_OBL_RC_ACT after COM_OF_LOSS_T without one),
preflight auto-disarm (COM_DISARM_PRFLT), battery warnings and COM_LOW_BAT_ACT, termination.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.auto_reference import Limits, Reference, advance, reached, stopping_point
from sitl_models.vehicle.fc.cascade import AttitudeSetpoint, Idle, RateSetpoint, Setpoint, Stop
from sitl_models.vehicle.fc.land_detector import land_detect
from sitl_models.vehicle.fc.position_control import FREE, NAN, TrajectorySetpoint
from sitl_models.vehicle.fc.quat import Quat, Vec3, yaw_of
from sitl_models.vehicle.fc.rows import Column, flag, integer, new_rows, number, vec3
from sitl_models.vehicle.fc.takeoff import TakeoffPhase, TakeoffState, on_the_ground, takeoff_step

from . import commander_row as cr
from .mission import orbit as orb
from .mission.navigator import Leg, Navigator, NavParams
from .params import ParamStore
from .px4_modes import FlightMode

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED
TEMP_REJECTED = mavlink.MAV_RESULT_TEMPORARILY_REJECTED
DENIED = mavlink.MAV_RESULT_DENIED
FORCE_DISARM_MAGIC = 21196.0
SEV_INFO = mavlink.MAV_SEVERITY_INFO
SEV_WARNING = mavlink.MAV_SEVERITY_WARNING
SEV_CRITICAL = mavlink.MAV_SEVERITY_CRITICAL
SEV_EMERGENCY = mavlink.MAV_SEVERITY_EMERGENCY

OffboardSetpoint = TrajectorySetpoint | AttitudeSetpoint | RateSetpoint


@dataclass(frozen=True, slots=True)
class Outcome:
    result: int
    reason: str = ""


OK = Outcome(ACCEPTED)


@dataclass(frozen=True, slots=True)
class Sensed:
    """What the commander reads each tick (estimate for control, physics flags for contact)."""

    t_s: float
    p_ned_m: Vec3
    v_ned_m_s: Vec3
    q_ned_frd: Quat
    on_ground: bool
    docked: bool
    dock_pose: bool
    battery_fraction: float


class Commander:
    """Arming, modes and failsafes of one Cobot (module doc). The continuous state lives in ``row``
    (the Cobot's flight-core row, ``commander_row``): ``update`` advances it in Python, the compiled
    ``fc.jit_commander.commander_tick`` the same way on the ticks where nothing discrete happens."""

    armed = flag(L.C_ARMED)
    mode = cr.mode
    engaged = flag(L.C_ENGAGED)  # the flight controller flies (False: idle on the ground)
    land = cr.land
    flown_since_arming = flag(L.C_FLOWN)
    armed_t_s = number(L.C_ARMED_T)
    landed_t_s = number(L.C_LANDED_T)
    offboard_sp: Column[OffboardSetpoint | None] = cr.offboard_sp
    offboard_t_s = number(L.C_OFB_T)
    battery_level = integer(L.C_BAT_LEVEL)  # 0 ok, 1 low, 2 critical, 3 emergency
    last_thrust_cmd_N = number(L.C_LAST_THRUST)
    takeoff_state = cr.takeoff_state
    constraints = cr.constraints  # this tick's limits for the flight controller (take-off ramp)
    _auto = cr.auto
    home_ned_m = vec3(L.C_HOME)

    def __init__(
        self,
        params: ParamStore,
        hover_thrust_N: float,
        gravity_m_s2: float,
        home_ned_m: Vec3 = (0.0, 0.0, 0.0),
        row: NDArray[np.float64] | None = None,
    ) -> None:
        self.row = new_rows(1)[0][0] if row is None else row
        self.params = params
        self.hover_thrust_N = hover_thrust_N
        self.gravity_m_s2 = gravity_m_s2
        self.home_ned_m = home_ned_m
        self.terminated = False
        self.failsafe = ""
        self.home_changed = True
        self.outbox: list[tuple[int, str]] = []
        self.navigator: Navigator | None = None  # AUTO.MISSION (the vehicle hands it its plans)
        self.leg: Leg | None = None  # the mission leg of the last tick
        self.orbit: orb.Orbit | None = None  # MAV_CMD_DO_ORBIT's circle (mode ORBIT)
        self.rtl_to = "home"  # where Return lands (home or a rally point)

    # ---- helpers -------------------------------------------------------------------------
    @property
    def landed(self) -> bool:
        return self.land.landed

    def _say(self, severity: int, text: str) -> None:
        self.outbox.append((severity, text))

    def _limits(
        self, cruise: bool = False, v_up_m_s: float = math.inf, v_xy_m_s: float | None = None
    ) -> Limits:
        g = self.params.get
        v_xy = g("MPC_XY_CRUISE") if cruise else g("MPC_XY_VEL_MAX")
        if v_xy_m_s is not None:
            v_xy = v_xy_m_s
        climb = self.mode is FlightMode.TAKEOFF or (self.leg is not None and self.leg.kind == "climb")
        v_up = g("MPC_TKO_SPEED") if climb else g("MPC_Z_VEL_MAX_UP")
        return Limits(
            v_xy_m_s=min(v_xy, g("MPC_XY_VEL_MAX")),
            v_up_m_s=max(0.0, min(v_up, v_up_m_s)),
            v_dn_m_s=g("MPC_Z_VEL_MAX_DN"),
            a_xy_m_s2=g("MPC_ACC_HOR"),
            a_z_m_s2=min(g("MPC_ACC_UP_MAX"), g("MPC_ACC_DOWN_MAX")),
        )

    def offboard_available(self, t_s: float) -> bool:
        """PX4: a setpoint newer than the loss timeout; we also ask for >= 2 Hz (0.5 s)."""
        window = min(0.5, self.params.get("COM_OF_LOSS_T"))
        return self.offboard_sp is not None and t_s - self.offboard_t_s <= window

    def landed_state(self) -> int:
        """MAV_LANDED_STATE for EXTENDED_SYS_STATE."""
        if self.landed:
            if self.armed and self.engaged:
                return int(mavlink.MAV_LANDED_STATE_TAKEOFF)
            return int(mavlink.MAV_LANDED_STATE_ON_GROUND)
        if self.mode is FlightMode.TAKEOFF:
            return int(mavlink.MAV_LANDED_STATE_TAKEOFF)
        if self.mode is FlightMode.LAND or (self._auto is not None and self._auto.rtl_phase == "land"):
            return int(mavlink.MAV_LANDED_STATE_LANDING)
        if self.mode is FlightMode.MISSION and self.leg is not None and self.leg.kind in ("land", "climb"):
            return int(
                mavlink.MAV_LANDED_STATE_LANDING
                if self.leg.kind == "land"
                else mavlink.MAV_LANDED_STATE_TAKEOFF
            )
        return int(mavlink.MAV_LANDED_STATE_IN_AIR)

    # ---- requests ------------------------------------------------------------------------
    def arm(self, s: Sensed) -> Outcome:
        if self.armed:
            return OK
        if self.terminated:
            return Outcome(TEMP_REJECTED, "Arming denied: flight terminated, restart the simulator")
        if s.battery_fraction < self.params.get("BAT_CRIT_THR"):
            return Outcome(TEMP_REJECTED, f"Arming denied: battery {s.battery_fraction:.0%} below critical")
        if self.mode is FlightMode.OFFBOARD and not self.offboard_available(s.t_s):
            return Outcome(TEMP_REJECTED, "Arming denied: no offboard setpoint stream")
        self.armed = True
        self.armed_t_s = s.t_s
        self.flown_since_arming = False
        self.engaged = False
        if self.landed:
            self.home_ned_m = s.p_ned_m
            self.home_changed = True
        self._say(SEV_INFO, "Armed by external command")
        if self.mode is FlightMode.TAKEOFF:
            self._enter(FlightMode.TAKEOFF, s)
        return OK

    def disarm(self, s: Sensed, force: bool, reason: str = "external command") -> Outcome:
        if not self.armed:
            return OK
        if not self.landed and not force and not s.docked:
            return Outcome(TEMP_REJECTED, "Disarming denied: not landed")
        self.armed = False
        self.engaged = False
        self._auto = None
        self._say(SEV_INFO, f"Disarmed by {reason}")
        return OK

    def set_mode(self, mode: FlightMode, s: Sensed) -> Outcome:
        if mode is FlightMode.OFFBOARD and not self.offboard_available(s.t_s):
            return Outcome(TEMP_REJECTED, "Switching to Offboard is currently not available")
        if mode in (FlightMode.TAKEOFF, FlightMode.MISSION) and (s.docked or s.dock_pose):
            return Outcome(TEMP_REJECTED, f"{mode.name.capitalize()} denied: docked or in dock pose")
        if mode is FlightMode.MISSION and (self.navigator is None or not self.navigator.valid):
            return Outcome(TEMP_REJECTED, "Mission denied: no valid mission uploaded")
        self.failsafe = ""
        self._enter(mode, s)
        return OK

    def takeoff(self, s: Sensed, z_target_ned_m: float | None) -> Outcome:
        if not self.armed:
            return Outcome(TEMP_REJECTED, "Takeoff denied: disarmed, arm first")
        if s.docked or s.dock_pose:
            return Outcome(
                TEMP_REJECTED, "Takeoff denied: docked or in dock pose, release and turn over first"
            )
        self.failsafe = ""
        self._enter(FlightMode.TAKEOFF, s, z_target_ned_m)
        return OK

    def reposition(self, s: Sensed, target_ned_m: Vec3) -> Outcome:
        if not self.armed or self.landed:
            return Outcome(TEMP_REJECTED, "Reposition denied: not flying")
        self._enter(FlightMode.HOLD, s)
        if self._auto is not None:
            self._auto.target = target_ned_m
        return OK

    def terminate(self, s: Sensed) -> Outcome:
        self.terminated = True
        self.armed = False
        self.engaged = False
        self._say(SEV_EMERGENCY, "Flight termination active: motors off")
        return OK

    def orbit_command(
        self, s: Sensed, radius: float, speed: float, yaw_behaviour: float,
        center_ne_m: tuple[float, float] | None, z_ned_m: float | None,
    ) -> Outcome:  # fmt: skip
        """MAV_CMD_DO_ORBIT (``mission/orbit.py``): the circle, then the ORBIT mode."""
        if not self.armed or self.landed:
            return Outcome(TEMP_REJECTED, "Orbit denied: not flying")
        if s.docked or s.dock_pose:
            return Outcome(TEMP_REJECTED, "Orbit denied: docked or in dock pose")
        g = self.params.get
        prev = self.orbit if self.mode is FlightMode.ORBIT else None
        o = orb.command(
            prev, radius, speed, yaw_behaviour, center_ne_m, z_ned_m, s.p_ned_m, yaw_of(s.q_ned_frd),
            g("MPC_XY_VEL_MAX"), g("MPC_ACC_HOR"),
        )  # fmt: skip
        if isinstance(o, str):
            return Outcome(DENIED, o)
        self.failsafe = ""
        if self.mode is not FlightMode.ORBIT:
            self._enter(FlightMode.ORBIT, s)
        self.orbit = o
        return OK

    def geofence_breach(self, s: Sensed, action: int, why: str) -> None:
        """GF_ACTION on a breach (PX4: 1 warn, 2 Hold, 3 Return, 4 terminate, 5 Land)."""
        names = {2: "Hold", 3: "Return", 4: "terminate", 5: "Land"}
        self._say(SEV_CRITICAL, f"Geofence breach: {why}" + (f", {names[action]}" if action in names else ""))
        if action == 4:
            self.terminate(s)
            return
        mode = {2: FlightMode.HOLD, 3: FlightMode.RTL, 5: FlightMode.LAND}.get(action)
        if mode is not None:
            self.failsafe = "geofence"
            self._enter(mode, s)

    def offboard_setpoint(self, sp: OffboardSetpoint, t_s: float) -> None:
        self.offboard_sp = sp
        self.offboard_t_s = t_s

    def offboard_keepalive(self, t_s: float) -> None:
        """A direct motor command counts as an offboard signal (as PX4 <= 1.13 actuator controls)."""
        self.offboard_t_s = t_s
        if self.offboard_sp is None:
            self.offboard_sp = TrajectorySetpoint()

    # ---- mode entry ----------------------------------------------------------------------
    def _enter(self, mode: FlightMode, s: Sensed, z_target_ned_m: float | None = None) -> None:
        if mode is not self.mode:
            self._say(SEV_INFO, f"Mode: {mode.name.capitalize()}")
        self.mode = mode
        p, v = s.p_ned_m, s.v_ned_m_s
        lim = self._limits()
        if mode is FlightMode.TAKEOFF:
            alt = self.params.get("MIS_TAKEOFF_ALT")
            z = z_target_ned_m if z_target_ned_m is not None else min(self.home_ned_m[2], p[2]) - alt
            self._auto = cr.Auto((p[0], p[1], z), Reference(p, (0.0, 0.0, 0.0) if self.landed else v))
        elif mode is FlightMode.MISSION and self.navigator is not None:
            self.navigator.start(self.landed)
            self.leg = None
            self._auto = cr.Auto(
                stopping_point(p, v, lim), Reference(p, (0.0, 0.0, 0.0) if self.landed else v)
            )
        elif mode in (FlightMode.HOLD, FlightMode.LAND, FlightMode.MISSION, FlightMode.ORBIT):
            self._auto = cr.Auto(stopping_point(p, v, lim), Reference(p, v))
        elif mode is FlightMode.RTL:
            climb_z = min(p[2], self.home_ned_m[2] - self.params.get("RTL_RETURN_ALT"))
            self._auto = cr.Auto((p[0], p[1], climb_z), Reference(p, v), rtl_phase="climb")
        else:
            self._auto = None

    # ---- the tick ------------------------------------------------------------------------
    def update(self, s: Sensed, dt_s: float) -> Setpoint:
        self._battery(s)
        lost = s.t_s - self.offboard_t_s > self.params.get("COM_OF_LOSS_T")
        if self.armed and self.mode is FlightMode.OFFBOARD and lost:
            self._offboard_lost(s)
        self.land = land_detect(
            self.land,
            s.t_s,
            self.engaged,
            s.on_ground,
            s.v_ned_m_s[2],
            self.last_thrust_cmd_N,
            self.hover_thrust_N,
        )
        if self.landed and self.mode is FlightMode.MISSION and self.navigator is not None:
            self.navigator.on_landed()
        self.constraints = FREE
        if not self.armed:
            self.engaged = False
            self.takeoff_state = TakeoffState()
            return Stop()
        docked = s.docked or s.dock_pose
        if not self.landed:
            self.flown_since_arming = True
        wants = self.landed and not docked and self._wants_lift(s)
        self._takeoff_handling(s, dt_s, wants)
        if docked:
            self.engaged = False
            return Stop()
        if self.landed:
            run = wants and self.takeoff_state.phase >= TakeoffPhase.RAMPUP
            if self.engaged and not run:
                self.engaged = False
                self.landed_t_s = s.t_s
                if self.flown_since_arming:
                    self._say(SEV_INFO, "Landing detected")
            else:
                self.engaged = run
        else:
            self.engaged = True
        if self.landed and not self.engaged:
            self._auto_disarm(s)
            return Idle() if self.armed else Stop()
        sp = self._mode_setpoint(s, dt_s)
        if self.landed and isinstance(sp, TrajectorySetpoint):
            return on_the_ground(sp, yaw_of(s.q_ned_frd))
        return sp

    def _takeoff_handling(self, s: Sensed, dt_s: float, wants: bool) -> None:
        """PX4's TakeoffHandling (``takeoff.py``): the phase, and this tick's limits."""
        skip = self.mode is FlightMode.OFFBOARD and isinstance(
            self.offboard_sp, AttitudeSetpoint | RateSetpoint
        )
        self.takeoff_state, self.constraints = takeoff_step(
            self.takeoff_state, self.params, s.t_s, dt_s, self.landed, wants, skip,
            self.mode is FlightMode.TAKEOFF, self.hover_thrust_N, self.gravity_m_s2,
        )  # fmt: skip

    def _wants_lift(self, s: Sensed) -> bool:
        if self.mode is FlightMode.TAKEOFF:
            return True
        if self.mode is FlightMode.MISSION:
            return self.navigator is not None and self.navigator.wants_lift()
        if self.mode is not FlightMode.OFFBOARD:
            return False
        sp = self.offboard_sp
        if isinstance(sp, TrajectorySetpoint):
            vz, z, az = sp.v_ned_m_s[2], sp.p_ned_m[2], sp.a_ned_m_s2[2]
            return (
                (math.isfinite(vz) and vz < -0.1)
                or (math.isfinite(z) and z < s.p_ned_m[2] - 0.2)
                or (math.isfinite(az) and az < -0.1)
            )
        if isinstance(sp, AttitudeSetpoint | RateSetpoint):
            return sp.thrust_N > 1.05 * self.hover_thrust_N
        return False

    def _mode_setpoint(self, s: Sensed, dt_s: float) -> Setpoint:
        mode = self.mode
        if mode is FlightMode.OFFBOARD:
            return self.offboard_sp if self.offboard_sp is not None else TrajectorySetpoint(p_ned_m=s.p_ned_m)
        a = self._auto
        if a is None:
            self._enter(mode, s)
            a = self._auto
            assert a is not None
        if mode is FlightMode.MISSION and self.navigator is not None:
            return self._mission_setpoint(s, dt_s)
        if mode is FlightMode.ORBIT and self.orbit is not None:
            return self._orbit_setpoint(s, dt_s)
        if mode is FlightMode.LAND or a.rtl_phase == "land":
            a.ref = advance(a.ref, (a.target[0], a.target[1], s.p_ned_m[2]), self._limits(), dt_s)
            land_v = self.params.get("MPC_LAND_SPEED")
            return TrajectorySetpoint(
                p_ned_m=(a.ref.p_ned_m[0], a.ref.p_ned_m[1], NAN),
                v_ned_m_s=(a.ref.v_ned_m_s[0], a.ref.v_ned_m_s[1], land_v),
            )
        cruise = mode in (FlightMode.RTL, FlightMode.HOLD)  # Return and reposition at MPC_XY_CRUISE
        # the take-off reference climbs no faster than the ramp lets the Cobot (it waits for it)
        v_up = self.constraints.speed_up_m_s if mode is FlightMode.TAKEOFF else math.inf
        a.ref = advance(a.ref, a.target, self._limits(cruise, v_up), dt_s)
        if (
            mode is FlightMode.TAKEOFF
            and reached(a.ref, a.target, 0.05)
            and abs(s.p_ned_m[2] - a.target[2]) < 0.3
        ):
            self._say(SEV_INFO, "Takeoff complete")
            self.mode = FlightMode.HOLD
            self._say(SEV_INFO, "Mode: Hold")
        elif mode is FlightMode.RTL and reached(a.ref, a.target, 0.05):
            if a.rtl_phase == "climb":
                a.rtl_phase = "return"
                n, e, self.rtl_to = self._rtl_destination(s.p_ned_m)
                a.target = (n, e, a.target[2])
            elif a.rtl_phase == "return":
                a.rtl_phase = "land"
                self._say(SEV_INFO, f"Return: landing at {self.rtl_to}")
        return TrajectorySetpoint(
            p_ned_m=a.ref.p_ned_m, v_ned_m_s=a.ref.v_ned_m_s, a_ned_m_s2=(NAN, NAN, a.ref.a_ned_m_s2[2])
        )

    def nav_params(self) -> NavParams:
        g = self.params.get
        return NavParams(
            g("NAV_ACC_RAD"), g("NAV_MC_ALT_RAD"), math.radians(g("MIS_YAW_ERR")), g("MIS_TAKEOFF_ALT"),
            min(g("MPC_XY_CRUISE"), g("MPC_XY_VEL_MAX")),
        )  # fmt: skip

    def _mission_setpoint(self, s: Sensed, dt_s: float) -> Setpoint:
        """AUTO.MISSION: the navigator's leg flown as the other auto modes fly their targets."""
        nav, a = self.navigator, self._auto
        assert nav is not None, "AUTO.MISSION without a navigator"
        assert a is not None, "AUTO.MISSION without its reference"
        leg = nav.step(s.t_s, s.p_ned_m, yaw_of(s.q_ned_frd), self.landed, self.home_ned_m, self.nav_params())
        self.leg = leg
        if leg.kind == "rtl":
            self._say(SEV_INFO, "Mission: return to launch")
            self._enter(FlightMode.RTL, s)
            return self._mode_setpoint(s, dt_s)
        v_xy = min(leg.speed_m_s, self.params.get("MPC_XY_VEL_MAX")) if leg.speed_m_s > 0.0 else None
        if leg.kind == "land":
            a.ref = advance(
                a.ref, (leg.target_ned_m[0], leg.target_ned_m[1], s.p_ned_m[2]), self._limits(), dt_s
            )
            return TrajectorySetpoint(
                p_ned_m=(a.ref.p_ned_m[0], a.ref.p_ned_m[1], NAN),
                v_ned_m_s=(a.ref.v_ned_m_s[0], a.ref.v_ned_m_s[1], self.params.get("MPC_LAND_SPEED")),
                yaw_rad=leg.yaw_rad,
            )
        v_up = self.constraints.speed_up_m_s if leg.kind == "climb" else math.inf
        a.target = leg.target_ned_m
        a.ref = advance(a.ref, a.target, self._limits(True, v_up, v_xy), dt_s)
        return TrajectorySetpoint(
            p_ned_m=a.ref.p_ned_m,
            v_ned_m_s=a.ref.v_ned_m_s,
            a_ned_m_s2=(NAN, NAN, a.ref.a_ned_m_s2[2]),
            yaw_rad=leg.yaw_rad,
        )

    def _orbit_setpoint(self, s: Sensed, dt_s: float) -> Setpoint:
        """The orbit: the approach through the auto reference, then velocity control around."""
        o, a = self.orbit, self._auto
        assert o is not None, "ORBIT without its circle"
        assert a is not None, "ORBIT without its reference"
        done = o.approach and reached(a.ref, a.target, orb.APPROACH_TOL_M)
        o, sp = orb.step(o, s.p_ned_m, done)
        self.orbit = o
        if sp.approach_target_ned_m is not None:
            a.target = sp.approach_target_ned_m
            a.ref = advance(a.ref, a.target, self._limits(cruise=True), dt_s)
            return TrajectorySetpoint(
                p_ned_m=a.ref.p_ned_m, v_ned_m_s=a.ref.v_ned_m_s,
                a_ned_m_s2=(NAN, NAN, a.ref.a_ned_m_s2[2]), yaw_rad=sp.yaw_rad,
            )  # fmt: skip
        a.ref = Reference(s.p_ned_m, (sp.v_ne_m_s[0], sp.v_ne_m_s[1], 0.0))  # where a later mode starts
        return TrajectorySetpoint(
            p_ned_m=(NAN, NAN, sp.z_ned_m),
            v_ned_m_s=(sp.v_ne_m_s[0], sp.v_ne_m_s[1], NAN),
            a_ned_m_s2=(sp.a_ne_m_s2[0], sp.a_ne_m_s2[1], NAN),
            yaw_rad=sp.yaw_rad,
            yawspeed_rad_s=sp.yawspeed_rad_s,
        )

    def _rtl_destination(self, p: Vec3) -> tuple[float, float, str]:
        """PX4's RTL_TYPE 0: the closest safe landing point, home or an uploaded rally point."""
        best = (self.home_ned_m[0], self.home_ned_m[1], "home")
        d_best = math.hypot(best[0] - p[0], best[1] - p[1])
        for i, (n, e) in enumerate(self.navigator.rally_ne() if self.navigator is not None else ()):
            d = math.hypot(n - p[0], e - p[1])
            if d < d_best:
                best, d_best = (n, e, f"rally point {i}"), d
        return best

    def _offboard_lost(self, s: Sensed) -> None:
        act = self.params.get_int("COM_OBL_RC_ACT")
        self.failsafe = "offboard loss"
        if act == 6:
            self._say(SEV_CRITICAL, "Failsafe: no offboard setpoints, terminating")
            self.terminate(s)
            return
        if act == 7:
            self._say(SEV_CRITICAL, "Failsafe: no offboard setpoints, disarming")
            self.disarm(s, force=True, reason="failsafe")
            self.mode = FlightMode.HOLD
            return
        mode = {3: FlightMode.RTL, 4: FlightMode.LAND}.get(act, FlightMode.HOLD)
        self._say(SEV_CRITICAL, f"Failsafe: no offboard setpoints, switching to {mode.name.capitalize()}")
        self._enter(mode, s)

    def _auto_disarm(self, s: Sensed) -> None:
        g = self.params.get
        if self.flown_since_arming:
            limit, why = g("COM_DISARM_LAND"), "auto disarm on land"
            since = self.landed_t_s
        else:
            limit, why = g("COM_DISARM_PRFLT"), "auto preflight disarming"
            since = self.armed_t_s
        if limit >= 0.0 and s.t_s - since >= limit:
            self.disarm(s, force=False, reason=why)

    def _battery(self, s: Sensed) -> None:
        g = self.params.get
        f = s.battery_fraction
        level = (
            3
            if f < g("BAT_EMERGEN_THR")
            else 2
            if f < g("BAT_CRIT_THR")
            else 1
            if f < g("BAT_LOW_THR")
            else 0
        )
        if level <= self.battery_level:
            return
        self.battery_level = level
        names = {1: "low", 2: "critical", 3: "emergency"}
        sev = {1: SEV_WARNING, 2: SEV_CRITICAL, 3: SEV_EMERGENCY}[level]
        self._say(sev, f"Battery {names[level]}: {f:.0%} remaining")
        act = self.params.get_int("COM_LOW_BAT_ACT")
        if not self.armed or self.landed:
            return
        if level == 2 and act in (1, 3) and self.mode is not FlightMode.LAND:
            self.failsafe = "battery critical"
            self._enter(FlightMode.RTL, s)
        elif level == 3 and act in (2, 3):
            self.failsafe = "battery emergency"
            self._enter(FlightMode.LAND, s)
