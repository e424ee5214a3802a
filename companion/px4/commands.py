"""COMMAND_LONG to the Cobots with PX4/MAVSDK retry semantics, and the outcome of each.

A command is resent (``confirmation`` + 1) when no COMMAND_ACK came within ``timeout_s``
(0.5 s, as MAVSDK), at most ``retries`` times (3); an IN_PROGRESS ack extends the wait without a
resend. The outcome is ``None`` while pending, then the MAV_RESULT of the final ack, or
``RESULT_TIMEOUT`` (-1) after the last retry. One command id per target is in flight at a time:
sending it again replaces the pending one. Pure bookkeeping: the caller sends what ``due`` returns.
"""

from __future__ import annotations

from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as d

RESULT_TIMEOUT = -1
Params = tuple[float, float, float, float, float, float, float]


@dataclass(slots=True)
class PendingCommand:
    token: int
    index: int  # Cobot link index
    target_system: int
    target_component: int
    command: int
    params: Params
    confirmation: int = 0
    last_sent_s: float | None = None
    deadline_s: float = 0.0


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
        )
        return token

    def due(self, now_s: float) -> list[PendingCommand]:
        """Commands to (re)send now; each returned one is marked sent at ``now_s``."""
        out: list[PendingCommand] = []
        for key, pc in list(self._pending.items()):
            if pc.last_sent_s is None:
                pc.last_sent_s = now_s
                pc.deadline_s = now_s + self.timeout_s
                out.append(pc)
            elif now_s >= pc.deadline_s:
                if pc.confirmation >= self.retries:
                    del self._pending[key]
                    self._outcomes[pc.token] = RESULT_TIMEOUT
                    self.timeouts += 1
                    continue
                pc.confirmation += 1
                pc.last_sent_s = now_s
                pc.deadline_s = now_s + self.timeout_s
                out.append(pc)
        return out

    def on_ack(self, source_system: int, command: int, result: int, now_s: float) -> int | None:
        """Fold a COMMAND_ACK in; returns the token it settled (None if not ours or in progress)."""
        pc = self._pending.get((source_system, command))
        if pc is None:
            return None
        if result == d.MAV_RESULT_IN_PROGRESS:
            pc.deadline_s = now_s + 2.0 * self.timeout_s
            return None
        del self._pending[(source_system, command)]
        self._outcomes[pc.token] = result
        return pc.token

    def outcome(self, token: int) -> int | None:
        return self._outcomes.get(token)

    def pending(self, token: int) -> bool:
        return token not in self._outcomes
