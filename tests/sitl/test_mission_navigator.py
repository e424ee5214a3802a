"""AUTO.MISSION's sequencing (``sitl_models/vehicle/mission/navigator.py``) on a point that
moves where it is told: PX4's reached rules item by item, on vehicle time."""

from __future__ import annotations

import math

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.geodesy import GeoOrigin, ned_to_geo
from sitl_models.vehicle.mission.navigator import Leg, Navigator, NavParams
from sitl_models.vehicle.mission.store import MISSION, MissionItem, PlanStore

GEO = GeoOrigin(10.0, 20.0, 100.0, 2574.7e3)
REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
NP = NavParams(
    acc_rad_m=2.0, alt_rad_m=0.8, yaw_err_rad=math.radians(12.0), takeoff_alt_m=2.5, cruise_m_s=1.0
)
HOME = (0.0, 0.0, 0.0)


def item(cmd: int, n: float = 0.0, e: float = 0.0, alt: float = 3.0, **p: float) -> MissionItem:
    if cmd in (
        mavlink.MAV_CMD_DO_CHANGE_SPEED,
        mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
        mavlink.MAV_CMD_NAV_DELAY,
    ):
        return MissionItem(cmd, mavlink.MAV_FRAME_MISSION, p.get("p1", 0.0), p.get("p2", 0.0))
    lat, lon, _ = ned_to_geo(GEO, n, e, 0.0)
    return MissionItem(
        cmd, REL, p.get("p1", 0.0), p.get("p2", 0.0), 0.0, p.get("p4", math.nan), lat, lon, alt
    )


def nav_of(*items: MissionItem) -> Navigator:
    store = PlanStore()
    store.commit(MISSION, list(items))
    nav = Navigator(store, GEO)
    nav.start(landed=False)
    return nav


P3 = tuple[float, float, float]


def fly(
    nav: Navigator, p: P3, yaw: float = 0.0, t0: float = 0.0, seconds: float = 60.0, landed: bool = False
) -> tuple[list[tuple[float, int]], Leg, P3]:
    """Move a point at 1 m/s toward each leg's target (yaw snaps to the leg's); the reached items."""
    reached: list[tuple[float, int]] = []
    t, dt = t0, 0.02
    leg = nav.step(t, p, yaw, landed, HOME, NP)
    while t < t0 + seconds and not nav.finished:
        leg = nav.step(t, p, yaw, landed, HOME, NP)
        if nav.reached >= 0 and (not reached or reached[-1][1] != nav.reached):
            reached.append((t, nav.reached))
        tg = leg.target_ned_m
        d = math.dist(tg, p)
        k = min(1.0, dt / d) if d > 0 else 0.0
        p = (p[0] + (tg[0] - p[0]) * k, p[1] + (tg[1] - p[1]) * k, p[2] + (tg[2] - p[2]) * k)
        if math.isfinite(leg.yaw_rad):
            yaw = leg.yaw_rad
        t += dt
    if nav.reached >= 0 and (not reached or reached[-1][1] != nav.reached):
        reached.append((t, nav.reached))
    return reached, leg, p


def test_waypoints_radius_hold_and_speed() -> None:
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(
        item(wp, 10.0, 0.0, p2=0.5),  # its own acceptance radius
        item(mavlink.MAV_CMD_DO_CHANGE_SPEED, p1=1.0, p2=0.4),
        item(wp, 10.0, 10.0, p1=3.0),  # NAV_ACC_RAD, then 3 s of hold
    )
    reached, leg, p = fly(nav, (0.0, 0.0, -3.0))
    assert [s for _, s in reached] == [0, 1, 2]
    assert reached[0][0] >= 9.5 - 0.1  # within 0.5 m of 10 m at 1 m/s
    assert reached[1][0] - reached[0][0] < 0.05  # DO_CHANGE_SPEED at once (the next tick)
    assert nav.speed_m_s == 0.4
    assert 8.0 + 3.0 - 0.1 <= reached[2][0] - reached[1][0] <= 8.0 + 3.0 + 0.5  # 2 m radius, 3 s hold
    assert nav.finished
    assert nav.step(60.0, p, 0.0, False, HOME, NP).kind == "hold"  # finished: hold where it is
    assert leg.kind == "go"
    assert nav.state(True, False) == mavlink.MISSION_STATE_COMPLETE


def test_heading_is_waited_for_and_faces_the_waypoint() -> None:
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(item(wp, 5.0, 0.0, p4=90.0), item(wp, 5.0, 5.0))
    leg = nav.step(0.0, (4.0, 0.0, -3.0), 0.0, False, HOME, NP)  # in the radius, heading north
    assert nav.reached == -1  # heading 90 deg not reached yet
    assert math.isclose(leg.yaw_rad, math.pi / 2)
    nav.step(0.1, (4.0, 0.0, -3.0), math.radians(85.0), False, HOME, NP)
    assert nav.reached == 0
    leg = nav.step(0.2, (4.0, 0.0, -3.0), math.radians(85.0), False, HOME, NP)
    assert math.isclose(leg.yaw_rad, math.atan2(5.0, 1.0))  # NaN yaw: toward the waypoint


