"""AUTO.MISSION: which item is flown and when it counts as reached, as PX4's navigator
(``navigator/mission.cpp``, ``mission_block.cpp: is_mission_item_reached``) sequences it.

Pure: ``step`` takes the vehicle time, the estimate and the landed flag, and returns the ``Leg``
the commander flies this tick (a target in local NED, the speed, a yaw, the kind: go, climb,
land, hold, or hand over to Return). At most one item is passed per tick, so every reached item
is reported (MISSION_ITEM_REACHED). Rules (PX4 multicopter):

* a position item (WAYPOINT, LOITER_TIME, LOITER_UNLIM, TAKEOFF, LAND) is flown to at the
  cruise speed (MPC_XY_CRUISE, or the last DO_CHANGE_SPEED of the mission); a WAYPOINT is reached
  within its acceptance radius (param2 if > 0, else NAV_ACC_RAD) horizontally and NAV_MC_ALT_RAD
  vertically, then its yaw (param4, if not NaN) within MIS_YAW_ERR, then its hold time (param1);
  LOITER_TIME the same with param1 as the time; LOITER_UNLIM never; TAKEOFF on the altitude alone
  (within NAV_MC_ALT_RAD, or half the take-off height if that is smaller); LAND when landed;
* with a NaN yaw the vehicle heads toward the item while it is more than ``HEADING_MIN_M`` away
  (PX4's MPC_YAW_MODE 0, "towards waypoint");
* landed at the start (or at a WAYPOINT after a landing), the vehicle first takes off to the item's
  altitude, at least MIS_TAKEOFF_ALT above home (PX4 inserts a take-off);
* items without a position are reached at once (DO_CHANGE_SPEED sets the speed; NAV_DELAY waits
  param1 s); NAV_RETURN_TO_LAUNCH is reached and hands over to Return mode;
* DO_JUMP (PX4's ``MissionBase::getNonJumpItem``) is never the current item: passing on from an
  item, a DO_JUMP whose count (taken so far) is below its repeat count (param2) is counted and
  followed to its target (param1), one whose repeats are used up is stepped over; a current item
  that is a DO_JUMP (an upload or MISSION_SET_CURRENT pointing at one) is resolved the same way
  without counting. A target outside the list, or more than ``MAX_JUMP_ITERATION`` jump items in
  a row, ends the mission there. A DO_JUMP is not reported reached; each jump taken is reported
  (``take_jump_changes``: the mission link sends that item again, PX4's item_do_jump_changed).
  The counts start at 0 with every new mission and when a finished mission starts over; PX4
  also zeroes them when the mission ends on its last item;
* after the last item the mission is finished (MISSION_STATE_COMPLETE) and the vehicle holds where
  it is (or stays landed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc.quat import Vec3
from sitl_models.vehicle.geodesy import GeoOrigin, geo_to_ned

from .store import MISSION, RALLY, MissionItem, PlanStore

HEADING_MIN_M = 1.0
WP = int(mavlink.MAV_CMD_NAV_WAYPOINT)
TAKEOFF = int(mavlink.MAV_CMD_NAV_TAKEOFF)
LAND = int(mavlink.MAV_CMD_NAV_LAND)
LOITER_TIME = int(mavlink.MAV_CMD_NAV_LOITER_TIME)
LOITER_UNLIM = int(mavlink.MAV_CMD_NAV_LOITER_UNLIM)
RTL = int(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH)
CHANGE_SPEED = int(mavlink.MAV_CMD_DO_CHANGE_SPEED)
DELAY = int(mavlink.MAV_CMD_NAV_DELAY)
JUMP = int(mavlink.MAV_CMD_DO_JUMP)
MAX_JUMP_ITERATION = 10  # PX4's MissionBase::MAX_JUMP_ITERATION
POSITION_CMDS = frozenset((WP, TAKEOFF, LAND, LOITER_TIME, LOITER_UNLIM))


@dataclass(frozen=True, slots=True)
class NavParams:
    acc_rad_m: float  # NAV_ACC_RAD
    alt_rad_m: float  # NAV_MC_ALT_RAD
    yaw_err_rad: float  # MIS_YAW_ERR
    takeoff_alt_m: float  # MIS_TAKEOFF_ALT
    cruise_m_s: float  # MPC_XY_CRUISE


@dataclass(frozen=True, slots=True)
class Leg:
    kind: str  # "go", "climb", "land", "hold", "rtl"
    target_ned_m: Vec3
    speed_m_s: float
    yaw_rad: float = math.nan  # NaN: keep the heading


def wrap_pi(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class Navigator:
    """The mission's progress (module doc); the current item is the store's ``current_seq``."""

    def __init__(self, store: PlanStore, geo: GeoOrigin) -> None:
        self.store = store
        self.geo = geo
        self.reached = -1  # the last item reached (MISSION_ITEM_REACHED), -1 none
        self.finished = False
        self.started = False
        self.speed_m_s = math.nan  # DO_CHANGE_SPEED of this mission
        self._versions = (-1, -1)
        self._pos_reached_t = math.nan
        self._yaw_sp = math.nan
        self._takeoff_first = False
        self._hold_ned_m: Vec3 | None = None
        self._climb_from: tuple[float, float] | None = None
        self._rally_version = -1
        self._rally: list[tuple[float, float]] = []
        self.changed = False  # progress to report (the vehicle pokes its mission link)
        self._jump_changes: list[int] = []  # jump items taken since the last report

    # ---- state -----------------------------------------------------------------------------
    @property
    def items(self) -> tuple[MissionItem, ...]:
        return self.store.items[MISSION]

    @property
    def valid(self) -> bool:
        return len(self.items) > 0

    @property
    def current(self) -> int:
        return self.store.current_seq

    def _sync(self) -> None:
        """A new mission (upload, clear) restarts; MISSION_SET_CURRENT jumps to its item."""
        v = (self.store.version[MISSION], self.store.current_version)
        if v == self._versions:
            return
        if v[0] != self._versions[0]:
            self.reached, self.finished, self.started, self.speed_m_s = -1, False, False, math.nan
        else:
            self.finished = False
        self._versions = v
        self._new_item()

    def _new_item(self) -> None:
        self._pos_reached_t = math.nan
        self._yaw_sp = math.nan
        self._hold_ned_m = None
        self._climb_from = None
        self.changed = True

    def start(self, landed: bool) -> None:
        """Entering AUTO.MISSION: a finished mission starts over, an unfinished one goes on."""
        self._sync()
        if self.finished:
            self.store.current_seq, self.reached, self.finished = 0, -1, False
            self.speed_m_s = math.nan
            self.store.jumps_taken.clear()
        self.started = True
        self._takeoff_first = landed
        self._resolve_current()
        self._new_item()

    def state(self, in_mission: bool, paused: bool) -> int:
        """MISSION_CURRENT.mission_state as PX4's get_mission_state."""
        self._sync()
        if not self.valid:
            return int(mavlink.MISSION_STATE_UNKNOWN)
        if self.reached < 0 and not self.finished:
            return int(mavlink.MISSION_STATE_NOT_STARTED)
        if self.finished:
            return int(mavlink.MISSION_STATE_COMPLETE)
        if in_mission:
            return int(mavlink.MISSION_STATE_ACTIVE)
        return int(mavlink.MISSION_STATE_PAUSED if paused else mavlink.MISSION_STATE_UNKNOWN)

    # ---- geometry --------------------------------------------------------------------------
    def item_ned(self, it: MissionItem, home_ned_m: Vec3, p_ned_m: Vec3) -> Vec3:
        """The item's position in local NED (lat/lon 0/0 of a TAKEOFF or LAND: here)."""
        if it.command in (TAKEOFF, LAND) and it.x == 0.0 and it.y == 0.0:
            n, e = p_ned_m[0], p_ned_m[1]
        else:
            n, e, _ = geo_to_ned(self.geo, it.x, it.y, 0.0)
        d = home_ned_m[2] - it.z if it.relative_alt else self.geo.alt_m - it.z
        return n, e, d

    # ---- the tick --------------------------------------------------------------------------
    def step(
        self, t_s: float, p_ned_m: Vec3, yaw_rad: float, landed: bool, home_ned_m: Vec3, np: NavParams
    ) -> Leg:
        self._sync()
        items = self.items
        if self.finished or not items or self.current >= len(items):
            if not self.finished and items:
                self._finish()
            return self._hold(p_ned_m)
        if items[self.current].command == JUMP and not self._resolve_current():
            return self._hold(p_ned_m)
        it = items[self.current]
        cmd = it.command
        speed = self.speed_m_s if math.isfinite(self.speed_m_s) else np.cruise_m_s
        if cmd not in POSITION_CMDS:
            return self._non_position(t_s, it, p_ned_m)
        target = self.item_ned(it, home_ned_m, p_ned_m)
        if cmd == LAND:
            if landed and self._hold_ned_m is not None:
                self._advance()
                return self._hold(p_ned_m)
            if math.hypot(target[0] - p_ned_m[0], target[1] - p_ned_m[1]) > np.acc_rad_m and not landed:
                return Leg("go", (target[0], target[1], p_ned_m[2]), speed, self._heading(p_ned_m, target))
            self._hold_ned_m = target  # descending
            return Leg("land", target, speed)
        if cmd == TAKEOFF:
            height = home_ned_m[2] - target[2]
            rad = np.alt_rad_m if not 0.0 < height < np.alt_rad_m else height / 2.0
            leg = Leg("climb", self._climb_point(p_ned_m, target[2]), speed)
            if not landed and p_ned_m[2] < target[2] + rad:
                self._takeoff_first = False
                self._advance()
            return leg
        if landed or self._takeoff_first:
            z = min(target[2], home_ned_m[2] - np.takeoff_alt_m)
            if landed or p_ned_m[2] - z > np.alt_rad_m:
                self._takeoff_first = True
                return Leg("climb", self._climb_point(p_ned_m, z), speed)
            self._takeoff_first = False
        yaw = it.param4 if cmd in (WP, LOITER_TIME) else math.nan
        yaw_sp = math.radians(yaw) if math.isfinite(yaw) and cmd == WP else self._heading(p_ned_m, target)
        if not math.isnan(self._pos_reached_t) or self._in_radius(it, target, p_ned_m, np):
            if math.isnan(self._pos_reached_t):
                self._pos_reached_t = t_s
            if cmd == LOITER_UNLIM:
                return Leg("go", target, speed, yaw_sp)
            if (
                cmd == WP
                and math.isfinite(yaw)
                and abs(wrap_pi(math.radians(yaw) - yaw_rad)) >= np.yaw_err_rad
            ):
                self._pos_reached_t = t_s  # the hold time counts from the heading reached
                return Leg("go", target, speed, yaw_sp)
            hold = it.param1 if math.isfinite(it.param1) and it.param1 > 0.0 else 0.0
            if t_s - self._pos_reached_t >= hold - 1e-9:
                self._advance()
        return Leg("go", target, speed, yaw_sp)

    def _in_radius(self, it: MissionItem, target: Vec3, p: Vec3, np: NavParams) -> bool:
        rad = (
            it.param2 if it.command == WP and math.isfinite(it.param2) and it.param2 > 1e-6 else np.acc_rad_m
        )
        return math.hypot(target[0] - p[0], target[1] - p[1]) <= rad and abs(target[2] - p[2]) <= np.alt_rad_m

    def _climb_point(self, p: Vec3, z: float) -> Vec3:
        """Straight up from where the climb began."""
        if self._climb_from is None:
            self._climb_from = (p[0], p[1])
        return self._climb_from[0], self._climb_from[1], z

    def rally_ne(self) -> list[tuple[float, float]]:
        """The uploaded rally points, north/east in the local frame (Return's landing choices)."""
        v = self.store.version[RALLY]
        if v != self._rally_version:
            self._rally_version = v
            self._rally = [
                geo_to_ned(self.geo, it.x, it.y, 0.0)[:2] for it in self.store.items[RALLY] if it.is_global
            ]
        return self._rally

    def wants_lift(self) -> bool:
        """Landed in AUTO.MISSION: is there an item to take off for (not finished, not a LAND)?"""
        self._sync()
        if self.finished or not self.valid or self.current >= len(self.items):
            return False
        nxt = self._non_jump(self.current, count=False)
        return nxt is not None and self.items[nxt].command != LAND

    def on_landed(self) -> None:
        """Landing detected: a LAND item being descended is reached."""
        items = self.items
        landing = self.current < len(items) and items[self.current].command == LAND
        if not self.finished and landing and self._hold_ned_m is not None:
            self._advance()

    def _heading(self, p: Vec3, target: Vec3) -> float:
        dn, de = target[0] - p[0], target[1] - p[1]
        if math.hypot(dn, de) > HEADING_MIN_M:
            self._yaw_sp = math.atan2(de, dn)
        return self._yaw_sp

    def _non_position(self, t_s: float, it: MissionItem, p: Vec3) -> Leg:
        if it.command == RTL:
            self._advance()
            return Leg("rtl", p, 0.0)
        if it.command == DELAY:
            if math.isnan(self._pos_reached_t):
                self._pos_reached_t = t_s
            if t_s - self._pos_reached_t < max(it.param1, 0.0) - 1e-9:
                return self._hold(p)
        if it.command == CHANGE_SPEED and math.isfinite(it.param2) and it.param2 > 0.0:
            self.speed_m_s = it.param2
        self._advance()
        return self._hold(p)

    def _hold(self, p: Vec3) -> Leg:
        if self._hold_ned_m is None:
            self._hold_ned_m = p
        return Leg("hold", self._hold_ned_m, 0.0)

    # ---- DO_JUMP ---------------------------------------------------------------------------
    def _non_jump(self, index: int, count: bool) -> int | None:
        """From ``index``, the first item that is not a DO_JUMP, following each jump with repeats
        left (counted when ``count``) and stepping over the others; None past either end, at a
        jump target outside the list, or after MAX_JUMP_ITERATION jump items (module doc)."""
        items, taken = self.items, self.store.jumps_taken
        i = index
        for _ in range(MAX_JUMP_ITERATION):
            if not 0 <= i < len(items):
                return None
            it = items[i]
            if it.command != JUMP:
                return i
            target = int(it.param1) if math.isfinite(it.param1) else -1
            if not 0 <= target < len(items):
                return None
            repeat = int(it.param2) if math.isfinite(it.param2) else 0
            if taken.get(i, 0) < repeat:
                if count:
                    taken[i] = taken.get(i, 0) + 1
                    self._jump_changes.append(i)
                i = target
            else:
                i += 1
        return None

    def _resolve_current(self) -> bool:
        """A current DO_JUMP resolved to the item it leads to, uncounted (PX4's
        loadCurrentMissionItem); False, and the mission finished, when it leads nowhere."""
        if not self.valid or self.current >= len(self.items) or self.items[self.current].command != JUMP:
            return True
        nxt = self._non_jump(self.current, count=False)
        if nxt is None:
            self._finish()
            return False
        self.store.current_seq = nxt
        self.changed = True
        return True

    def take_jump_changes(self) -> list[int]:
        """The DO_JUMP items taken since the last call, in order (each to be sent again)."""
        out, self._jump_changes = self._jump_changes, []
        return out

    def _advance(self) -> None:
        self.reached = self.current
        nxt = self._non_jump(self.current + 1, count=True)
        if nxt is None:
            if self.current + 1 == len(self.items):
                self.store.jumps_taken.clear()  # PX4: completed on its last item
            self._finish()
            return
        self.store.current_seq = nxt
        self._new_item()

    def _finish(self) -> None:
        self.finished = True
        self.changed = True
