"""The pair: the one object that owns its state, and carries out what its parts decide.

:class:`PairController` holds the configuration (SINGLE_FLIGHT .. UNDOCKING), the roles (base,
top, leading IMU), what the companion holds of the rotors, the safety stop, the views of both
Cobots, and the frames it sends. Its parts are objects that decide on values and own only their
own dynamics:

* :class:`~companion.pair.rate_loop.RateLoop`: the rolling loop, one step per leading HIGHRES_IMU
  (snapshot in, rotor speeds and events out);
* :class:`~companion.pair.gcs_requests.GcsRequests`: the operator's requests, judged against a
  :class:`~companion.pair.gcs_requests.PairStatus` (actions out);
* the docking / undocking sequencers (``procedures.py``, ``undocking.py``: actions out);
* :class:`~companion.px4.motor_output.MotorOutput` (motor command frames, GCS copies) and
  :class:`~companion.px4.timesync.Timesync`.

No sockets and no clock: every input comes with the time it arrived (``now_s``, companion clock)
and frames leave through the :class:`~companion.px4.motor_output.Outbox` it was handed (the
router). The event loop (``companion.mainloop``) does the I/O.
"""

from __future__ import annotations

import math
from typing import Any

from companion.airframe.params import Airframe
from companion.control.allocation import ZERO_SPEEDS, torque_from_speeds
from companion.control.ground_estimate import CrrEstimate, CrrEstimator, GroundModel, GroundSample
from companion.pair import gcs_requests as g
from companion.pair.gcs_requests import GcsRequests, PairStatus
from companion.pair.procedures import (
    Action,
    Command,
    DirectSpeeds,
    Docking,
    Finished,
    MotorHold,
    Offboard,
    PairSense,
    RateControl,
    Report,
    Sequencer,
    set_mode_params,
)
from companion.pair.rate_loop import (
    BrakeAtRest,
    Creeping,
    Demand,
    ImuSample,
    LoopInput,
    MotorSpeeds,
    RateLoop,
    RollFinished,
    SetpointLost,
)
from companion.pair.safety_stop import Phase, SafetyStop
from companion.pair.state import PairConfig, PairFacts
from companion.pair.undocking import Undocking
from companion.px4.commands import CommandSender
from companion.px4.messages import Encoder
from companion.px4.motor_output import MotorOutput, Outbox
from companion.px4.offboard import OffboardStream
from companion.px4.timesync import Timesync
from companion.px4.vehicle_view import PX4_MAIN_AUTO, PX4_SUB_AUTO_LOITER, CobotView
from companion.settings import CompanionSettings
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

__all__ = ["IMU_INTERVAL_US", "Outbox", "PairController"]

Vec3 = tuple[float, float, float]
Speeds4 = tuple[float, float, float, float]

IMU_INTERVAL_US = 4000.0  # HIGHRES_IMU every 4 ms (250 Hz) on each Cobot link
# Undocking phases before the top Cobot has left the base: a failure there leaves the pair DOCKED.
UNDOCK_PHASES_STILL_DOCKED = ("upright", "release", "disarm_base", "lift")
# ... and those after the PEMs were told to release: they are engaged again before it is DOCKED
# (a released interface holds nothing once the pair rolls the top off its upright).
UNDOCK_PHASES_PEMS_RELEASED = ("release", "disarm_base", "lift")
NO_DIRECT = (ZERO_SPEEDS, ZERO_SPEEDS)


