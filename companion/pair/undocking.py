"""Undocking as a step sequencer (see ``procedures.py`` for the actions and the docking half).

Phases: upright (roll the pair until the top Cobot is above, angle = rolled distance / l wrapped
to +-pi, then hold still), release (both PEMs powered), disarm_base, lift (equal, torque-free
direct rotor speeds on the top, ramped over 0.5 s, until the interface opens: the autopilot does
not fly a docked vehicle), climb (the companion lets go of the top's rotors and sends DO_SET_MODE
OFFBOARD: as in PX4 an accepted mode change hands them back to the flight controller, which
flies the offboard target ``lift_height_m`` above the base), base_right (DOCK_PREPARE 0),
handback (top in AUTO.LOITER, offboard stream stopped).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from companion.px4.offboard import OffboardSetpoint
from companion.px4.vehicle_view import PX4_MAIN_AUTO, PX4_MAIN_OFFBOARD, PX4_SUB_AUTO_LOITER, CobotView
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

from .procedures import (
    Action,
    DirectSpeeds,
    DockingParams,
    MotorHold,
    Offboard,
    PairSense,
    RateControl,
    Report,
    Sequencer,
    Vec3,
    set_mode_params,
    wrap_pi,
)


class Undocking(Sequencer):
    name = "undocking"

    def __init__(
        self, base: int, top: int, params: DockingParams, body_radius_m: float, lift_speed_rad_s: float
    ) -> None:
        super().__init__(base, top, params, body_radius_m)
        self.lift_speed_rad_s = lift_speed_rad_s
        self.lift_target: Vec3 | None = None
        self.start_z_m: float | None = None

    def _step(self, now_s: float, dt: float, views: Sequence[CobotView], pair: PairSense) -> list[Action]:
        base, top = views[self.base], views[self.top]
        p = self.p
        if self.phase == "start":
            self._enter("upright", now_s)
            return [Report(f"undocking: Cobot {top.sysid} from Cobot {base.sysid}")]
        if self.phase == "upright":
            err = wrap_pi(pair.angle_rad)
            w = pair.omega_P_rad_s[1] if pair.omega_P_rad_s is not None else 0.0
            if self._held_for(abs(err) < p.upright_tolerance_rad and abs(w) < 0.05, now_s, 0.5):
                self._enter("release", now_s)
                return [
                    RateControl((0.0, 0.0, 0.0)),  # hold still while the PEMs release
                    *self._cmd(self.top, loader.CMD_PEM, (0.0, 0.0), "pem_release_top"),
                    *self._cmd(self.base, loader.CMD_PEM, (0.0, 0.0), "pem_release_base"),
                ]
            if self._timed_out(now_s, 30.0):
                return self._finish(False, f"undocking failed: pair not upright (off by {err:.2f} rad)")
            # Angle loop over the rate loop: rate toward upright, slowing down near it.
            rate = max(-p.upright_rate_rad_s, min(p.upright_rate_rad_s, -2.0 * err))
            return [RateControl((0.0, rate, 0.0))]
        if self.phase == "release":
            released = not any(top.pem_engaged) and not any(base.pem_engaged)
            if released and self._accepted("pem_release_top") and self._accepted("pem_release_base"):
                self._enter("disarm_base", now_s)
                return [
                    RateControl(None),
                    MotorHold(self.base, False),
                    *self._cmd(self.base, d.MAV_CMD_COMPONENT_ARM_DISARM, (0.0,), "disarm_base"),
                ]
            if self._timed_out(now_s, 10.0):
                return self._finish(False, "undocking failed: PEMs did not release")
            return []
        if self.phase == "disarm_base":
            if not base.armed and top.local_ned_m is not None and top.yaw_rad is not None:
                self._enter("lift", now_s)
                x, y, z = top.local_ned_m
                self.lift_target = (x, y, z - p.lift_height_m)
                # Aim the top's offboard stream up first: the moment it is free, its commander
                # sees a climb setpoint and keeps flying (no landed auto-disarm on the base).
                return [Offboard(self.top, OffboardSetpoint(self.lift_target, top.yaw_rad))]
            if self._timed_out(now_s, 10.0):
                return self._finish(False, f"undocking failed: Cobot {base.sysid} did not disarm")
            return []
        if self.phase == "lift":
            # The autopilot does not fly while docked: lift the top off with equal (torque-free)
            # rotor speeds, ramped up over 0.5 s, until the interface opens.
            if not top.docked:
                # Free: stop the direct speeds and hand the rotors back to the flight controller
                # with a mode change (PX4 ends direct motor control on every accepted one, also
                # to the mode already active); its offboard target is already the climb.
                self._enter("climb", now_s)
                return [
                    DirectSpeeds(self.top, None),
                    MotorHold(self.top, False),
                    *self._cmd(
                        self.top, d.MAV_CMD_DO_SET_MODE, set_mode_params(PX4_MAIN_OFFBOARD), "offboard"
                    ),
                ]
            if self._timed_out(now_s, 5.0):
                return self._finish(False, f"undocking failed: Cobot {top.sysid} did not lift off")
            ramp = min(1.0, (now_s - self.phase_start_s) / 0.5)
            n = self.lift_speed_rad_s * math.sqrt(ramp)
            return [DirectSpeeds(self.top, (n, n, n, n))]
        if self.phase == "climb":
            assert self.lift_target is not None
            up = top.local_ned_m is not None and top.local_ned_m[2] < self.lift_target[2] + 0.3
            if up and self._accepted("offboard"):
                self._enter("base_right", now_s)
                return self._cmd(self.base, loader.CMD_DOCK_PREPARE, (0.0,), "dock_prepare_off")
            if self._timed_out(now_s, 30.0):
                return self._finish(False, f"undocking failed: Cobot {top.sysid} did not climb")
            return []
        if self.phase == "base_right":
            if not base.dock_pose and self._accepted("dock_prepare_off"):
                self._enter("handback", now_s)
                return self._cmd(
                    self.top,
                    d.MAV_CMD_DO_SET_MODE,
                    set_mode_params(PX4_MAIN_AUTO, PX4_SUB_AUTO_LOITER),
                    "loiter",
                )
            if self._timed_out(now_s, 15.0):
                return self._finish(False, f"undocking failed: Cobot {base.sysid} not back on its feet")
            return []
        if self.phase == "handback":
            if self._accepted("loiter"):
                return [
                    Offboard(self.top, None),
                    *self._finish(True, "undocking done: both Cobots free to fly"),
                ]
            if self._timed_out(now_s, 10.0):
                return self._finish(False, f"undocking failed: Cobot {top.sysid} did not take AUTO.LOITER")
            return []
        return []
