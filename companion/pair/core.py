"""The pair controller's shared state, its reports, its transitions and its commands to Cobots.

:class:`PairCore` is the base of :class:`~companion.pair.controller.PairController`; the other
parts of that controller each add one idea on top of it:

* ``rate_loop.py`` (:class:`~companion.pair.rate_loop.RateLoop`): the rolling loop on each leading
  HIGHRES_IMU, the motor commands, the safety stop;
* ``driver.py``: carrying out what the docking / undocking sequencers ask for;
* ``gcs_requests.py``: the operator's commands and roll setpoints from the GCS;
* ``controller.py``: the Cobots' messages in, the periodic work, the counters.

No sockets and no clock: everything is handed the time a message arrived (``now_s``, companion
clock) and sends frames through an :class:`Outbox`.
"""

from __future__ import annotations

import math
from typing import Protocol

from companion.control.roll_control import RollPIState
from companion.control.roll_supervisor import RollSupervisor
from companion.px4.commands import CommandSender
from companion.px4.messages import Encoder
from companion.px4.offboard import OffboardStream
from companion.px4.vehicle_view import PX4_MAIN_AUTO, PX4_SUB_AUTO_LOITER, CobotView
from companion.settings import CompanionSettings
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.config.params import SimConfig

from .procedures import Docking, Sequencer, set_mode_params
from .state import PairConfig, PairFacts, Refusal, request_transition
from .undocking import Undocking

Vec3 = tuple[float, float, float]
Speeds4 = tuple[float, float, float, float]


class Outbox(Protocol):
    def to_cobot(self, index: int, raw: bytes) -> None: ...

    def to_gcs(self, raw: bytes) -> None: ...


class PairCore:
    def __init__(self, cfg: SimConfig, settings: CompanionSettings, outbox: Outbox) -> None:
        self.cfg = cfg
        self.s = settings
        self.out = outbox
        self.enc = Encoder(settings.own_sysid, settings.own_compid)
        self.views = [CobotView(i, sysid) for i, sysid in enumerate(settings.cobot_sysids)]
        self.config = PairConfig.SINGLE_FLIGHT
        self.entered_s = 0.0
        self.base, self.top, self.imu = settings.base_index, settings.top_index, settings.imu_index
        self.streams = [
            OffboardStream(settings.offboard_rate_hz, settings.docking.prestream_s) for _ in self.views
        ]
        self.commands = CommandSender()
        self._tokens: dict[int, tuple[Sequencer | None, str]] = {}
        self.procedure: Sequencer | None = None
        self.motor_hold = [False, False]
        self.rate_procedure: Vec3 | None = None  # a procedure's rate request (uprighting)
        self.direct_speeds: dict[int, Speeds4] = {}  # a procedure's lift
        cob = cfg.cobot
        lift_N = settings.docking.lift_thrust_factor * cob.mass_kg * cfg.world.gravity_m_s2 / cob.rotor_count
        self.lift_speed_rad_s = math.sqrt(lift_N / cob.k_t(cfg.world))
        self.pi = RollPIState()
        self.roll = RollSupervisor(cfg.pair.cylinder_radius_m, settings.roll)
        self.safety_stop = False
        self.safety_reason = ""
        # Why the last roll stopped without the operator asking (a safety stop, a setpoint stream
        # gone quiet): until the operator asks to roll again by command, setpoints do not restart it.
        self.roll_latched: str | None = None
        self.omega_P: Vec3 | None = None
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
            "motor_echoes": 0,
            "zero_setpoints_ignored": 0,
        }
        self.transitions: list[tuple[float, str]] = []
        self.reports: list[str] = []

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
