"""The operator's requests from the GCS, judged against a snapshot of the pair; actions out (pure).

:meth:`GcsRequests.handle` takes one decoded GCS message addressed to the companion and a
:class:`PairStatus` (what the pair is, its roles, the guards' facts, the roll's state) and returns
the :class:`GcsAction` values the pair carries out in order (``companion.pair.controller``):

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

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

from companion.control.roll_supervisor import RollSupervisor
from companion.pair.procedures import Report
from companion.pair.state import Guards, PairConfig, PairFacts, Refusal, request_transition
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class PairStatus:
    """What the requests are judged on (a snapshot taken when the message arrived)."""

    config: PairConfig
    base: int
    top: int
    imu: int
    sysids: tuple[int, ...]
    facts: PairFacts  # for the guards (roles as above)
    roll_mode: str  # the supervisor's: idle | setpoint | distance | stopping
    roll_latched: str | None  # why the last roll stopped unasked (None: free to roll)


@dataclass(frozen=True, slots=True)
class Ack:
    command: int
    result: int
    target_system: int
    target_component: int


@dataclass(frozen=True, slots=True)
class Count:
    """A counter of the companion's to increment (refusals, bad_setpoints, ...)."""

    name: str


@dataclass(frozen=True, slots=True)
class SetRoles:
    base: int
    top: int
    imu: int


@dataclass(frozen=True, slots=True)
class Enter:
    """Start the transition to ``config`` (its guards passed)."""

    config: PairConfig
    why: str


@dataclass(frozen=True, slots=True)
class AbortDocking:
    why: str


@dataclass(frozen=True, slots=True)
class StopRoll:
    """Ramp the roll down; DOCKED is entered once the pair is at rest."""

    why: str


@dataclass(frozen=True, slots=True)
class RollRate:
    omega_P_rad_s: Vec3


@dataclass(frozen=True, slots=True)
class RollDistance:
    distance_m: float
    rate_rad_s: float


@dataclass(frozen=True, slots=True)
class ClearLatch:
    """The operator asked to roll: a setpoint stream may drive the roll again."""


GcsAction = (
    Ack | Report | Count | SetRoles | Enter | AbortDocking | StopRoll | RollRate | RollDistance | ClearLatch
)


def transition_actions(status: PairStatus, wanted: PairConfig, guards: Guards) -> list[GcsAction] | Refusal:
    """What an operator's request for ``wanted`` does now, or why not (the guards' refusal)."""
    target = request_transition(status.config, wanted, status.facts, guards)
    if isinstance(target, Refusal):
        return target
    if status.config == PairConfig.DOCKING and target == PairConfig.SINGLE_FLIGHT:
        return [AbortDocking("docking aborted by the operator")]
    if status.config == PairConfig.ROLLING and target == PairConfig.DOCKED:
        return [StopRoll("roll stopped by the operator")]  # DOCKED once the pair is at rest
    if target == status.config:
        return []
    return [Enter(target, f"requested {wanted.name}")]


