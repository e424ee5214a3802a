"""Docking and undocking as step sequencers that return actions as values (no I/O, no clock).

Each ``step(now_s, views, pair)`` looks at both :class:`~companion.px4.vehicle_view.CobotView` and
the pair's sensed roll angle, and returns :class:`Action` values for the companion to carry out
(commands with retries, offboard targets, motor hold, rate control, reports, the end). Command
outcomes come back through ``on_result(tag, result)``.

Docking (the paper's manoeuvre): the base Cobot is landed and disarmed; it turns onto its shell
(MAV_CMD_SHAPESHIFTER_DOCK_PREPARE 1); the top Cobot, flying, is switched to offboard position
control (setpoints streamed first), flies over the base at ``approach_height_m`` with the base's
heading (along a path at ``approach_speed_m_s`` / ``approach_accel_m_s2`` with its velocity fed
forward, ``approach.py``: a setpoint jumped 2 m saturates the vehicle's loops on Titan and leaves
a 10 s tail), the PEMs of both are engaged (unpowered: holding), and it descends at
``descent_rate_m_s`` (fed forward; waiting while it is more than ``centre_tolerance_m`` off the base's axis)
until both Cobots report docked in SHAPESHIFTER_DOCK_STATUS (touching without a latch, it climbs
``clear_height_m`` off the base's face and the docking fails); then the
companion holds both Cobots' motors (zero speeds) -- it owns them while docked.

Undocking: the pair is rolled back upright (the top Cobot above; roll angle = rolled distance / l
since docking, wrapped to +-pi) by the rolling controller, the PEMs are released on both, the base
is disarmed, the top's offboard stream is aimed ``lift_height_m`` up, the top is lifted off with
equal (torque-free) direct rotor speeds (the autopilot does not fly a docked vehicle: its
controller idles while docked); once the interface has opened the companion lets go of its
rotors and a DO_SET_MODE OFFBOARD hands them back to the flight controller (as PX4 does on every
accepted mode change), which climbs; the base turns back onto its feet (DOCK_PREPARE 0), and the
top is handed back in AUTO.LOITER (``undocking.py``). Every wait has a timeout; a failure ends
the procedure with its reason.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from companion.px4.offboard import OffboardSetpoint
from companion.px4.vehicle_view import PX4_MAIN_OFFBOARD, CobotView, delta_ned_m
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

from .approach import ApproachReference, approach_step

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Command:
    index: int
    command: int
    params: tuple[float, ...]
    tag: str


@dataclass(frozen=True, slots=True)
class Offboard:
    index: int
    setpoint: OffboardSetpoint | None  # None: stop streaming


@dataclass(frozen=True, slots=True)
class Report:
    text: str
    severity: int = d.MAV_SEVERITY_INFO


@dataclass(frozen=True, slots=True)
class MotorHold:
    """The companion holds (True) or hands back (False) Cobot ``index``'s motors."""

    index: int
    hold: bool


@dataclass(frozen=True, slots=True)
class RateControl:
    """Run the rolling controller at this body rate in P (None: zero speeds, no control)."""

    omega_des_P_rad_s: Vec3 | None


@dataclass(frozen=True, slots=True)
class DirectSpeeds:
    """Drive Cobot ``index``'s rotors at these speeds (PX4 order, rad/s); None: stop doing so."""

    index: int
    speeds_rad_s: tuple[float, float, float, float] | None


@dataclass(frozen=True, slots=True)
class Finished:
    ok: bool
    reason: str


Action = Command | Offboard | Report | MotorHold | RateControl | DirectSpeeds | Finished


@dataclass(frozen=True, slots=True)
class PairSense:
    """The pair's sensed roll: angle about y_P since docking (0 = top above), rate in P."""

    angle_rad: float
    omega_P_rad_s: Vec3 | None


