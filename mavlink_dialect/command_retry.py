"""One command's send / ack / retry state, as MAVSDK's MavlinkCommandSender runs it.

The MAVLink command protocol (COMMAND_LONG / COMMAND_INT -> COMMAND_ACK): a command is sent, and
resent when no final COMMAND_ACK came within ``timeout_s`` (0.5 s, as MAVSDK), at most
``retries`` times (3: four sends in all); COMMAND_LONG counts ``confirmation`` up on each resend
(``attempts - 1``), COMMAND_INT sends the same again. An IN_PROGRESS ack says the command
arrived: no resend, the wait is extended to ``in_progress_factor`` x ``timeout_s`` from then.
The final result is the ack's MAV_RESULT, or ``RESULT_TIMEOUT`` after the last send's wait.

Pure and clockless: the caller passes ``now_s`` (any monotonic clock), sends when :meth:`due`
says so, and folds in the acks it matched (which ack belongs to a command is the caller's rule).
The companion keeps one per command it sends the Cobots (``companion/px4/commands.py``), the
GCS one per operator command (``gcs/session/command_protocol.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as d

RESULT_TIMEOUT = -1  # no final COMMAND_ACK after the last retry (not a MAV_RESULT)


@dataclass(slots=True)
class CommandRetry:
    timeout_s: float = 0.5
    retries: int = 3
    in_progress_factor: float = 3.0
    attempts: int = 0  # sends so far
    deadline_s: float | None = None  # when the current wait ends (None: not sent yet)
    result: int | None = None  # MAV_RESULT of the final ack, or RESULT_TIMEOUT; None while pending

    @property
    def done(self) -> bool:
        return self.result is not None

    @property
    def confirmation(self) -> int:
        """COMMAND_LONG's ``confirmation`` of the last send (0 for the first)."""
        return max(self.attempts - 1, 0)

    def due(self, now_s: float) -> bool:
        """True when a send is due at ``now_s`` (counted as sent); after the last send's wait
        the command ends with ``RESULT_TIMEOUT`` and nothing more is due."""
        if self.result is not None:
            return False
        if self.deadline_s is not None and now_s < self.deadline_s:
            return False
        if self.attempts > self.retries:
            self.result = RESULT_TIMEOUT
            return False
        self.attempts += 1
        self.deadline_s = now_s + self.timeout_s
        return True

    def on_ack(self, result: int, now_s: float) -> bool:
        """Fold in the command's COMMAND_ACK; True when it settled the command (final result)."""
        if self.result is not None:
            return False
        if result == d.MAV_RESULT_IN_PROGRESS:
            self.deadline_s = now_s + self.in_progress_factor * self.timeout_s
            return False
        self.result = result
        return True
