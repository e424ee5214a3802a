"""The vehicle's stored plans: mission, geofence and rally items, each list replaced whole.

An item keeps what PX4's ``mission_item_s`` keeps of a MISSION_ITEM(_INT): the command, its frame
(global with AMSL or relative altitude, or MAV_FRAME_MISSION for items without a position),
param1..4, the position (lat/lon in degrees for global frames; the raw x/y for MISSION-frame
items) and z. A transfer writes into a fresh list and ``commit`` swaps it in only when the last
item has arrived (PX4 writes to the inactive dataman slot and switches the active id at the
end), so a failed or abandoned upload leaves the stored plan as it was.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass, field

from mavlink_dialect.generated import shapeshifter as mavlink

MISSION = mavlink.MAV_MISSION_TYPE_MISSION
FENCE = mavlink.MAV_MISSION_TYPE_FENCE
RALLY = mavlink.MAV_MISSION_TYPE_RALLY
ALL = mavlink.MAV_MISSION_TYPE_ALL
TYPES = (MISSION, FENCE, RALLY)
# PX4's MAX_COUNT: DM_KEY_WAYPOINTS_OFFBOARD_0_MAX, DM_KEY_FENCE_POINTS_MAX - 1, DM_KEY_SAFE_POINTS_MAX - 1
MAX_COUNT = {MISSION: 2000, FENCE: 63, RALLY: 7}
TYPE_NAMES = {MISSION: "mission", FENCE: "geofence", RALLY: "rally"}

GLOBAL_FRAMES = frozenset(
    (
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
        mavlink.MAV_FRAME_GLOBAL_INT,
        mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
    )
)
RELATIVE_FRAMES = frozenset(
    (mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
)


@dataclass(frozen=True, slots=True)
class MissionItem:
    command: int
    frame: int  # as received; downloads send the INT (or float) variant of global frames
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: float = 0.0  # latitude [deg] in global frames, else the raw param5
    y: float = 0.0  # longitude [deg] in global frames, else the raw param6
    z: float = 0.0  # altitude [m] (AMSL or above home) in global frames, else param7
    autocontinue: int = 1

    @property
    def is_global(self) -> bool:
        return self.frame in GLOBAL_FRAMES

    @property
    def relative_alt(self) -> bool:
        return self.frame in RELATIVE_FRAMES


def checksum(items: list[MissionItem] | tuple[MissionItem, ...]) -> int:
    """A CRC32 over the items (PX4 keeps one per plan as its opaque id; ours is not bit-equal)."""
    crc = 0
    for it in items:
        crc = zlib.crc32(
            struct.pack(
                "<HBB7d",
                it.command,
                it.frame & 0xFF,
                it.autocontinue & 0xFF,
                it.param1,
                it.param2,
                it.param3,
                it.param4,
                it.x,
                it.y,
                it.z,
            ),
            crc,
        )
    return crc


@dataclass(slots=True)
class PlanStore:
    """The three stored lists, the mission's current item, a version bumped on every change."""

    items: dict[int, tuple[MissionItem, ...]] = field(default_factory=lambda: dict.fromkeys(TYPES, ()))
    crc: dict[int, int] = field(default_factory=lambda: dict.fromkeys(TYPES, 0))
    current_seq: int = 0
    version: dict[int, int] = field(default_factory=lambda: dict.fromkeys(TYPES, 0))
    current_version: int = 0  # bumped by MISSION_SET_CURRENT (the navigator jumps)
    # DO_JUMP: the times each jump item (by index) was taken (PX4's do_jump_current_count, kept
    # in the dataman item; a new mission starts them at 0)
    jumps_taken: dict[int, int] = field(default_factory=dict)

    def count(self, mission_type: int) -> int:
        return len(self.items[mission_type])

    def commit(self, mission_type: int, items: list[MissionItem], current_seq: int = -1) -> None:
        """Replace one list whole (an upload that finished, a count of 0, a clear)."""
        self.items[mission_type] = tuple(items)
        self.crc[mission_type] = checksum(items)
        self.version[mission_type] += 1
        if mission_type == MISSION:
            self.current_seq = current_seq if 0 <= current_seq < len(items) else 0
            self.jumps_taken.clear()

    def set_current(self, seq: int) -> None:
        self.current_seq = seq
        self.current_version += 1

    def clear(self, mission_type: int) -> None:
        for t in TYPES if mission_type == ALL else (mission_type,):
            self.commit(t, [])
