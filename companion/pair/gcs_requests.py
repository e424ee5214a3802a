"""The operator's requests from the GCS: commands addressed to the companion and roll setpoints.

* MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION (COMMAND_LONG / COMMAND_INT): the wanted configuration
  and the roles (base, top, IMU sysids; 0 keeps one); ACK ACCEPTED once the transition started,
  DENIED or TEMPORARILY_REJECTED with a STATUSTEXT reason when refused.
* MAV_CMD_SHAPESHIFTER_ROLL_DISTANCE: roll a distance at a rate (from DOCKED it enters ROLLING).
* SHAPESHIFTER_ROLL_SETPOINT: a body rate in P, a stream; refusals are counted, reported at most
  once a second. After a roll stopped without the operator asking (a safety stop, the stream gone
  quiet for the hold time) a moving setpoint is refused until a command asks to roll again; a
  zero setpoint never starts a roll nor overrides a stop (it is ignored, counted).
* Any other command to the companion: ACK UNSUPPORTED.
"""

from __future__ import annotations

import math
from typing import Any

from companion.settings import CompanionSettings
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.config.params import SimConfig

from .core import Outbox, PairCore
from .state import PairConfig, Refusal


class GcsRequests(PairCore):
    def __init__(self, cfg: SimConfig, settings: CompanionSettings, outbox: Outbox) -> None:
        super().__init__(cfg, settings, outbox)
        self._last_refusal_s = -1e9  # of a setpoint stream's refusal report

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
        if not (math.isfinite(p1) and p1 == int(p1) and int(p1) in tuple(PairConfig)):
            known = ", ".join(f"{c.value} {c.name}" for c in PairConfig)
            self._refuse(
                msg, Refusal(f"set configuration refused: unknown configuration {p1} ({known})", False)
            )
            return
        wanted = PairConfig(int(p1))
        roles = [self.base, self.top, self.imu]
        for k, p in enumerate((p2, p3, p4)):
            if p == 0:
                continue
            idx = self._index_of(p) if math.isfinite(p) and p == int(p) else None
            if idx is None:
                self._refuse(msg, Refusal(f"set configuration refused: no Cobot with sysid {p:g}", False))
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
        if wanted == PairConfig.ROLLING:
            self.roll_latched = None  # the operator asks to roll: a setpoint stream may drive it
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
        self.roll_latched = None
        self._ack(msg, d.MAV_RESULT_ACCEPTED)
        self.report(f"rolling {msg.param1:.2f} m at {msg.param2:.2f} rad/s")

    def _on_roll_setpoint(self, msg: Any, now_s: float) -> None:
        omega = (msg.body_rate_x, msg.body_rate_y, msg.body_rate_z)
        bad = self.roll.check_rate(omega)
        if not bad and not any(omega) and (self.config != PairConfig.ROLLING or self.roll.mode == "stopping"):
            self.counters["zero_setpoints_ignored"] += 1  # "stay stopped": nothing to start or undo
            return
        if bad:
            refusal: Refusal | None = Refusal(bad, False)
        elif self.roll_latched is not None:
            refusal = Refusal(
                f"roll setpoint refused: the roll stopped ({self.roll_latched}); to roll again send "
                "SET_CONFIGURATION ROLLING or ROLL_DISTANCE",
                True,
            )
        else:
            refusal = self._start_rolling(now_s)
        if refusal is None:
            self.roll.set_rate(omega, now_s)
            return
        self.counters["bad_setpoints" if bad else "refusals"] += 1
        if now_s - self._last_refusal_s >= 1.0:  # a stream: report once a second, count them all
            self._last_refusal_s = now_s
            self.report(refusal.reason, d.MAV_SEVERITY_WARNING)
