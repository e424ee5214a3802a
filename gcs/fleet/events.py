"""Discrete things an operator must see: mode changes, arming, acks, refusals, failsafes, texts."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class Level(Enum):
    """Severity, named as rerun's TextLog levels."""

    DEBUG = "DEBUG"
    INFO = "INFO"
    WARN = "WARN"
    ERROR = "ERROR"
    CRITICAL = "CRITICAL"


class Kind(Enum):
    MODE = "mode"
    ARMED = "armed"
    LANDED = "landed"
    ACK = "ack"
    REFUSAL = "refusal"
    FAILSAFE = "failsafe"
    TEXT = "text"
    CONFIG = "config"
    DOCK = "dock"
    LINK = "link"
    ALARM = "alarm"  # raised by the GCS itself (alarms.py) or a companion's safety stop
    PROGRESS = "progress"  # how far a goto, take-off or landing has come; "arrived" (goals.py)
    MISSION = "mission"  # the mission protocol: a plan uploaded, downloaded, an item reached
    COMMAND = "command"  # a command the GCS sent (from the outgoing stream)
    OPERATOR = "operator"  # live-only: results the operator code decided (timeouts, local refusals)


@dataclass(frozen=True, slots=True)
class Event:
    t_vehicle_s: float
    t_wall_s: float
    sysid: int
    kind: Kind
    level: Level
    text: str

    def line(self) -> str:
        who = f"sys{self.sysid}" if self.sysid else "gcs"
        return f"[{self.t_vehicle_s:9.3f}s] {who:>6} {self.kind.value:<9} {self.text}"


# MAV_SEVERITY (0 emergency .. 7 debug) -> level.
_SEVERITY_LEVEL = (
    Level.CRITICAL,
    Level.CRITICAL,
    Level.CRITICAL,
    Level.ERROR,
    Level.WARN,
    Level.INFO,
    Level.INFO,
    Level.DEBUG,
)


def severity_level(severity: int) -> Level:
    return _SEVERITY_LEVEL[severity] if 0 <= severity < len(_SEVERITY_LEVEL) else Level.INFO