class PairController:
    def __init__(self, cfg: Airframe, settings: CompanionSettings, outbox: Outbox) -> None:
        self.cfg = cfg
        self.s = settings
        self.out = outbox
        self.enc = Encoder(settings.own_sysid, settings.own_compid)
        self.views = [CobotView(i, sysid) for i, sysid in enumerate(settings.cobot_sysids)]
        self.config = PairConfig.SINGLE_FLIGHT
        self.entered_s = 0.0
        self.base, self.top, self.imu = settings.base_index, settings.top_index, settings.imu_index
        # What the companion holds of the rotors, and what the running procedure asks of them.
        self.motor_hold = [False, False]
        self.rate_procedure: Vec3 | None = None  # a procedure's rate request (uprighting)
        self.direct_speeds: dict[int, Speeds4] = {}  # a procedure's lift
        self.procedure: Sequencer | None = None
        self.safety = SafetyStop(settings.watchdog, settings.cobot_sysids)
        # Why the last roll stopped without the operator asking (a safety stop, a setpoint stream
        # gone quiet): until the operator asks to roll again by command, setpoints do not restart it.
        self.roll_latched: str | None = None
        self.loop_delay_s = 0.0  # the round trip to the Cobots (the larger of their TIMESYNC medians)
        self.loop = RateLoop(cfg, settings.gains, settings.roll, settings.loop)
        self.roll = self.loop.roll  # the roll asked and the distance rolled (the loop's supervisor)
        # The ground's C_rr learnt while rolling steadily (sent as SHAPESHIFTER_GROUND_ESTIMATE).
        self.ground = CrrEstimator(GroundModel.from_airframe(cfg), settings.ground)
        self._ground_pos: Vec3 | None = None  # the last position handed to it (new ones only)
        self.ground_sent = 0
        self.requests = GcsRequests(settings.own_sysid, settings.guards, self.roll)
        self.motors = MotorOutput(
            self.enc,
            settings.motor_message,
            settings.motor_echo_hz,
            cfg.cobot.max_rotor_speed_rad_s(cfg.world),
        )
        self.timesync = Timesync(self.enc, settings.timesync_period_s)
        self.streams = [
            OffboardStream(settings.offboard_rate_hz, settings.docking.prestream_s) for _ in self.views
        ]
        self.commands = CommandSender()
        self._tokens: dict[int, tuple[Sequencer | None, str]] = {}
        cob = cfg.cobot
        lift_N = settings.docking.lift_thrust_factor * cob.mass_kg * cfg.world.gravity_m_s2 / cob.rotor_count
        self.lift_speed_rad_s = math.sqrt(lift_N / cob.k_t(cfg.world))
        self._next = {"heartbeat": 0.0, "configuration": 0.0, "procedure": 0.0, "hold": 0.0}
        self.counters = dict.fromkeys(("bad_imu", "bad_setpoints", "refusals", "zero_setpoints_ignored"), 0)
        self.transitions: list[tuple[float, str]] = []
        self.reports: list[str] = []

    # ----------------------------------------------------------------- reporting
    def report(self, text: str, severity: int = d.MAV_SEVERITY_INFO) -> None:
        self.reports.append(text)
        del self.reports[:-50]
        for raw in self.enc.statustext(text, severity):
            self.out.send_to_gcs(raw)

    def link_ok_bits(self, now_s: float) -> int:
        bits = 0
        for i, v in enumerate(self.views):
            if v.link_ok(now_s, self.s.link_health_timeout_s):
                bits |= 1 << i
        return bits

    def send_configuration(self, now_s: float) -> None:
        lead = self.views[self.imu]
        raw = self.enc.configuration(
            lead.imu_time_us or 0,
            int(self.config),
            lead.sysid,
            self.views[self.base].sysid,
            self.views[self.top].sysid,
            self.link_ok_bits(now_s),
            self.safety_stop,
            self.roll.distance_m,
            [v.sysid for v in self.views],
            [self.out.withheld(v.sysid, v.compid) & 0xFFFFFFFF for v in self.views],
            self.roll.limits.max_rate_rad_s,
        )
        self._to_all(raw)

    def _to_all(self, raw: bytes) -> None:
        self.out.send_to_gcs(raw)
        for i in range(len(self.views)):
            self.out.send_to_cobot(i, raw)

    def facts(self, now_s: float) -> PairFacts:
        omega = self.loop.omega_P
        return PairFacts(
            tuple(v.facts(now_s, self.s.link_health_timeout_s) for v in self.views),
            self.base,
            self.top,
            None if omega is None else max(abs(w) for w in omega),
        )

    def status(self, now_s: float) -> PairStatus:
        return PairStatus(
            self.config,
            self.base,
            self.top,
            self.imu,
            tuple(v.sysid for v in self.views),
            self.facts(now_s),
            self.roll.mode,
            self.roll_latched,
        )

    # ----------------------------------------------------------------- transitions
    def _enter(self, new: PairConfig, now_s: float, why: str) -> None:
        old = self.config
        if new == old:
            return
        self.config = new
        self.entered_s = now_s
        if new != PairConfig.DOCKED:
            self.roll_latched = None  # rolling (asked), docking, undocking, flying: a new start
        self.transitions.append((now_s, new.name))
        self.report(f"configuration {old.name} -> {new.name}: {why}")
        if new == PairConfig.DOCKING:
            self.procedure = Docking(self.base, self.top, self.s.docking, self.cfg.world.body_radius_m)
        elif new == PairConfig.UNDOCKING:
            self.procedure = Undocking(
                self.base, self.top, self.s.docking, self.cfg.world.body_radius_m, self.lift_speed_rad_s
            )
            self.rate_procedure = None
            self.loop.reset_pi()
            self.safety.clear()
        elif new == PairConfig.ROLLING:
            self.loop.reset_pi()
            self.safety.clear()
            self.roll.idle()
            for i, v in enumerate(self.views):
                self.motor_hold[i] = True
                if not v.armed:
                    self._command(None, i, d.MAV_CMD_COMPONENT_ARM_DISARM, (1.0,), f"arm {v.sysid}")
        elif new == PairConfig.DOCKED:
            self.procedure = None
            self.rate_procedure = None
            self.direct_speeds.clear()
            self.motor_hold = [True, True]
            if old == PairConfig.DOCKING:
                self.roll.reset()
                self.ground.reset()  # the rolled distance starts again: so does the track
        elif new == PairConfig.SINGLE_FLIGHT:
            self.ground.reset()
            self.procedure = None
            self.rate_procedure = None
            self.direct_speeds.clear()
            self.motor_hold = [False, False]
            self.safety.clear()
        self.send_configuration(now_s)

    def _abort_docking(self, now_s: float, why: str) -> None:
        top, base = self.views[self.top], self.views[self.base]
        # The top may be in OFFBOARD although its last HEARTBEAT (1 Hz) does not say so yet: once
        # the stream ran, hand it to AUTO.LOITER anyway (harmless if it is in Hold already), so
        # that it never waits in OFFBOARD for the offboard-loss failsafe.
        if top.in_offboard or self.streams[self.top].setpoint is not None:
            self._command(
                None,
                self.top,
                d.MAV_CMD_DO_SET_MODE,
                set_mode_params(PX4_MAIN_AUTO, PX4_SUB_AUTO_LOITER),
                "loiter after abort",
            )
        self.streams[self.top].stop()
        if base.dock_pose and not top.docked:
            self._command(None, self.base, loader.CMD_DOCK_PREPARE, (0.0,), "base back on its feet")
        self._enter(PairConfig.SINGLE_FLIGHT, now_s, why)

    # ----------------------------------------------------------------- commands to Cobots
    def _command(
        self, proc: Sequencer | None, index: int, command: int, params: tuple[float, ...], tag: str
    ) -> None:
        v = self.views[index]
        token = self.commands.send(index, v.sysid, v.compid, command, params)
        self._tokens[token] = (proc, tag)

    def _flush_commands(self, now_s: float) -> None:
        for pc in self.commands.due(now_s):
            raw = self.enc.command_long(
                pc.target_system, pc.target_component, pc.command, pc.confirmation, pc.params
            )
            self.out.send_to_cobot(pc.index, raw)
        for token in list(self._tokens):
            result = self.commands.outcome(token)
            if result is None:
                continue
            proc, tag = self._tokens.pop(token)
            if proc is not None:
                proc.on_result(tag, result)
            elif result != d.MAV_RESULT_ACCEPTED:
                self.report(f"{tag}: refused (result {result})", d.MAV_SEVERITY_WARNING)

    # ----------------------------------------------------------------- inputs from the Cobots
    def on_cobot_frame(self, index: int, compid: int, seq: int, msg: Any | None, now_s: float) -> bool:
        """A frame from Cobot ``index``'s own system (``msg`` decoded, or None: only forwarded).

        Returns False for a TIMESYNC reply that answers someone else (the caller forwards it).
        """
        view = self.views[index]
        view.last_rx_s = now_s
        view.health.on_seq(view.sysid, compid, seq)
        self.safety.watch.on_message(index, now_s)
        if msg is None:
            return True
        t = msg.get_type()
        if t == "HIGHRES_IMU":
            gyro = (msg.xgyro, msg.ygyro, msg.zgyro)
            if not all(math.isfinite(x) and abs(x) < 1e3 for x in gyro):
                self.counters["bad_imu"] += 1
                return True
            view.update(msg, now_s)
            self.safety.watch.on_imu(index, msg.time_usec, now_s)
            if index == self.safety.clock(self.imu):
                self._on_clocking_imu(index, ImuSample(msg.time_usec, gyro, now_s))
            return True
        if t == "TIMESYNC":
            reply = self.timesync.answer(msg, now_s)
            if reply is not None:
                # Answered after everything before it was handled (the lockstep contract).
                self.out.send_to_cobot(index, reply)
                return True
            if not self.timesync.on_reply(index, msg, now_s, view.health):
                return False
            rtts = [v.health.rtt_median_s for v in self.views]
            self.loop_delay_s = max((r for r in rtts if r is not None), default=0.0)
            return True
        if t == "COMMAND_ACK":
            if msg.target_system in (0, self.s.own_sysid):
                self.commands.on_ack(msg.get_srcSystem(), msg.command, msg.result, now_s)
            return True
        if t == "HEARTBEAT" and msg.type not in (d.MAV_TYPE_GCS, d.MAV_TYPE_ONBOARD_CONTROLLER):
            last = view.last_heartbeat_s
            if last is None or now_s - last > 3.0:
                # First heard (or back after a gap): ask for the IMU the rolling loop runs on.
                self._command(
                    None,
                    index,
                    d.MAV_CMD_SET_MESSAGE_INTERVAL,
                    (float(d.MAVLINK_MSG_ID_HIGHRES_IMU), IMU_INTERVAL_US),
                    "HIGHRES_IMU at 250 Hz",
                )
        view.update(msg, now_s)
        return True

    # ----------------------------------------------------------------- the rolling loop
    def holding(self) -> bool:
        """DOCKED with both Cobots armed: the rate loop holds omega = 0 (a brake, e.g. on a slope)."""
        return self.config == PairConfig.DOCKED and all(v.armed for v in self.views)

    def controlling(self) -> bool:
        return not self.safety_stop and (
            self.config == PairConfig.ROLLING
            or (self.config == PairConfig.UNDOCKING and self.rate_procedure is not None)
            or self.holding()
        )

    def _demand(self) -> Demand:
        """What the pair asks of the rotors now (the rolling loop's ``demand``)."""
        if not (self.motor_hold[0] or self.motor_hold[1]):
            return Demand.NONE
        if self.safety.active:
            both = self.views[0].armed and self.views[1].armed  # one side alone would lift the pair
            if not both or self.safety.phase is Phase.ZERO:
                return Demand.ZERO_TORQUE
            return Demand.BRAKE if self.safety.phase is Phase.BRAKING else Demand.HOLD
        if self.controlling():
            if not (self.views[0].armed and self.views[1].armed):
                # Both Cobots' rotors are needed for a pure torque (f_cmd = 0): with one side
                # still disarmed the other would lift the pair. Hold zero until both are armed.
                return Demand.WAIT_ARMED
            if self.config == PairConfig.ROLLING:
                return Demand.ROLL
            return Demand.RATE if self.config == PairConfig.UNDOCKING else Demand.HOLD
        return Demand.DIRECT

    def _on_clocking_imu(self, index: int, imu: ImuSample) -> None:
        """A sample of the IMU that clocks the loop: the leading one, or in a brake the one in use."""
        now_s = imu.received_s
        demand = self._demand()
        learn_bias = (
            demand == Demand.DIRECT
            and self.config == PairConfig.DOCKED
            and now_s - self.entered_s >= self.s.loop.bias_settle_s
        )
        direct = self.direct_speeds
        out = self.loop.step(
            LoopInput(
                imu,
                demand,
                self.config,
                self.top,
                index,
                index == self.imu,
                learn_bias,
                self.rate_procedure,
                (direct.get(0, ZERO_SPEEDS), direct.get(1, ZERO_SPEEDS)) if direct else NO_DIRECT,
                self.loop_delay_s,
            )
        )
        for event in out.events:
            if isinstance(event, SetpointLost):
                self.roll_latched = event.reason  # the setpoint stream went quiet mid-roll
        if out.motors is not None:
            self._send_motors(out.motors, imu.time_us, now_s)
        self._learn_ground(index, demand, out.motors, imu)
        for event in out.events:
            if isinstance(event, RollFinished):
                self._enter(PairConfig.DOCKED, now_s, event.reason)
            elif isinstance(event, BrakeAtRest):
                self.report(self.safety.at_rest(event.rolled_m), d.MAV_SEVERITY_CRITICAL)
            elif isinstance(event, Creeping) and self.safety.source is not None:
                self.report(self.safety.creeping(event.omega_y_rad_s), d.MAV_SEVERITY_CRITICAL)

    def _learn_ground(self, index: int, demand: Demand, motors: MotorSpeeds | None, imu: ImuSample) -> None:
        """Feed the C_rr estimator with what this sample commanded; send a new estimate to the GCS."""
        omega = self.loop.omega_P
        if demand != Demand.ROLL or motors is None or index != self.imu or omega is None:
            self.ground.interrupt()
            return
        view = self.views[self.imu]
        pos = view.local_ned_m
        if pos is self._ground_pos:
            pos = None  # no new LOCAL_POSITION_NED since the last sample
        else:
            self._ground_pos = pos
        speeds = motors.speeds_rad_s
        tau = torque_from_speeds(self.loop.alloc, speeds[self.top], speeds[self.base])
        roll = self.roll
        est = self.ground.update(
            GroundSample(
                imu.time_us * 1e-6,
                omega[1],
                roll.omega_cmd[1],
                roll.alpha_cmd_y_rad_s2,
                tau[1],
                roll.distance_m,
                pos,
            )
        )
        if est is not None:
            self._send_ground(est, imu.time_us)

    def _send_ground(self, est: CrrEstimate, time_us: int) -> None:
        raw = self.enc.ground_estimate(
            time_us,
            est.north_m,
            est.east_m,
            est.crr,
            est.crr_sigma,
            est.slope_rad,
            est.distance_m,
            est.samples,
        )
        self.out.send_to_gcs(raw)
        self.ground_sent += 1

    def _send_motors(self, m: MotorSpeeds, time_us: int, now_s: float) -> None:
        order = (self.top, self.base)
        self.motors.send(
            self.out, m.speeds_rad_s, m.zero_torque, time_us, now_s, order, self.motor_hold, self.views
        )

    def _hold_without_imu(self, now_s: float) -> None:
        """An IMU clocks the motor commands; when none can, hold zero speeds ourselves."""
        clock = self.safety.clock(self.imu)
        if not self.safety.watch.reachable(clock, now_s):
            last = self.views[clock].last_imu_s
            t_us = (self.loop.last_time_us or 0) + int((now_s - (last or now_s)) * 1e6)
            self._send_motors(MotorSpeeds((ZERO_SPEEDS, ZERO_SPEEDS), zero_torque=True), t_us, now_s)

    # ----------------------------------------------------------------- safety
    @property
    def safety_stop(self) -> bool:
        return self.safety.active

    @property
    def safety_reason(self) -> str:
        return self.safety.reason

    def _watchdog(self, now_s: float) -> None:
        why = self.safety.fault(now_s, self.imu)
        if why is None:
            return
        said = self.safety.trigger(why, now_s, self.imu)
        self.roll_latched = why
        self.motor_hold = [True, True]
        if not self.safety.braking:
            zero = MotorSpeeds((ZERO_SPEEDS, ZERO_SPEEDS), zero_torque=True)
            self._send_motors(zero, self.loop.last_time_us or 0, now_s)
            self.roll.idle()
        self.report(said, d.MAV_SEVERITY_CRITICAL)
        self._enter(PairConfig.DOCKED, now_s, why)

    def _watch_stop(self, now_s: float) -> None:
        """In a safety stop: the brake's IMU still there? The links back (said once)?"""
        moved = self.safety.check_source(now_s)
        if moved is not None:
            if not self.safety.braking:
                self.roll.idle()
            self.report(moved, d.MAV_SEVERITY_CRITICAL)
        recovered = self.safety.recovery(now_s, self.imu)
        if recovered is not None:
            self.report(recovered, d.MAV_SEVERITY_NOTICE)

    # ----------------------------------------------------------------- the operator's requests
    def on_gcs_message(self, msg: Any, now_s: float) -> None:
        for action in self.requests.handle(msg, self.status(now_s), now_s):
            self._do_request(action, now_s)

    def _do_request(self, a: g.GcsAction, now_s: float) -> None:
        if isinstance(a, g.Ack):
            self.out.send_to_gcs(
                self.enc.command_ack(a.command, a.result, a.target_system, a.target_component)
            )
        elif isinstance(a, Report):
            self.report(a.text, a.severity)
        elif isinstance(a, g.Count):
            self.counters[a.name] += 1
        elif isinstance(a, g.SetRoles):
            self.base, self.top, self.imu = a.base, a.top, a.imu
        elif isinstance(a, g.Enter):
            self._enter(a.config, now_s, a.why)
        elif isinstance(a, g.AbortDocking):
            self._abort_docking(now_s, a.why)
        elif isinstance(a, g.StopRoll):
            self.roll.stop(now_s, a.why)
        elif isinstance(a, g.RollRate):
            self.roll.set_rate(a.omega_P_rad_s, now_s)
        elif isinstance(a, g.RollDistance):
            self.roll.roll_distance(a.distance_m, a.rate_rad_s, now_s)
        elif isinstance(a, g.ClearLatch):
            self.roll_latched = None

    # ----------------------------------------------------------------- docking and undocking
    def _run_procedure(self, now_s: float) -> None:
        proc = self.procedure
        assert proc is not None
        sense = PairSense(self.roll.angle_rad, self.loop.omega_P)
        for action in proc.step(now_s, self.views, sense):
            self._do_procedure(proc, action, now_s)

    def _do_procedure(self, proc: Sequencer, action: Action, now_s: float) -> None:
        if isinstance(action, Command):
            self._command(proc, action.index, action.command, action.params, action.tag)
        elif isinstance(action, Offboard):
            if action.setpoint is None:
                self.streams[action.index].stop()
            else:
                self.streams[action.index].set(action.setpoint, now_s)
        elif isinstance(action, MotorHold):
            self.motor_hold[action.index] = action.hold
        elif isinstance(action, RateControl):
            self.rate_procedure = action.omega_des_P_rad_s
        elif isinstance(action, DirectSpeeds):
            if action.speeds_rad_s is None:
                self.direct_speeds.pop(action.index, None)
            else:
                self.direct_speeds[action.index] = action.speeds_rad_s
        elif isinstance(action, Report):
            self.report(action.text, action.severity)
        elif isinstance(action, Finished):
            self._procedure_finished(proc, action, now_s)

    def _procedure_finished(self, proc: Sequencer, fin: Finished, now_s: float) -> None:
        self.procedure = None
        self.rate_procedure = None
        if isinstance(proc, Docking):
            if fin.ok:
                self._enter(PairConfig.DOCKED, now_s, fin.reason)
            else:
                self._abort_docking(now_s, fin.reason)
        elif fin.ok:
            self._enter(PairConfig.SINGLE_FLIGHT, now_s, fin.reason)
        elif proc.phase in UNDOCK_PHASES_STILL_DOCKED:
            if proc.phase in UNDOCK_PHASES_PEMS_RELEASED:
                for i in (self.top, self.base):
                    tag = f"PEMs of Cobot {self.views[i].sysid} engaged again"
                    self._command(None, i, loader.CMD_PEM, (1.0, 0.0), tag)
                self.report("undocking: the pair stays latched, PEMs of both Cobots engaged again")
            self._enter(PairConfig.DOCKED, now_s, fin.reason)
        else:
            self._enter(PairConfig.SINGLE_FLIGHT, now_s, fin.reason)

    # ----------------------------------------------------------------- periodic work
    def _found_docked(self, now_s: float) -> None:
        """Both Cobots report docked to each other (e.g. the companion restarted): adopt DOCKED."""
        a, b = self.views
        if not (
            a.docked
            and b.docked
            and a.link_ok(now_s, self.s.link_health_timeout_s)
            and b.link_ok(now_s, self.s.link_health_timeout_s)
        ):
            return
        if a.partner_sysid not in (0, b.sysid) or b.partner_sysid not in (0, a.sysid):
            return
        if a.dock_pose != b.dock_pose:
            self.base = 0 if a.dock_pose else 1
            self.top = 1 - self.base
        self.roll.reset()
        self._enter(PairConfig.DOCKED, now_s, "found docked (both Cobots report docked)")

    def tick(self, now_s: float) -> None:
        nx = self._next
        if self.config == PairConfig.SINGLE_FLIGHT:
            self._found_docked(now_s)
        if self.controlling():
            self._watchdog(now_s)
        elif self.safety.active:
            self._watch_stop(now_s)
        if any(self.motor_hold) and now_s >= nx["hold"]:
            nx["hold"] = now_s + self.s.hold_period_s
            self._hold_without_imu(now_s)
        for i, stream in enumerate(self.streams):
            if stream.due(now_s) and stream.setpoint is not None:
                v = self.views[i]
                self.out.send_to_cobot(
                    i, self.enc.position_target(stream.setpoint, int(now_s * 1000), v.sysid, v.compid)
                )
                stream.sent(now_s)
        if self.procedure is not None and now_s >= nx["procedure"]:
            nx["procedure"] = now_s + self.s.procedure_period_s
            self._run_procedure(now_s)
        self._flush_commands(now_s)
        if now_s >= nx["heartbeat"]:
            nx["heartbeat"] = now_s + self.s.heartbeat_period_s
            self._to_all(self.enc.heartbeat(d.MAV_STATE_CRITICAL if self.safety_stop else d.MAV_STATE_ACTIVE))
        if now_s >= nx["configuration"]:
            nx["configuration"] = now_s + self.s.configuration_period_s
            self.send_configuration(now_s)
        for i, raw in enumerate(self.timesync.probes(now_s, len(self.views))):
            self.out.send_to_cobot(i, raw)

    def counters_dict(self) -> dict[str, object]:
        c = self.counters
        return {
            "imu_steps": self.loop.steps,
            "bad_imu": c["bad_imu"] + self.loop.bad_samples,
            "bad_setpoints": c["bad_setpoints"],
            "refusals": c["refusals"],
            "safety_stops": self.safety.count,
            "timesync_answered": self.timesync.answered,
            "motor_commands": self.motors.sent,
            "motor_echoes": self.motors.echoes,
            "zero_setpoints_ignored": c["zero_setpoints_ignored"],
            "configuration": self.config.name,
            "rolled_distance_m": self.roll.distance_m,
            "gyro_bias_P_rad_s": list(self.loop.bias.bias_P_rad_s),
            "loop_delay_s": self.loop_delay_s,
            "imu_missing_samples": list(self.safety.watch.missing_samples),
            "imu_longest_gap_s": [round(g, 3) for g in self.safety.watch.longest_gap_s],
            "imu_longest_quiet_s": [round(g, 3) for g in self.safety.watch.longest_quiet_s],
            "gains_in_use": [
                list(self.loop.gains_in_use.kp_Nm_s_rad),
                list(self.loop.gains_in_use.ki_Nm_rad),
            ],
            "command_timeouts": self.commands.timeouts,
            "ground_estimates": self.ground_sent,
            "ground_estimate": None
            if self.ground.state.latest is None
            else self.ground.state.latest._asdict(),
            "links": [
                {
                    "sysid": v.sysid,
                    "received": v.health.received,
                    "lost": v.health.lost,
                    "rtt_s": v.health.rtt_s,
                }
                for v in self.views
            ],
        }
