"""Where a Cobot was sent, and how far it has come (pure): "arrived" and progress events.

A ``goto`` (MAV_CMD_DO_REPOSITION), ``takeoff`` (MAV_CMD_NAV_TAKEOFF) or ``land`` (MAV_CMD_NAV_LAND)
the GCS sent becomes the Cobot's goal once the vehicle acks it ACCEPTED; any other accepted
mode-changing command to it, or a refusal, ends it. The goal is read from the outgoing command
itself (its target as sent), so a replay of the tlog reaches the same events as the live GCS.
While a goal stands, every ``PROGRESS_S`` of vehicle time says how far is left, and the goal ends
with one event when it is reached:

* goto: within ``ARRIVED_M`` of the target (3-D) and slower than ``SETTLED_M_S``;
* takeoff: within ``ALT_TOLERANCE_M`` of the altitude asked, or (no altitude: PX4's
  MIS_TAKEOFF_ALT) in the air and out of AUTO.TAKEOFF;
* land: on the ground (EXTENDED_SYS_STATE).

Once the vehicle showed a mode that flies the goal (``OWN_MODES``), a switch to another one ends it
early, with an event that says so (the companion took the Cobot for docking, a failsafe).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink

from .events import Kind, Level
from .tracks import CobotTrack, GeoOrigin

PROGRESS_S = 5.0
# The modes in which PX4 flies each goal; once one was seen, a mode outside them ends the goal
# (the companion took the Cobot over for docking, a failsafe, a mode the operator set elsewhere).
OWN_MODES = {
    "goto": ("AUTO.LOITER",),
    "takeoff": ("AUTO.TAKEOFF", "AUTO.LOITER"),
    "land": ("AUTO.LAND",),
}
ARRIVED_M = 0.5
SETTLED_M_S = 0.3
ALT_TOLERANCE_M = 0.3

_GOTO = mavlink.MAV_CMD_DO_REPOSITION
_TAKEOFF = mavlink.MAV_CMD_NAV_TAKEOFF
_LAND = mavlink.MAV_CMD_NAV_LAND

Note = tuple[int, Kind, Level, str]  # (sysid, kind, level, text), as Fleet._event takes them


@dataclass(slots=True)
class Goal:
    what: str  # "goto" | "takeoff" | "land"
    target_ned_m: tuple[float, float, float]  # goto: world NED; takeoff: (nan, nan, -alt)
    t_start_s: float = math.nan  # vehicle time when it was accepted
    next_report_s: float = math.nan
    saw_takeoff_mode: bool = False
    saw_own_mode: bool = False  # the vehicle showed a mode that flies this goal


class GoalWatch:
    def __init__(self) -> None:
        self._pending: dict[tuple[int, int], Goal] = {}  # (sysid, command) -> goal, until its ack
        self.active: dict[int, Goal] = {}

    def command(self, msg: Any, mid: int, origin: GeoOrigin | None) -> None:
        """A COMMAND_LONG or COMMAND_INT the GCS sent (``origin``: the world's, for its target)."""
        cmd = msg.command
        goal: Goal | None = None
        if cmd == _GOTO and mid == mavlink.MAVLINK_MSG_ID_COMMAND_INT and origin is not None:
            goal = Goal("goto", origin.to_ned(msg.x * 1e-7, msg.y * 1e-7, msg.z))
        elif cmd == _TAKEOFF and mid == mavlink.MAVLINK_MSG_ID_COMMAND_LONG:
            alt = math.nan
            if origin is not None and not math.isnan(msg.param7):
                alt = msg.param7 - origin.alt_m
            goal = Goal("takeoff", (math.nan, math.nan, -alt))
        elif cmd == _LAND:
            goal = Goal("land", (math.nan, math.nan, math.nan))
        if goal is not None:
            self._pending[(msg.target_system, cmd)] = goal

    def ack(
        self, sysid: int, command: int, result: int, mode_command: bool, track: CobotTrack | None
    ) -> None:
        """A COMMAND_ACK from ``sysid`` (``mode_command``: the command changes what it flies)."""
        if result == mavlink.MAV_RESULT_IN_PROGRESS:
            return
        goal = self._pending.pop((sysid, command), None)
        if result != mavlink.MAV_RESULT_ACCEPTED:
            return
        if goal is not None:
            t = track.t_vehicle_s if track is not None else 0.0
            goal.t_start_s = t
            goal.next_report_s = t + PROGRESS_S
            self.active[sysid] = goal
        elif mode_command:
            self.active.pop(sysid, None)

    def update(self, t: CobotTrack) -> list[Note]:
        """The Cobot's track changed: its goal's progress, or its end."""
        goal = self.active.get(t.sysid)
        if goal is None:
            return []
        now = t.t_vehicle_s
        took = now - goal.t_start_s
        done, left = _state(goal, t)
        own = t.mode in OWN_MODES[goal.what]
        if own:
            goal.saw_own_mode = True
        elif goal.saw_own_mode and not done:
            del self.active[t.sysid]
            text = f"{goal.what}: ended in {t.mode} before it got there ({left})"
            return [(t.sysid, Kind.PROGRESS, Level.INFO, text)]
        if done:
            del self.active[t.sysid]
            text = f"{goal.what}: {_done_text(goal, t)} after {took:.1f} s"
            return [(t.sysid, Kind.PROGRESS, Level.INFO, text)]
        if now < goal.next_report_s:
            return []
        goal.next_report_s = now + PROGRESS_S
        return [(t.sysid, Kind.PROGRESS, Level.INFO, f"{goal.what}: {left}")]


def _state(goal: Goal, t: CobotTrack) -> tuple[bool, str]:
    """(reached, what is left as text)."""
    if goal.what == "goto":
        p, g = t.p_world_ned_m, goal.target_ned_m
        if math.isnan(p[0]):
            return False, "no position yet"
        off = math.dist(p, g)
        return off < ARRIVED_M and t.speed_m_s < SETTLED_M_S, f"{off:.1f} m to go, |v| {t.speed_m_s:.1f} m/s"
    if goal.what == "takeoff":
        target = -goal.target_ned_m[2]
        if t.mode == "AUTO.TAKEOFF":
            goal.saw_takeoff_mode = True
        if math.isnan(target):
            done = goal.saw_takeoff_mode and t.mode != "AUTO.TAKEOFF" and t.in_air
            return done, f"altitude {t.altitude_m:.1f} m"
        done = abs(t.altitude_m - target) < ALT_TOLERANCE_M
        return done, f"altitude {t.altitude_m:.1f} m of {target:.1f} m"
    return t.on_ground, f"altitude {t.altitude_m:.1f} m, |v| {t.speed_m_s:.1f} m/s"


def _done_text(goal: Goal, t: CobotTrack) -> str:
    if goal.what == "goto":
        g = goal.target_ned_m
        off = math.dist(t.p_world_ned_m, g)
        return f"arrived at N {g[0]:.1f} E {g[1]:.1f} D {g[2]:.1f} m ({off:.2f} m off)"
    if goal.what == "takeoff":
        return f"reached {t.altitude_m:.1f} m"
    return "on the ground"
