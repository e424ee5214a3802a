"""The commander's side of missions, pure: AUTO.MISSION refused without a mission, the mission's
take-off from the ground, GF_ACTION's modes on a breach, DO_ORBIT's refusals and limits."""

from __future__ import annotations

import math

import pytest

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.commander import ACCEPTED, DENIED, TEMP_REJECTED, Commander, Sensed
from sitl_models.vehicle.geodesy import GeoOrigin, ned_to_geo
from sitl_models.vehicle.mission.navigator import Navigator
from sitl_models.vehicle.mission.store import MISSION, MissionItem, PlanStore
from sitl_models.vehicle.px4_modes import FlightMode
from sitl_models.vehicle.vehicle_params import make_store

CFG = load_airframe("titan")
HOVER_N = CFG.cobot.mass_kg * CFG.world.gravity_m_s2
GEO = GeoOrigin.of(CFG.world)


def sensed(t: float = 0.0, z: float = -0.04, on_ground: bool = True) -> Sensed:
    return Sensed(t, (0.0, 0.0, z), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), on_ground, False, False, 1.0)


def flying() -> tuple[Commander, PlanStore]:
    store = PlanStore()
    c = Commander(make_store(CFG, 1), HOVER_N, CFG.world.gravity_m_s2)
    c.navigator = Navigator(store, GEO)
    c.arm(sensed())
    c.land = type(c.land)(False, math.nan)  # in the air
    return c, store


def mode_of(c: Commander) -> FlightMode:
    return c.mode


def test_mission_mode_needs_a_mission_and_climbs_from_the_ground() -> None:
    store = PlanStore()
    c = Commander(make_store(CFG, 1), HOVER_N, CFG.world.gravity_m_s2)
    c.navigator = Navigator(store, GEO)
    out = c.set_mode(FlightMode.MISSION, sensed())
    assert out.result == TEMP_REJECTED
    assert "no valid mission" in out.reason
    lat, lon, _ = ned_to_geo(GEO, 10.0, 0.0, 0.0)
    wp = MissionItem(
        mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, x=lat, y=lon, z=3.0
    )
    store.commit(MISSION, [wp])
    c.arm(sensed())
    assert c.set_mode(FlightMode.MISSION, sensed()).result == ACCEPTED
    t = 0.0
    for _ in range(800):  # 3.2 s: spool-up, then the take-off ramp toward 3 m
        t += 0.004
        c.update(sensed(t), 0.004)
    assert c.engaged
    assert c.leg is not None
    assert c.leg.kind == "climb"
    assert c.landed_state() == mavlink.MAV_LANDED_STATE_TAKEOFF


def test_geofence_actions() -> None:
    for action, mode in ((2, FlightMode.HOLD), (3, FlightMode.RTL), (5, FlightMode.LAND)):
        c, _ = flying()
        c.geofence_breach(sensed(z=-3.0, on_ground=False), action, "outside inclusion fence")
        assert mode_of(c) is mode
        assert c.failsafe == "geofence"
        assert any(text.startswith("Geofence breach: outside inclusion fence") for _, text in c.outbox)
    c, _ = flying()
    c.geofence_breach(sensed(z=-3.0, on_ground=False), 1, "over GF_MAX_VER_DIST 4 m")
    assert mode_of(c) is FlightMode.HOLD  # the arming mode: a warning changes nothing
    assert c.outbox[-1] == (mavlink.MAV_SEVERITY_CRITICAL, "Geofence breach: over GF_MAX_VER_DIST 4 m")
    c.geofence_breach(sensed(z=-3.0, on_ground=False), 4, "inside exclusion circle")
    assert c.terminated
    assert not c.armed


def test_orbit_refusals_and_limits() -> None:
    c = Commander(make_store(CFG, 1), HOVER_N, CFG.world.gravity_m_s2)
    assert c.orbit_command(sensed(), 3.0, 1.0, 0.0, None, None).result == TEMP_REJECTED  # disarmed
    c, _ = flying()
    s = sensed(z=-3.0, on_ground=False)
    too_fast = c.orbit_command(s, 3.0, 2.0, 0.0, (5.0, 0.0), None)  # 4 > MPC_ACC_HOR 1 x 3 m
    assert too_fast.result == DENIED
    assert "too fast" in too_fast.reason
    assert c.orbit_command(s, -3.0, 1.0, 0.0, (5.0, 0.0), None).result == ACCEPTED
    assert mode_of(c) is FlightMode.ORBIT
    assert c.orbit is not None
    assert c.orbit.speed_m_s == -1.0  # counter-clockwise
    assert c.orbit.z_ned_m == -3.0
    assert c.orbit_command(s, math.nan, 0.5, math.nan, None, -4.0).result == ACCEPTED  # NaN keeps
    assert c.orbit.radius_m == 3.0
    assert c.orbit.speed_m_s == -0.5
    assert c.orbit.center_ne_m == (5.0, 0.0)


def test_return_lands_at_the_closest_rally_point() -> None:
    """PX4's RTL_TYPE 0: home or the closest uploaded rally point."""
    c, store = flying()
    far = ned_to_geo(GEO, -40.0, 0.0, 0.0)
    near = ned_to_geo(GEO, 12.0, 3.0, 0.0)
    rally = mavlink.MAV_CMD_NAV_RALLY_POINT
    frame = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
    store.commit(
        2,
        [
            MissionItem(rally, frame, x=far[0], y=far[1], z=2.0),
            MissionItem(rally, frame, x=near[0], y=near[1]),
        ],
    )
    s = Sensed(0.0, (10.0, 0.0, -3.0), (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0), False, False, False, 1.0)
    assert c.set_mode(FlightMode.RTL, s).result == ACCEPTED
    t = 0.0
    while c._auto is not None and c._auto.rtl_phase == "climb" and t < 30.0:
        t += 0.004
        c.update(Sensed(t, s.p_ned_m, s.v_ned_m_s, s.q_ned_frd, False, False, False, 1.0), 0.004)
    assert c._auto is not None
    assert c._auto.rtl_phase == "return"
    assert c.rtl_to == "rally point 1"
    assert c._auto.target[:2] == pytest.approx((12.0, 3.0), abs=1e-6)
