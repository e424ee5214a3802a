"""Mission, fence and rally items as the MAVLink mission protocol carries them (MISSION_ITEM_INT).

A ``MissionItem`` is one MAVLink item without its sequence number: ``command`` (MAV_CMD), ``frame``
(MAV_FRAME), ``param1..param4`` and ``x``, ``y``, ``z``. In a global frame ``x`` and ``y`` are
latitude and longitude in degrees (MISSION_ITEM_INT carries them as 1e-7 deg) and ``z`` the
altitude in metres (relative to home in MAV_FRAME_GLOBAL_RELATIVE_ALT, AMSL in MAV_FRAME_GLOBAL);
in other frames they are param5..param7 as plain numbers (MISSION_ITEM_INT carries x and y as
integers then, as QGroundControl sends them). NaN in param1..4 means "unchanged / default", as PX4
reads it. Pure values: no socket, no clock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as mavlink

MISSION = mavlink.MAV_MISSION_TYPE_MISSION
FENCE = mavlink.MAV_MISSION_TYPE_FENCE
RALLY = mavlink.MAV_MISSION_TYPE_RALLY
MISSION_TYPE_NAMES = {MISSION: "mission", FENCE: "fence", RALLY: "rally"}

GLOBAL_FRAMES = frozenset(
    {
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
        mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT,
    }
)
E7 = 1e7
# The *_INT frames are deprecated synonyms (MAVLink); PX4 answers a MISSION_REQUEST_INT with them.
PLAIN_FRAME = {
    mavlink.MAV_FRAME_GLOBAL_INT: mavlink.MAV_FRAME_GLOBAL,
    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
    mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT_INT: mavlink.MAV_FRAME_GLOBAL_TERRAIN_ALT,
}


def command_label(command: int) -> str:
    """``NAV_WAYPOINT`` for 16 (MAV_CMD without its prefix), or the number."""
    entry = mavlink.enums["MAV_CMD"].get(command)
    if entry is None or not entry.name:
        return str(command)
    return str(entry.name).removeprefix("MAV_CMD_")


@dataclass(frozen=True, slots=True)
class MissionItem:
    """One mission item; ``x``/``y``: lat/lon in degrees in a global frame (param5/6 otherwise)."""

    command: int
    frame: int
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    autocontinue: bool = True

    @property
    def is_global(self) -> bool:
        return self.frame in GLOBAL_FRAMES

    @property
    def label(self) -> str:
        return command_label(self.command)

    @property
    def has_position(self) -> bool:
        """A global item with a horizontal position (lat/lon not both 0, as QGC leaves RTL)."""
        return self.is_global and not (self.x == 0.0 and self.y == 0.0)

    def wire_xy(self) -> tuple[int, int]:
        """x, y as MISSION_ITEM_INT's int32 fields (1e-7 deg in a global frame)."""
        if self.is_global:
            return round(self.x * E7), round(self.y * E7)
        return _int32(self.x), _int32(self.y)

    def same_as(self, other: MissionItem, tol_deg: float = 2e-7, tol: float = 1e-4) -> bool:
        """Equal as the wire carries it (lat/lon to 1e-7 deg, floats to float32; NaN == NaN)."""
        if (self.command, self.frame, self.autocontinue) != (other.command, other.frame, other.autocontinue):
            return False
        xy_tol = tol_deg if self.is_global else 1.0
        pairs = (
            (self.param1, other.param1, tol),
            (self.param2, other.param2, tol),
            (self.param3, other.param3, tol),
            (self.param4, other.param4, tol),
            (self.x, other.x, xy_tol),
            (self.y, other.y, xy_tol),
            (self.z, other.z, tol),
        )
        return all(_close(a, b, t) for a, b, t in pairs)


def _int32(v: float) -> int:
    if not math.isfinite(v):
        return 0
    return max(-(2**31), min(2**31 - 1, round(v)))


def _close(a: float, b: float, tol: float) -> bool:
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= tol * max(1.0, abs(a))


def from_wire(
    command: int,
    frame: int,
    params: tuple[float, float, float, float],
    x: int,
    y: int,
    z: float,
    autocontinue: int,
) -> MissionItem:
    """The item a MISSION_ITEM_INT carries (x, y as sent: 1e-7 deg in a global frame); a *_INT
    frame as its plain synonym (MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: MAV_FRAME_GLOBAL_RELATIVE_ALT)."""
    is_global = frame in GLOBAL_FRAMES
    return MissionItem(
        command,
        PLAIN_FRAME.get(frame, frame),
        *params,
        x=x / E7 if is_global else float(x),
        y=y / E7 if is_global else float(y),
        z=z,
        autocontinue=bool(autocontinue),
    )
