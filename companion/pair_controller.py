"""The companion's logic for the pair: state machine, procedures, rolling control, safety.

No sockets and no clock: :class:`PairController` is handed decoded messages with the time they
arrived (``now_s``, companion clock) and an :class:`Outbox` to send frames through. The event loop
(``companion.app``) does the I/O.

The rolling loop runs on each HIGHRES_IMU of the leading Cobot: gyro (its FRD) -> P
(``top_to_pair_rate`` / ``base_to_pair_rate``) -> PI -> allocation -> four speeds per Cobot in
SHAPESHIFTER_MOTOR_COMMAND (PX4 motor order, rad/s), stamped with that IMU sample's vehicle time,
so in lockstep simulation it runs on vehicle time.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.config.geometry import base_to_pair_rate, top_to_pair_rate
from sitl_models.config.params import SimConfig

from .allocation import ZERO_SPEEDS, PairAllocation
from .commands import CommandSender
from .gyro_bias import RestBias
from .messages import Encoder
from .offboard import OffboardStream
from .pair_state import PairConfig, PairFacts, Refusal, request_transition
from .procedures import (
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
from .roll_control import RollInputError, RollPIState, roll_step
from .roll_supervisor import RollSupervisor
from .safety import rolling_fault
from .settings import MOTOR_MSG_LEGACY, CompanionSettings
from .undocking import Undocking
from .vehicle_view import PX4_MAIN_AUTO, PX4_SUB_AUTO_LOITER, CobotView

Vec3 = tuple[float, float, float]
IMU_INTERVAL_US = 4000.0  # HIGHRES_IMU every 4 ms (250 Hz) on each Cobot link


class Outbox(Protocol):
    def to_cobot(self, index: int, raw: bytes) -> None: ...

    def to_gcs(self, raw: bytes) -> None: ...


class PairController:
    def __init__(self, cfg: SimConfig, settings: CompanionSettings, outbox: Outbox) -> None:
        self.cfg = cfg
        self.s = settings
        self.out = outbox
        self.enc = Encoder(settings.own_sysid, settings.own_compid)
        self.alloc = PairAllocation.from_config(cfg)
        self.views = [CobotView(i, sysid) for i, sysid in enumerate(settings.cobot_sysids)]
        self.config = PairConfig.SINGLE_FLIGHT
        self.entered_s = 0.0
        self.bias = RestBias()
        self.base, self.top, self.imu = settings.base_index, settings.top_index, settings.imu_index
        self.streams = [
            OffboardStream(settings.offboard_rate_hz, settings.docking.prestream_s) for _ in self.views
        ]
        self.commands = CommandSender()
        self._tokens: dict[int, tuple[Sequencer | None, str]] = {}
        self.procedure: Sequencer | None = None
        self.motor_hold = [False, False]
        self.rate_procedure: Vec3 | None = None  # a procedure's rate request (uprighting)
        self.direct_speeds: dict[int, tuple[float, float, float, float]] = {}  # a procedure's lift
        cob = cfg.cobot
        lift_N = settings.docking.lift_thrust_factor * cob.mass_kg * cfg.world.gravity_m_s2 / cob.rotor_count
        self.lift_speed_rad_s = math.sqrt(lift_N / cob.k_t(cfg.world))
        self.pi = RollPIState()
        self.roll = RollSupervisor(cfg.pair.cylinder_radius_m, settings.roll)
        # Inertia about the contact line (rolling without slip): J_y + m l^2, for the feedforward.
        self.j_contact_kg_m2 = (
            cfg.pair_inertia_kg_m2()[1] + cfg.pair_mass_kg() * cfg.pair.cylinder_radius_m**2
        )
        self.safety_stop = False
        self.safety_reason = ""
        self.omega_P: Vec3 | None = None
        self.last_imu_us: int | None = None
        self.motor_seq = [0, 0]
        self._next = {"heartbeat": 0.0, "configuration": 0.0, "procedure": 0.0, "hold": 0.0, "timesync": 0.0}
        self._timesync_sent: dict[int, tuple[int, float]] = {}
        self.counters = {
            "imu_steps": 0,
            "bad_imu": 0,
            "bad_setpoints": 0,
            "refusals": 0,
            "safety_stops": 0,
            "timesync_answered": 0,
            "motor_commands": 0,
        }
        self.transitions: list[tuple[float, str]] = []
        self.reports: list[str] = []
        self._last_refusal_s = -1e9

    # ----------------------------------------------------------------- reporting
    def report(self, text: str, severity: int = d.MAV_SEVERITY_INFO) -> None:
        self.reports.append(text)
        del self.reports[:-50]
        for raw in self.enc.statustext(text, severity):
            self.out.to_gcs(raw)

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
        )
        self.out.to_gcs(raw)
        for i in range(len(self.views)):
            self.out.to_cobot(i, raw)

    def facts(self, now_s: float) -> PairFacts:
        rate = None
        if self.omega_P is not None:
            rate = max(abs(w) for w in self.omega_P)
        return PairFacts(
            tuple(v.facts(now_s, self.s.link_health_timeout_s) for v in self.views),
            self.base,
            self.top,
            rate,
        )

    # ----------------------------------------------------------------- transitions
    def _enter(self, new: PairConfig, now_s: float, why: str) -> None:
        old = self.config
        if new == old:
            return
        self.config = new
        self.entered_s = now_s
        self.transitions.append((now_s, new.name))
        self.report(f"configuration {old.name} -> {new.name}: {why}")
        if new == PairConfig.DOCKING:
            self.procedure = Docking(self.base, self.top, self.s.docking, self.cfg.world.body_radius_m)
        elif new == PairConfig.UNDOCKING:
            self.procedure = Undocking(
                self.base, self.top, self.s.docking, self.cfg.world.body_radius_m, self.lift_speed_rad_s
            )
            self.rate_procedure = None
            self.pi = RollPIState()
            self.safety_stop = False
        elif new == PairConfig.ROLLING:
            self.pi = RollPIState()
            self.safety_stop = False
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
        elif new == PairConfig.SINGLE_FLIGHT:
            self.procedure = None
            self.rate_procedure = None
            self.direct_speeds.clear()
            self.motor_hold = [False, False]
            self.safety_stop = False
        self.send_configuration(now_s)

    def request(self, wanted: PairConfig, now_s: float) -> Refusal | None:
        """An operator's request; None if accepted (the transition has started)."""
        target = request_transition(self.config, wanted, self.facts(now_s), self.s.guards)
        if isinstance(target, Refusal):
            self.counters["refusals"] += 1
            return target
        if self.config == PairConfig.DOCKING and target == PairConfig.SINGLE_FLIGHT:
            self._abort_docking(now_s, "docking aborted by the operator")
            return None
        if self.config == PairConfig.ROLLING and target == PairConfig.DOCKED:
            self.roll.stop(now_s, "roll stopped by the operator")
            return None  # DOCKED is entered once the pair is at rest
        self._enter(target, now_s, f"requested {wanted.name}")
        return None

    def _abort_docking(self, now_s: float, why: str) -> None:
        top, base = self.views[self.top], self.views[self.base]
        if top.in_offboard:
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
            self.out.to_cobot(pc.index, raw)
        for token in list(self._tokens):
            result = self.commands.outcome(token)
            if result is None:
                continue
            proc, tag = self._tokens.pop(token)
            if proc is not None:
                proc.on_result(tag, result)
            elif result != d.MAV_RESULT_ACCEPTED:
                self.report(f"{tag}: refused (result {result})", d.MAV_SEVERITY_WARNING)

    # ----------------------------------------------------------------- inputs
    def on_cobot_message(self, index: int, msg: Any, now_s: float) -> bool:
        """A decoded message from Cobot ``index``. Returns False for a TIMESYNC reply not ours."""
        view = self.views[index]
        t = msg.get_type()
        if t == "TIMESYNC":
            return self._on_timesync(index, msg, now_s)
        if t == "COMMAND_ACK":
            if msg.target_system in (0, self.s.own_sysid):
                self.commands.on_ack(msg.get_srcSystem(), msg.command, msg.result, now_s)
            return True
        if t == "HIGHRES_IMU":
            gyro = (msg.xgyro, msg.ygyro, msg.zgyro)
            if not all(math.isfinite(g) and abs(g) < 1e3 for g in gyro):
                self.counters["bad_imu"] += 1
                return True
            view.update(msg, now_s)
            if index == self.imu:
                self._on_leading_imu(msg.time_usec, gyro, now_s)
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

    def _on_timesync(self, index: int, msg: Any, now_s: float) -> bool:
        if msg.tc1 == 0:
            # Answer as PX4 does (tc1 = our time in ns), after everything before it was handled.
            self.out.to_cobot(index, self.enc.timesync(max(1, int(now_s * 1e9)), msg.ts1))
            self.counters["timesync_answered"] += 1
            return True
        sent = self._timesync_sent.get(index)
        if sent is not None and msg.ts1 == sent[0]:
            self.views[index].health.rtt_s = now_s - sent[1]
            self.views[index].health.rtt_max_s = max(self.views[index].health.rtt_max_s, now_s - sent[1])
            del self._timesync_sent[index]
            return True
        return False  # a reply to the GCS's request: the caller forwards it

    def note_rx(self, index: int, now_s: float, sysid: int, compid: int, seq: int) -> None:
        v = self.views[index]
        v.last_rx_s = now_s
        v.health.on_seq(sysid, compid, seq)

    def on_gcs_message(self, msg: Any, now_s: float) -> None:
        t = msg.get_type()
        if t in ("COMMAND_LONG", "COMMAND_INT"):
            if msg.target_system == self.s.own_sysid:
                self._on_gcs_command(msg, now_s)
        elif t == "SHAPESHIFTER_ROLL_SETPOINT" and msg.target_system == self.s.own_sysid:
            self._on_roll_setpoint(msg, now_s)

    def _ack(self, msg: Any, result: int) -> None:
        self.out.to_gcs(
            self.enc.command_ack(msg.command, result, msg.get_srcSystem(), msg.get_srcComponent())
        )

    def _refuse(self, msg: Any, refusal: Refusal) -> None:
        self.counters["refusals"] += 1
        self._ack(msg, d.MAV_RESULT_TEMPORARILY_REJECTED if refusal.temporary else d.MAV_RESULT_DENIED)
        self.report(refusal.reason, d.MAV_SEVERITY_WARNING)

    def _on_gcs_command(self, msg: Any, now_s: float) -> None:
        cmd = msg.command
        if cmd == loader.CMD_SET_CONFIGURATION:
            self._on_set_configuration(msg, now_s)
        elif cmd == loader.CMD_ROLL_DISTANCE:
            self._on_roll_distance(msg, now_s)
        else:
            self._ack(msg, d.MAV_RESULT_UNSUPPORTED)

    def _index_of(self, sysid: float) -> int | None:
        for i, v in enumerate(self.views):
            if v.sysid == int(sysid):
                return i
        return None

    def _on_set_configuration(self, msg: Any, now_s: float) -> None:
        p1, p2, p3, p4 = msg.param1, msg.param2, msg.param3, msg.param4
        if not all(math.isfinite(x) for x in (p1, p2, p3, p4)) or int(p1) not in tuple(PairConfig):
            self._refuse(msg, Refusal(f"set configuration refused: unknown configuration {p1}", False))
            return
        wanted = PairConfig(int(p1))
        roles = [self.base, self.top, self.imu]
        for k, p in enumerate((p2, p3, p4)):
            if p == 0:
                continue
            idx = self._index_of(p)
            if idx is None:
                self._refuse(msg, Refusal(f"set configuration refused: no Cobot with sysid {int(p)}", False))
                return
            roles[k] = idx
        if roles[0] == roles[1]:
            self._refuse(msg, Refusal("set configuration refused: base and top must differ", False))
            return
        if (roles[0], roles[1]) != (self.base, self.top) and self.config != PairConfig.SINGLE_FLIGHT:
            self._refuse(msg, Refusal("set configuration refused: roles change only in SINGLE_FLIGHT", False))
            return
        if roles[2] != self.imu and self.config == PairConfig.ROLLING:
            self._refuse(msg, Refusal("set configuration refused: IMU changes only when not rolling", True))
            return
        self.base, self.top, self.imu = roles
        refusal = self.request(wanted, now_s)
        if refusal:
            self._refuse(msg, refusal)
            return
        self._ack(msg, d.MAV_RESULT_ACCEPTED)

    def _start_rolling(self, now_s: float) -> Refusal | None:
        if self.config == PairConfig.ROLLING:
            return None
        if self.config != PairConfig.DOCKED:
            return Refusal(
                f"roll refused: the pair is {self.config.name}, not DOCKED", self.config == PairConfig.DOCKING
            )
        return self.request(PairConfig.ROLLING, now_s)

    def _on_roll_distance(self, msg: Any, now_s: float) -> None:
        bad = self.roll.check_distance(msg.param1, msg.param2)
        if bad:
            self.counters["bad_setpoints"] += 1
            self._refuse(msg, Refusal(bad, False))
            return
        refusal = self._start_rolling(now_s)
        if refusal:
            self._refuse(msg, refusal)
            return
        self.roll.roll_distance(msg.param1, msg.param2, now_s)
        self._ack(msg, d.MAV_RESULT_ACCEPTED)
        self.report(f"rolling {msg.param1:.2f} m at {msg.param2:.2f} rad/s")

    def _on_roll_setpoint(self, msg: Any, now_s: float) -> None:
        omega = (msg.body_rate_x, msg.body_rate_y, msg.body_rate_z)
        bad = self.roll.check_rate(omega)
        refusal = Refusal(bad, False) if bad else self._start_rolling(now_s)
        if refusal is None:
            self.roll.set_rate(omega, now_s)
            return
        self.counters["bad_setpoints" if bad else "refusals"] += 1
        if now_s - self._last_refusal_s >= 1.0:  # a stream: report once a second, count them all
            self._last_refusal_s = now_s
            self.report(refusal.reason, d.MAV_SEVERITY_WARNING)

    # ----------------------------------------------------------------- control loop
    def _pair_rate(self, gyro_B: Vec3) -> Vec3:
        return top_to_pair_rate(gyro_B) if self.imu == self.top else base_to_pair_rate(gyro_B)

    def holding(self) -> bool:
        """DOCKED with both Cobots armed: the rate loop holds omega = 0 (a brake, e.g. on a slope)."""
        return self.config == PairConfig.DOCKED and all(v.armed for v in self.views)

    def controlling(self) -> bool:
        return not self.safety_stop and (
            self.config == PairConfig.ROLLING
            or (self.config == PairConfig.UNDOCKING and self.rate_procedure is not None)
            or self.holding()
        )

    def _on_leading_imu(self, time_us: int, gyro_B: Vec3, now_s: float) -> None:
        raw = self._pair_rate(gyro_B)
        dt = 0.0 if self.last_imu_us is None else max(0.0, (time_us - self.last_imu_us) * 1e-6)
        self.last_imu_us = time_us
        at_rest = (
            self.config == PairConfig.DOCKED
            and not self.safety_stop
            and not self.holding()
            and now_s - self.entered_s >= 0.3
            and max(abs(x) for x in raw) < 0.05
        )
        if at_rest:
            self.bias.rest_sample(raw, dt)
        else:
            self.bias.interrupt()
        omega = self.bias.correct(raw)
        self.omega_P = omega
        if self.config in (PairConfig.DOCKED, PairConfig.ROLLING, PairConfig.UNDOCKING) and dt < 0.5:
            self.roll.integrate(omega[1], dt)
        if not any(self.motor_hold):
            return
        if self.controlling() and not all(v.armed for v in self.views):
            # Both Cobots' rotors are needed for a pure torque (f_cmd = 0): with one side still
            # disarmed the other would lift the pair. Hold zero until both are armed.
            self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, time_us, zero_torque=False)
            return
        if self.controlling():
            ff: Vec3 = (0.0, 0.0, 0.0)
            if self.config == PairConfig.ROLLING:
                omega_des = self.roll.update(now_s, omega[1])
                ff = (0.0, self.j_contact_kg_m2 * self.roll.alpha_cmd_y_rad_s2, 0.0)
            elif self.config == PairConfig.UNDOCKING:
                assert self.rate_procedure is not None
                omega_des = self.rate_procedure
            else:
                omega_des = (0.0, 0.0, 0.0)
            try:
                self.pi, out = roll_step(self.s.gains, self.alloc, self.pi, omega_des, omega, dt, ff)
            except RollInputError:
                self.counters["bad_imu"] += 1
                return
            self.counters["imu_steps"] += 1
            speeds = {self.top: out.rotors.n_top_px4_rad_s, self.base: out.rotors.n_base_px4_rad_s}
            self._send_motors(speeds, time_us, zero_torque=False)
            if self.config == PairConfig.ROLLING and self.roll.at_rest(now_s, omega[1]):
                rolled = self.roll.distance_m - self.roll.start_distance_m
                why = f"{self.roll.last_result or 'roll stopped'}; rolled {rolled:.2f} m"
                self.roll.idle()
                self._enter(PairConfig.DOCKED, now_s, why)
        else:
            held = {i: self.direct_speeds.get(i, ZERO_SPEEDS) for i in (0, 1)}
            if self.safety_stop:
                held = {0: ZERO_SPEEDS, 1: ZERO_SPEEDS}
            self._send_motors(held, time_us, zero_torque=self.safety_stop)

    def _send_motors(
        self, speeds: dict[int, tuple[float, float, float, float]], time_us: int, zero_torque: bool
    ) -> None:
        for i in (self.top, self.base):
            v = self.views[i]
            if not self.motor_hold[i] or not (v.armed or zero_torque):
                continue
            self.motor_seq[i] += 1
            n = speeds[i]
            if self.s.motor_message == MOTOR_MSG_LEGACY:
                n_max = self.cfg.cobot.max_rotor_speed_rad_s(self.cfg.world)
                raw = self.enc.actuator_control_target(v.sysid, v.compid, time_us, [x / n_max for x in n])
            else:
                raw = self.enc.motor_command(v.sysid, v.compid, time_us, self.motor_seq[i], n, zero_torque)
            self.out.to_cobot(i, raw)
            self.counters["motor_commands"] += 1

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
        if any(self.motor_hold) and now_s >= nx["hold"]:
            # The leading IMU clocks the motor commands; without it, hold zero speeds ourselves.
            nx["hold"] = now_s + self.s.hold_period_s
            lead = self.views[self.imu]
            if lead.last_imu_s is None or now_s - lead.last_imu_s > self.s.watchdog.imu_timeout_s:
                t_us = (self.last_imu_us or 0) + int((now_s - (lead.last_imu_s or now_s)) * 1e6)
                self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, t_us, zero_torque=True)
        for i, stream in enumerate(self.streams):
            if stream.due(now_s) and stream.setpoint is not None:
                v = self.views[i]
                self.out.to_cobot(
                    i, self.enc.position_target(stream.setpoint, int(now_s * 1000), v.sysid, v.compid)
                )
                stream.sent(now_s)
        if self.procedure is not None and now_s >= nx["procedure"]:
            nx["procedure"] = now_s + self.s.procedure_period_s
            self._run_procedure(now_s)
        self._flush_commands(now_s)
        if now_s >= nx["heartbeat"]:
            nx["heartbeat"] = now_s + self.s.heartbeat_period_s
            hb = self.enc.heartbeat(d.MAV_STATE_CRITICAL if self.safety_stop else d.MAV_STATE_ACTIVE)
            self.out.to_gcs(hb)
            for i in range(len(self.views)):
                self.out.to_cobot(i, hb)
        if now_s >= nx["configuration"]:
            nx["configuration"] = now_s + self.s.configuration_period_s
            self.send_configuration(now_s)
        if now_s >= nx["timesync"]:
            nx["timesync"] = now_s + self.s.timesync_period_s
            for i in range(len(self.views)):
                ts1 = int(now_s * 1e9) + i + 1
                self._timesync_sent[i] = (ts1, now_s)
                self.out.to_cobot(i, self.enc.timesync(0, ts1))

    def _watchdog(self, now_s: float) -> None:
        lead = self.views[self.imu]
        why = rolling_fault(
            self.s.watchdog,
            now_s,
            [v.last_rx_s for v in self.views],
            [v.sysid for v in self.views],
            lead.last_imu_s,
            lead.sysid,
        )
        if why is None:
            return
        self.safety_stop = True
        self.safety_reason = why
        self.counters["safety_stops"] += 1
        self.motor_hold = [True, True]
        t_us = self.last_imu_us or 0
        self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, t_us, zero_torque=True)
        self.report(why + ": zero torque to both", d.MAV_SEVERITY_CRITICAL)
        self.roll.idle()
        self._enter(PairConfig.DOCKED, now_s, why)

    def _run_procedure(self, now_s: float) -> None:
        proc = self.procedure
        assert proc is not None
        sense = PairSense(self.roll.angle_rad, self.omega_P)
        for action in proc.step(now_s, self.views, sense):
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
        elif proc.phase in ("upright", "release", "disarm_base", "lift"):
            self._enter(PairConfig.DOCKED, now_s, fin.reason)
        else:
            self._enter(PairConfig.SINGLE_FLIGHT, now_s, fin.reason)

    def counters_dict(self) -> dict[str, object]:
        return {
            **self.counters,
            "configuration": self.config.name,
            "rolled_distance_m": self.roll.distance_m,
            "gyro_bias_P_rad_s": list(self.bias.bias_P_rad_s),
            "command_timeouts": self.commands.timeouts,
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