class GcsRequests:
    def __init__(self, own_sysid: int, guards: Guards, roll: RollSupervisor) -> None:
        self.own_sysid = own_sysid
        self.guards = guards
        self.roll = roll  # its checks of rates and distances (pure); the pair changes its state
        self._last_refusal_s = -1e9  # of a setpoint stream's refusal report

    def handle(self, msg: Any, status: PairStatus, now_s: float) -> list[GcsAction]:
        t = msg.get_type()
        if t in ("COMMAND_LONG", "COMMAND_INT") and msg.target_system == self.own_sysid:
            cmd = msg.command
            if cmd == loader.CMD_SET_CONFIGURATION:
                return self._set_configuration(msg, status)
            if cmd == loader.CMD_ROLL_DISTANCE:
                return self._roll_distance(msg, status)
            return [self._ack(msg, d.MAV_RESULT_UNSUPPORTED)]
        if t == "SHAPESHIFTER_ROLL_SETPOINT" and msg.target_system == self.own_sysid:
            return self._roll_setpoint(msg, status, now_s)
        return []

    @staticmethod
    def _ack(msg: Any, result: int) -> Ack:
        return Ack(msg.command, result, msg.get_srcSystem(), msg.get_srcComponent())

    def _refuse(self, msg: Any, refusal: Refusal) -> list[GcsAction]:
        result = d.MAV_RESULT_TEMPORARILY_REJECTED if refusal.temporary else d.MAV_RESULT_DENIED
        return [Count("refusals"), self._ack(msg, result), Report(refusal.reason, d.MAV_SEVERITY_WARNING)]

    def _set_configuration(self, msg: Any, status: PairStatus) -> list[GcsAction]:
        p1, p2, p3, p4 = msg.param1, msg.param2, msg.param3, msg.param4
        if not (math.isfinite(p1) and p1 == int(p1) and int(p1) in tuple(PairConfig)):
            known = ", ".join(f"{c.value} {c.name}" for c in PairConfig)
            return self._refuse(
                msg, Refusal(f"set configuration refused: unknown configuration {p1} ({known})", False)
            )
        wanted = PairConfig(int(p1))
        roles = [status.base, status.top, status.imu]
        for k, p in enumerate((p2, p3, p4)):
            if p == 0:
                continue
            idx = (
                status.sysids.index(int(p))
                if math.isfinite(p) and p == int(p) and int(p) in status.sysids
                else None
            )
            if idx is None:
                return self._refuse(
                    msg, Refusal(f"set configuration refused: no Cobot with sysid {p:g}", False)
                )
            roles[k] = idx
        if roles[0] == roles[1]:
            return self._refuse(msg, Refusal("set configuration refused: base and top must differ", False))
        if (roles[0], roles[1]) != (status.base, status.top) and status.config != PairConfig.SINGLE_FLIGHT:
            return self._refuse(
                msg, Refusal("set configuration refused: roles change only in SINGLE_FLIGHT", False)
            )
        if roles[2] != status.imu and status.config == PairConfig.ROLLING:
            return self._refuse(
                msg, Refusal("set configuration refused: IMU changes only when not rolling", True)
            )
        base, top, imu = roles
        actions: list[GcsAction] = [SetRoles(base, top, imu)]
        status = dataclasses.replace(
            status, base=base, top=top, imu=imu, facts=dataclasses.replace(status.facts, base=base, top=top)
        )
        outcome = transition_actions(status, wanted, self.guards)
        if isinstance(outcome, Refusal):
            return actions + self._refuse(msg, outcome)
        actions += outcome
        if wanted == PairConfig.ROLLING:
            actions.append(ClearLatch())
        actions.append(self._ack(msg, d.MAV_RESULT_ACCEPTED))
        return actions

    def _start_rolling(self, status: PairStatus) -> list[GcsAction] | Refusal:
        if status.config == PairConfig.ROLLING:
            return []
        if status.config != PairConfig.DOCKED:
            state = status.config.name.lower().replace("_", " ")
            return Refusal(
                f"roll refused: the pair is in {state}, not docked", status.config == PairConfig.DOCKING
            )
        return transition_actions(status, PairConfig.ROLLING, self.guards)

    def _roll_distance(self, msg: Any, status: PairStatus) -> list[GcsAction]:
        bad = self.roll.check_distance(msg.param1, msg.param2)
        if bad:
            return [Count("bad_setpoints"), *self._refuse(msg, Refusal(bad, False))]
        start = self._start_rolling(status)
        if isinstance(start, Refusal):
            return self._refuse(msg, start)
        return [
            *start,
            RollDistance(msg.param1, msg.param2),
            ClearLatch(),
            self._ack(msg, d.MAV_RESULT_ACCEPTED),
            Report(f"rolling {msg.param1:.2f} m at {msg.param2:.2f} rad/s"),
        ]

    def _roll_setpoint(self, msg: Any, status: PairStatus, now_s: float) -> list[GcsAction]:
        omega = (msg.body_rate_x, msg.body_rate_y, msg.body_rate_z)
        bad = self.roll.check_rate(omega)
        if (
            not bad
            and not any(omega)
            and (status.config != PairConfig.ROLLING or status.roll_mode == "stopping")
        ):
            return [Count("zero_setpoints_ignored")]  # "stay stopped": nothing to start or undo
        refusal: Refusal | None
        start: list[GcsAction] = []
        if bad:
            refusal = Refusal(bad, False)
        elif status.roll_latched is not None:
            refusal = Refusal(
                f"roll setpoint refused: the roll stopped ({status.roll_latched}); to roll again send "
                "SET_CONFIGURATION ROLLING or ROLL_DISTANCE",
                True,
            )
        else:
            outcome = self._start_rolling(status)
            refusal = outcome if isinstance(outcome, Refusal) else None
            start = [] if isinstance(outcome, Refusal) else outcome
        if refusal is None:
            return [*start, RollRate(omega)]
        actions: list[GcsAction] = [Count("bad_setpoints" if bad else "refusals")]
        if now_s - self._last_refusal_s >= 1.0:  # a stream: report once a second, count them all
            self._last_refusal_s = now_s
            actions.append(Report(refusal.reason, d.MAV_SEVERITY_WARNING))
        return actions