@dataclass(frozen=True, slots=True)
class DockingParams:
    approach_height_m: float = 1.0
    # The path to the approach point (approach.py): within MPC_ACC_DOWN_MAX and far from Titan's
    # g, so the descent never asks for less than the thrust floor and the tilt never saturates.
    approach_speed_m_s: float = 0.5
    approach_accel_m_s2: float = 0.5
    align_tolerance_m: float = 0.06
    align_settle_s: float = 1.0
    descent_rate_m_s: float = 0.2
    max_descent_m: float = 1.6  # below the approach point, before giving up
    # The descent waits while the top is further than this off the base's axis (horizontally,
    # estimates low-passed over centre_tau_s): the funnels take it within 3 cm only.
    centre_tolerance_m: float = 0.015
    centre_tau_s: float = 0.3
    # Touching the base's face this long without a latch, the top climbs clear_height_m off it
    # before the docking ends: the autopilot's land detector would disarm it there (PX4: landed,
    # then COM_DISARM_LAND 2 s), and the base cannot turn back onto its feet under it.
    unlatched_contact_s: float = 0.5
    clear_height_m: float = 0.5
    lift_height_m: float = 1.5
    upright_tolerance_rad: float = 0.06
    upright_rate_rad_s: float = 0.8
    lift_thrust_factor: float = 1.3  # top's thrust / its weight while lifting off the base
    prestream_s: float = 0.6
    phase_timeout_s: float = 40.0
    # DOCK_PREPARE 1 answered TEMPORARILY_REJECTED (the base still turning back onto its feet, its
    # rotors still spinning down) is sent again this often, this many times, before it fails.
    prepare_retry_s: float = 0.5
    prepare_retries: int = 10


def set_mode_params(main: int, sub: int = 0) -> tuple[float, ...]:
    """DO_SET_MODE params for a PX4 main/sub mode."""
    return (float(d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED), float(main), float(sub))


def wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Sequencer:
    """Phase bookkeeping shared by both procedures."""

    name = "procedure"

    def __init__(self, base: int, top: int, params: DockingParams, body_radius_m: float) -> None:
        self.base = base
        self.top = top
        self.p = params
        self.body_radius_m = body_radius_m
        self.phase = "start"
        self.phase_start_s = 0.0
        self.last_step_s: float | None = None
        self.results: dict[str, int] = {}
        self.issued: set[str] = set()
        self.done = False
        self.ok = False
        self.since_s: float | None = None  # a condition's start, for settle timers

    def _enter(self, phase: str, now_s: float) -> None:
        self.phase = phase
        self.phase_start_s = now_s
        self.since_s = None

    def _held_for(self, cond: bool, now_s: float, duration_s: float) -> bool:
        if not cond:
            self.since_s = None
            return False
        if self.since_s is None:
            self.since_s = now_s
        return now_s - self.since_s >= duration_s

    def on_result(self, tag: str, result: int) -> None:
        self.results[tag] = result

    def _cmd(self, index: int, command: int, params: tuple[float, ...], tag: str) -> list[Action]:
        """A command issued once per tag."""
        if tag in self.issued:
            return []
        self.issued.add(tag)
        return [Command(index, command, params, tag)]

    def _accepted(self, tag: str) -> bool:
        return bool(self.results.get(tag) == d.MAV_RESULT_ACCEPTED)

    def _refused(self) -> str | None:
        for tag, r in self.results.items():
            if r != d.MAV_RESULT_ACCEPTED:
                why = "no answer after retries" if r < 0 else f"MAV_RESULT {r}"
                return f"{self.name} failed: {tag} refused ({why})"
        return None

    def _timed_out(self, now_s: float, limit_s: float | None = None) -> bool:
        return now_s - self.phase_start_s > (self.p.phase_timeout_s if limit_s is None else limit_s)

    def _finish(self, ok: bool, reason: str) -> list[Action]:
        self.done = True
        self.ok = ok
        sev = d.MAV_SEVERITY_INFO if ok else d.MAV_SEVERITY_ERROR
        return [Report(reason, sev), Finished(ok, reason)]

    def base_in_top_frame(self, views: Sequence[CobotView]) -> Vec3 | None:
        """The base's position in the top Cobot's local NED (through both global positions)."""
        top, base = views[self.top], views[self.base]
        if top.local_ned_m is None:
            return None
        delta = delta_ned_m(top, base, self.body_radius_m)
        if delta is None:
            return None
        return (top.local_ned_m[0] + delta[0], top.local_ned_m[1] + delta[1], top.local_ned_m[2] + delta[2])

    def step(self, now_s: float, views: Sequence[CobotView], pair: PairSense) -> list[Action]:
        if self.done:
            return []
        dt = 0.0 if self.last_step_s is None else max(0.0, now_s - self.last_step_s)
        self.last_step_s = now_s
        refused = self._refused()
        if refused:
            return self._finish(False, refused)
        return self._step(now_s, dt, views, pair)

    def _step(self, now_s: float, dt: float, views: Sequence[CobotView], pair: PairSense) -> list[Action]:
        raise NotImplementedError


