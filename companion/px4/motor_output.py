"""The rolling loop's output on the wire: one motor command per held Cobot, and copies for the GCS.

SHAPESHIFTER_MOTOR_COMMAND (PX4 motor order, rad/s, ``seq`` + 1 per Cobot, flag ZERO_TORQUE), or
with ``--motor-message legacy`` SET_ACTUATOR_CONTROL_TARGET group 0 (controls[0..3] = n / n_max,
PX4 <= 1.13), stamped with the IMU sample's vehicle time. A Cobot gets a command only while the
companion holds its rotors and it is armed (every held one when the command is ZERO_TORQUE). The
top's command goes first, then the base's; only then, at most every ``1 / motor_echo_hz`` per
Cobot, the very frame that Cobot got goes to the GCS (``target_system`` = the Cobot's sysid; with
the legacy message the dialect message that would have been sent), so that the GCS sees the
commanded speeds beside the measured ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

from companion.px4.messages import Encoder
from companion.px4.vehicle_view import CobotView
from companion.settings import MOTOR_MSG_LEGACY

Speeds4 = tuple[float, float, float, float]


class Outbox(Protocol):
    """Where the companion's frames go (the router; a list in tests)."""

    def send_to_cobot(self, index: int, raw: bytes) -> object: ...

    def send_to_gcs(self, raw: bytes) -> object: ...

    def withheld(self, sysid: int, compid: int) -> int:
        """Frames from (sysid, compid) not forwarded to the GCS on purpose (reported to it)."""
        ...


class MotorOutput:
    def __init__(self, enc: Encoder, motor_message: str, echo_hz: float, n_max_rad_s: float) -> None:
        self.enc = enc
        self.legacy = motor_message == MOTOR_MSG_LEGACY
        self.n_max_rad_s = n_max_rad_s
        self.echo_period_s = 1.0 / echo_hz if echo_hz > 0.0 else 0.0
        self.seq = [0, 0]  # SHAPESHIFTER_MOTOR_COMMAND.seq per Cobot
        self._raw = [b"", b""]  # the last frame sent to each Cobot
        self._echo_next_s = [-1e9, -1e9]  # companion clock: when each Cobot's next copy is due
        self.sent = 0
        self.echoes = 0

    def send(
        self,
        out: Outbox,
        speeds_rad_s: tuple[Speeds4, Speeds4],
        zero_torque: bool,
        time_us: int,
        now_s: float,
        order: tuple[int, int],
        held: Sequence[bool],
        views: Sequence[CobotView],
    ) -> None:
        """Both commands (``order``: top, then base), then the GCS copies that are due."""
        for i in order:
            v = views[i]
            if not held[i] or not (v.armed or zero_torque):
                continue
            self.seq[i] += 1
            n = speeds_rad_s[i]
            if self.legacy:
                raw = self.enc.actuator_control_target(
                    v.sysid, v.compid, time_us, [x / self.n_max_rad_s for x in n]
                )
            else:
                raw = self.enc.motor_command(v.sysid, v.compid, time_us, self.seq[i], n, zero_torque)
            out.send_to_cobot(i, raw)
            self._raw[i] = raw
            self.sent += 1
        # Both motor commands are out: what follows is off the loop's critical path.
        if self.echo_period_s > 0.0:
            self._echo(out, speeds_rad_s, zero_torque, time_us, now_s, order, held, views)

    def _echo(
        self,
        out: Outbox,
        speeds_rad_s: tuple[Speeds4, Speeds4],
        zero_torque: bool,
        time_us: int,
        now_s: float,
        order: tuple[int, int],
        held: Sequence[bool],
        views: Sequence[CobotView],
    ) -> None:
        for i in order:
            v = views[i]
            if not held[i] or not (v.armed or zero_torque) or now_s < self._echo_next_s[i]:
                continue
            nxt = self._echo_next_s[i] + self.echo_period_s
            self._echo_next_s[i] = nxt if nxt > now_s else now_s + self.echo_period_s
            raw = self._raw[i]
            if self.legacy:
                raw = self.enc.motor_command(
                    v.sysid, v.compid, time_us, self.seq[i], speeds_rad_s[i], zero_torque
                )
            out.send_to_gcs(raw)
            self.echoes += 1