def test_takeoff_inserted_on_the_ground_and_takeoff_item_on_altitude() -> None:
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(item(wp, 10.0, 0.0, alt=1.0))
    leg = nav.step(0.0, (0.0, 0.0, 0.0), 0.0, True, HOME, NP)
    assert leg.kind == "climb"
    assert leg.target_ned_m == (0.0, 0.0, -2.5)  # at least MIS_TAKEOFF_ALT
    nav2 = nav_of(item(mavlink.MAV_CMD_NAV_TAKEOFF, alt=4.0), item(wp, 3.0, 0.0, alt=4.0))
    leg = nav2.step(0.0, (0.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav2.reached == -1
    assert leg.target_ned_m[2] == -4.0
    nav2.step(0.1, (0.0, 0.0, -3.3), 0.0, False, HOME, NP)  # within NAV_MC_ALT_RAD of 4 m
    assert nav2.reached == 0


def test_land_rtl_and_delay() -> None:
    land = item(mavlink.MAV_CMD_NAV_LAND, 3.0, 0.0, alt=0.0)
    nav = nav_of(item(mavlink.MAV_CMD_NAV_DELAY, p1=2.0), land)
    assert nav.step(0.0, (0.0, 0.0, -3.0), 0.0, False, HOME, NP).kind == "hold"
    nav.step(1.9, (0.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav.reached == -1
    nav.step(2.0, (0.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav.reached == 0
    assert nav.step(2.1, (0.0, 0.0, -3.0), 0.0, False, HOME, NP).kind == "go"  # over the spot first
    assert nav.step(2.2, (2.5, 0.0, -3.0), 0.0, False, HOME, NP).kind == "land"
    nav.on_landed()
    assert nav.reached == 1
    assert nav.finished
    rtl = nav_of(item(mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH))
    assert rtl.step(0.0, (5.0, 0.0, -3.0), 0.0, False, HOME, NP).kind == "rtl"
    assert rtl.reached == 0


def test_set_current_jumps_and_a_new_upload_restarts() -> None:
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(item(wp, 1.0), item(wp, 20.0), item(wp, 40.0))
    nav.step(0.0, (1.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav.reached == 0
    nav.store.set_current(2)
    leg = nav.step(0.1, (1.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav.current == 2
    assert math.isclose(leg.target_ned_m[0], 40.0, abs_tol=1e-6)
    nav.store.commit(MISSION, [item(wp, 7.0)])
    nav.step(0.2, (1.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert (nav.current, nav.reached, nav.finished) == (0, -1, False)


def jump(target: int, repeat: int) -> MissionItem:
    return MissionItem(mavlink.MAV_CMD_DO_JUMP, mavlink.MAV_FRAME_MISSION, float(target), float(repeat))


def test_do_jump_repeats_then_goes_on() -> None:
    """WP0, WP1, DO_JUMP to 0 twice, WP3: three laps of 0-1, then 3; the jump never reached."""
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(item(wp, 3.0), item(wp, 3.0, 3.0), jump(0, 2), item(wp, 0.0, 3.0))
    reached, _, _ = fly(nav, (0.0, 0.0, -3.0), seconds=120.0)
    assert [s for _, s in reached] == [0, 1, 0, 1, 0, 1, 3]
    assert nav.take_jump_changes() == [2, 2]  # each jump taken, reported once
    assert nav.take_jump_changes() == []
    assert nav.finished
    assert nav.store.jumps_taken == {}  # ended on its last item: the counts start over (PX4)
    nav.start(landed=False)  # a finished mission starts over, its jumps again
    reached, _, _ = fly(nav, (0.0, 3.0, -3.0), seconds=120.0)
    assert [s for _, s in reached] == [0, 1, 0, 1, 0, 1, 3]


def test_do_jump_last_item_and_used_up_counts() -> None:
    """A mission ending in a DO_JUMP finishes after its laps; its counts stay used up (PX4 zeroes
    them only when the last item is flown), until it starts over."""
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(item(wp, 3.0), item(wp, 3.0, 3.0), jump(0, 1))
    reached, _, _ = fly(nav, (0.0, 0.0, -3.0), seconds=120.0)
    assert [s for _, s in reached] == [0, 1, 0, 1]
    assert nav.finished
    assert nav.current == 1
    assert nav.store.jumps_taken == {2: 1}
    nav.start(landed=False)
    assert nav.store.jumps_taken == {}


def test_do_jump_current_is_resolved_without_counting() -> None:
    """A DO_JUMP as the current item (uploaded or set) leads to its target, uncounted; a target
    outside the list or a loop of jumps ends the mission; a new upload zeroes the counts."""
    wp = mavlink.MAV_CMD_NAV_WAYPOINT
    nav = nav_of(jump(2, 1), item(wp, 20.0), item(wp, 3.0))
    assert nav.current == 2  # resolved on start
    assert nav.store.jumps_taken == {}
    nav.store.set_current(0)
    leg = nav.step(0.0, (0.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert nav.current == 2
    assert math.isclose(leg.target_ned_m[0], 3.0, abs_tol=1e-6)
    assert nav.take_jump_changes() == []
    assert nav.wants_lift()
    out = nav_of(item(wp, 1.0), jump(7, 3))  # target 7 of 2 items
    out.step(0.0, (1.0, 0.0, -3.0), 0.0, False, HOME, NP)
    assert out.reached == 0
    assert out.finished
    loop = nav_of(jump(1, 5), jump(0, 5), item(wp, 1.0))  # ten jump items in a row: no item
    assert loop.finished
    assert loop.step(0.0, (0.0, 0.0, -3.0), 0.0, False, HOME, NP).kind == "hold"
    nav.store.jumps_taken[0] = 1
    nav.store.commit(MISSION, [jump(1, 1), item(wp, 1.0)])
    assert nav.store.jumps_taken == {}
