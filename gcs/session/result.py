"""What became of an operator command: the value every command returns (console, missions, demo)."""

from __future__ import annotations

from dataclasses import dataclass, field

from gcs.fleet.names import result_name

NO_ACK = -1  # CommandResult.result when no COMMAND_ACK came after the last retry
LOCAL = -2  # refused by the GCS itself before anything was sent


@dataclass(frozen=True, slots=True)
class CommandResult:
    """What became of an operator command: accepted, or refused with the reason."""

    name: str
    target: str
    accepted: bool
    result: int  # MAV_RESULT, NO_ACK or LOCAL
    reason: str = ""
    attempts: int = 0
    elapsed_s: float = 0.0
    parts: tuple[CommandResult, ...] = field(default=())

    @property
    def result_name(self) -> str:
        if self.result == NO_ACK:
            return "NO_ACK"
        if self.result == LOCAL:
            return "REFUSED_LOCALLY"
        return result_name(self.result)

    def __bool__(self) -> bool:
        return self.accepted

    def __str__(self) -> str:
        text = f"{self.name} -> {self.target}: {self.result_name}"
        if self.reason:
            text += f" ({self.reason})"
        return text


def refused(name: str, target: str, reason: str) -> CommandResult:
    return CommandResult(name, target, False, LOCAL, reason)
