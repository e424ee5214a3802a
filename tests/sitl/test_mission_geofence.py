"""The geofence check (``sitl_models/vehicle/mission/geofence.py``): inclusion and exclusion
polygons and circles built from fence items, the maximum distance and height from home."""

from __future__ import annotations

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.geodesy import GeoOrigin, ned_to_geo
from sitl_models.vehicle.mission.geofence import Geofence, inside_polygon
from sitl_models.vehicle.mission.store import MissionItem

GEO = GeoOrigin(10.0, 20.0, 0.0, 2574.7e3)
REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
HOME = (0.0, 0.0, 0.0)


def vertex(cmd: int, n: float, e: float, count: int) -> MissionItem:
    lat, lon, _ = ned_to_geo(GEO, n, e, 0.0)
    return MissionItem(cmd, REL, float(count), 0, 0, 0, lat, lon, 0.0)


def square(cmd: int, half_m: float, cn: float = 0.0, ce: float = 0.0) -> list[MissionItem]:
    corners = ((-1, -1), (-1, 1), (1, 1), (1, -1))
    return [vertex(cmd, cn + a * half_m, ce + b * half_m, 4) for a, b in corners]


def test_polygon_ray_casting() -> None:
    tri = ((0.0, 0.0), (10.0, 0.0), (0.0, 10.0))
    assert inside_polygon(2.0, 2.0, tri)
    assert not inside_polygon(8.0, 8.0, tri)
    assert not inside_polygon(-1.0, 1.0, tri)


def test_inclusion_exclusion_and_circles() -> None:
    inc = mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
    exc = mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION
    hole = vertex(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION, -5.0, -5.0, 0)
    hole = MissionItem(hole.command, REL, 2.0, 0, 0, 0, hole.x, hole.y, 0.0)
    fence = Geofence.of((*square(inc, 10.0), *square(exc, 2.0, 5.0, 5.0), hole), GEO)
    assert len(fence.polygons) == 2
    assert len(fence.circles) == 1
    assert fence.check((0.0, 0.0, -3.0), HOME, 0.0, 0.0) is None
    assert fence.check((12.0, 0.0, -3.0), HOME, 0.0, 0.0) == "outside inclusion fence"
    assert fence.check((5.0, 5.0, -3.0), HOME, 0.0, 0.0) == "inside exclusion polygon"
    assert fence.check((-5.5, -5.0, -3.0), HOME, 0.0, 0.0) == "inside exclusion circle"
    # a second inclusion circle far away: inside either inclusion is inside
    far = vertex(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, 30.0, 0.0, 0)
    far = MissionItem(far.command, REL, 5.0, 0, 0, 0, far.x, far.y, 0.0)
    fence2 = Geofence.of((*square(inc, 10.0), far), GEO)
    assert fence2.check((31.0, 0.0, -3.0), HOME, 0.0, 0.0) is None
    assert fence2.check((20.0, 0.0, -3.0), HOME, 0.0, 0.0) == "outside inclusion fence"


def test_max_distance_and_height() -> None:
    empty = Geofence()
    assert empty.empty
    assert empty.check((30.0, 40.0, -5.0), HOME, 0.0, 0.0) is None
    assert empty.check((30.0, 40.0, -5.0), HOME, 49.0, 0.0) == "over GF_MAX_HOR_DIST 49 m"
    assert empty.check((30.0, 40.0, -5.0), HOME, 51.0, 4.0) == "over GF_MAX_VER_DIST 4 m"
    assert empty.check((30.0, 40.0, -5.0), (0.0, 0.0, -2.0), 51.0, 4.0) is None  # height above home
