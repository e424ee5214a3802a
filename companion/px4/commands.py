"""COMMAND_LONG to the Cobots: one :class:`~mavlink_dialect.command_retry.CommandRetry` per command.

Each command is sent and retried as MAVSDK does (0.5 s, 3 retries, ``confirmation`` + 1 on each
resend); an IN_PROGRESS ack extends the wait to 2 x the timeout without a resend. The outcome is
``None`` while pending, then the MAV_RESULT of the final ack, or ``RESULT_TIMEOUT`` (-1) after the
last retry. One command id per target is in flight at a time: sending it again replaces the
pending one (which ends CANCELLED). Pure bookkeeping: the caller sends what ``due`` returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from mavlink_dialect.command_retry import RESULT_TIMEOUT, CommandRetry
from mavlink_dialect.generated import shapeshifter as d

__all__ = ["RESULT_TIMEOUT", "CommandSender", "PendingCommand"]

IN_PROGRESS_FACTOR = 2.0  # an IN_PROGRESS ack gives the Cobot two ack timeouts more
Params = tuple[float, float, float, float, float, float, float]


@dataclass(slots=True)
class PendingCommand:
    token: int
    index: int  # Cobot link index
    target_system: int
    target_component: int
    command: int
    params: Params
    retry: CommandRetry = field(default_factory=CommandRetry)

    @property
    def confirmation(self) -> int:
        return self.retry.confirmation


class CommandSender:
    def __init__(self, timeout_s: float = 0.5, retries: int = 3) -> None:
        self.timeout_s = timeout_s
        self.retries = retries
        self._pending: dict[tuple[int, int], PendingCommand] = {}
        self._outcomes: dict[int, int] = {}
        self._next_token = 1
        self.timeouts = 0

    def send(
        self,
        index: int,
        target_system: int,
        target_component: int,
        command: int,
        params: tuple[float, ...] = (),
    ) -> int:
        """Queue a command; returns a token for :meth:`outcome`."""
        p = (*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[:7]
        token = self._next_token
        self._next_token += 1
        key = (target_system, command)
        old = self._pending.pop(key, None)
        if old is not None:
            self._outcomes[old.token] = d.MAV_RESULT_CANCELLED
        self._pending[key] = PendingCommand(
            token,
            index,
            target_system,
            target_component,
            command,
            (p[0], p[1], p[2], p[3], p[4], p[5], p[6]),
            CommandRetry(self.timeout_s, self.retries, IN_PROGRESS_FACTOR),
        )
        return token

    def due(self, now_s: float) -> list[PendingCommand]:
        """Commands to (re)send now; each returned one is counted as sent at ``now_s``."""
        out: list[PendingCommand] = []
        for key, pc in list(self._pending.items()):
            if pc.retry.due(now_s):
                out.append(pc)
            elif pc.retry.result == RESULT_TIMEOUT:
                del self._pending[key]
                self._outcomes[pc.token] = RESULT_TIMEOUT
                self.timeouts += 1
        return out

    def on_ack(self, source_system: int, command: int, result: int, now_s: float) -> int | None:
        """Fold a COMMAND_ACK in; returns the token it settled (None if not ours or in progress)."""
        pc = self._pending.get((source_system, command))
        if pc is None or not pc.retry.on_ack(result, now_s):
            return None
        del self._pending[(source_system, command)]
        self._outcomes[pc.token] = result
        return pc.token

    def outcome(self, token: int) -> int | None:
        return self._outcomes.get(token)

    def pending(self, token: int) -> bool:
        return token not in self._outcomes