class Docking(Sequencer):
    name = "docking"

    def __init__(self, base: int, top: int, params: DockingParams, body_radius_m: float) -> None:
        super().__init__(base, top, params, body_radius_m)
        self.descent_z_m = 0.0
        self.approach_ref: ApproachReference | None = None  # the path to the approach point
        self.off_axis_ne_m: tuple[float, float] | None = None  # low-passed, in the descent
        self.centre_waits = 0  # descent steps held while the top was off the base's axis
        self.touch_z_m = 0.0  # the top's height (local NED z) where it touched without a latch
        self.prepare_rejections = 0  # DOCK_PREPARE 1 answers TEMPORARILY_REJECTED, sent again
        self._prepare_again = False
        self._prepare_due_s: float | None = None

    def on_result(self, tag: str, result: int) -> None:
        """A base that cannot turn yet (TEMPORARILY_REJECTED: retry may succeed) is asked again."""
        temporary = result == d.MAV_RESULT_TEMPORARILY_REJECTED
        if tag == "dock_prepare" and temporary and self.prepare_rejections < self.p.prepare_retries:
            self.prepare_rejections += 1
            self.issued.discard(tag)
            self._prepare_again = True
            self._prepare_due_s = None
            return
        super().on_result(tag, result)

    def _off_axis_m(self, top_ned_m: Vec3, target: Vec3, dt: float) -> float:
        """The top's horizontal offset from the base's axis, each component low-passed (the
        estimates' noise averages out; a low-passed distance would not: its noise is all positive)."""
        n, e = top_ned_m[0] - target[0], top_ned_m[1] - target[1]
        if self.off_axis_ne_m is None:
            self.off_axis_ne_m = (n, e)
        else:
            k = min(1.0, dt / self.p.centre_tau_s)
            fn, fe = self.off_axis_ne_m
            self.off_axis_ne_m = (fn + (n - fn) * k, fe + (e - fe) * k)
        return math.hypot(*self.off_axis_ne_m)

    def _step(self, now_s: float, dt: float, views: Sequence[CobotView], pair: PairSense) -> list[Action]:
        base, top = views[self.base], views[self.top]
        p = self.p
        if self.phase == "start":
            self._enter("prepare_base", now_s)
            out: list[Action] = [Report(f"docking: Cobot {top.sysid} onto Cobot {base.sysid}")]
            if not base.dock_pose:
                out += self._cmd(self.base, loader.CMD_DOCK_PREPARE, (1.0,), "dock_prepare")
            return out
        if self.phase == "prepare_base":
            if base.dock_pose:
                if top.local_ned_m is None or top.yaw_rad is None:
                    return self._finish(False, f"docking failed: no position of Cobot {top.sysid}")
                self._enter("top_offboard", now_s)
                return [Offboard(self.top, OffboardSetpoint(top.local_ned_m, top.yaw_rad))]
            if self._timed_out(now_s, 15.0):
                return self._finish(False, f"docking failed: Cobot {base.sysid} not in dock pose after 15 s")
            if self._prepare_again:
                if self._prepare_due_s is None:
                    self._prepare_due_s = now_s + p.prepare_retry_s
                if now_s >= self._prepare_due_s:
                    self._prepare_again = False
                    return self._cmd(self.base, loader.CMD_DOCK_PREPARE, (1.0,), "dock_prepare")
            return []
        if self.phase == "top_offboard":
            if top.in_offboard:
                self._enter("align", now_s)
                return []
            if self._timed_out(now_s, 10.0):
                return self._finish(False, f"docking failed: Cobot {top.sysid} did not enter OFFBOARD")
            if now_s - self.phase_start_s >= p.prestream_s:
                return self._cmd(
                    self.top, d.MAV_CMD_DO_SET_MODE, set_mode_params(PX4_MAIN_OFFBOARD), "offboard"
                )
            return []
        target = self.base_in_top_frame(views)
        if target is None or base.yaw_rad is None or top.local_ned_m is None:
            if self._timed_out(now_s, 5.0):
                return self._finish(False, "docking failed: positions of both Cobots not reported")
            return []
        if self.phase == "align":
            approach = (target[0], target[1], target[2] - p.approach_height_m)
            ref = self.approach_ref or ApproachReference(top.local_ned_m)
            ref = approach_step(ref, approach, p.approach_speed_m_s, p.approach_accel_m_s2, dt)
            self.approach_ref = ref
            sp = OffboardSetpoint(ref.p_ned_m, base.yaw_rad, v_ff_ned_m_s=ref.v_ned_m_s)
            out = [Offboard(self.top, sp)]
            close = (
                math.dist(top.local_ned_m, approach) < p.align_tolerance_m and (top.speed_m_s or 0.0) < 0.1
            )
            if self._held_for(close, now_s, p.align_settle_s):
                self._enter("engage", now_s)
                out += self._cmd(self.top, loader.CMD_PEM, (1.0, 0.0), "pem_engage_top")
                out += self._cmd(self.base, loader.CMD_PEM, (1.0, 0.0), "pem_engage_base")
                self.descent_z_m = approach[2]
            elif self._timed_out(now_s):
                return self._finish(
                    False,
                    f"docking failed: Cobot {top.sysid} not over the base after {p.phase_timeout_s:.0f} s",
                )
            return out
        if self.phase == "engage":
            if self._accepted("pem_engage_top") and self._accepted("pem_engage_base"):
                self._enter("descend", now_s)
            elif self._timed_out(now_s, 5.0):
                return self._finish(False, "docking failed: PEM engage not acknowledged")
            return []
        if self.phase == "clear":
            up = self.touch_z_m - top.local_ned_m[2]
            if (up >= p.clear_height_m and not any(top.contact)) or self._timed_out(now_s, 10.0):
                return self._finish(False, "docking failed: no latch (PEMs did not hold); abort and retry")
            approach = (target[0], target[1], self.touch_z_m - p.clear_height_m - 0.1)
            return [Offboard(self.top, OffboardSetpoint(approach, base.yaw_rad))]
        if self.phase == "descend":
            touching = any(top.contact) and not top.docked
            if self._held_for(touching, now_s, p.unlatched_contact_s):
                self._enter("clear", now_s)
                self.touch_z_m = top.local_ned_m[2]
                return [Report(f"docking: Cobot {top.sysid} touched the base without a latch; lifting off")]
            if top.docked and base.docked:
                self._enter("latched", now_s)
                return [
                    MotorHold(self.top, True),
                    MotorHold(self.base, True),
                    *self._finish(True, "docking done: both Cobots report docked"),
                ]
            floor = target[2] - p.approach_height_m + p.max_descent_m
            off_m = self._off_axis_m(top.local_ned_m, target, dt)
            v_down = 0.0
            if off_m <= p.centre_tolerance_m:
                self.descent_z_m = min(floor, self.descent_z_m + p.descent_rate_m_s * dt)
                v_down = p.descent_rate_m_s if self.descent_z_m < floor else 0.0
            else:
                self.centre_waits += 1
            if self._timed_out(now_s, p.max_descent_m / p.descent_rate_m_s + 10.0):
                if off_m > p.centre_tolerance_m:
                    return self._finish(
                        False,
                        f"docking failed: Cobot {top.sysid} {100.0 * off_m:.1f} cm off the base's axis, "
                        f"not centred within {100.0 * p.centre_tolerance_m:.1f} cm; abort and retry",
                    )
                return self._finish(False, "docking failed: no latch (PEMs did not hold); abort and retry")
            down = OffboardSetpoint(
                (target[0], target[1], self.descent_z_m), base.yaw_rad, v_ff_ned_m_s=(0.0, 0.0, v_down)
            )
            return [Offboard(self.top, down)]
        return []
