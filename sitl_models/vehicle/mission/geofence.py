"""The geofence as PX4's navigator checks it (``navigator/geofence.cpp``), pure.

Built from the stored fence items (``store.FENCE``) in the local NED frame: polygons from runs of
NAV_FENCE_POLYGON_VERTEX_INCLUSION / _EXCLUSION items (param1 = the polygon's vertex count),
circles from NAV_FENCE_CIRCLE_INCLUSION / _EXCLUSION (param1 = radius); a return point is kept
but not used. A position is inside when it is inside at least one inclusion fence (if there is
any) and inside no exclusion fence (PX4's ``isInsidePolygonOrCircle``: the fences' altitudes are
not used), and within GF_MAX_HOR_DIST of home horizontally and GF_MAX_VER_DIST above home (each
off at 0). ``check`` returns the reason for a breach or None.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc.quat import Vec3
from sitl_models.vehicle.geodesy import GeoOrigin, geo_to_ned

from .store import MissionItem

POLY_IN = int(mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION)
POLY_OUT = int(mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
CIRCLE_IN = int(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION)
CIRCLE_OUT = int(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION)

# GF_ACTION
ACTION_NONE, ACTION_WARN, ACTION_HOLD, ACTION_RTL, ACTION_TERMINATE, ACTION_LAND = range(6)
ACTION_NAMES = {
    ACTION_WARN: "warning",
    ACTION_HOLD: "Hold",
    ACTION_RTL: "Return",
    ACTION_TERMINATE: "termination",
    ACTION_LAND: "Land",
}


@dataclass(frozen=True, slots=True)
class Polygon:
    inclusion: bool
    vertices_ne_m: tuple[tuple[float, float], ...]


@dataclass(frozen=True, slots=True)
class Circle:
    inclusion: bool
    center_ne_m: tuple[float, float]
    radius_m: float


def inside_polygon(n: float, e: float, vertices: tuple[tuple[float, float], ...]) -> bool:
    """Even-odd ray casting (PX4's insidePolygon)."""
    inside = False
    j = len(vertices) - 1
    for i, (ni, ei) in enumerate(vertices):
        nj, ej = vertices[j]
        if (ei > e) != (ej > e) and n < (nj - ni) * (e - ei) / (ej - ei) + ni:
            inside = not inside
        j = i
    return inside


@dataclass(frozen=True, slots=True)
class Geofence:
    polygons: tuple[Polygon, ...] = ()
    circles: tuple[Circle, ...] = ()

    @classmethod
    def of(cls, items: tuple[MissionItem, ...], geo: GeoOrigin) -> Geofence:
        polys: list[Polygon] = []
        circles: list[Circle] = []
        i = 0
        while i < len(items):
            it = items[i]
            if it.command in (POLY_IN, POLY_OUT):
                count = max(int(it.param1 + 0.5), 1)
                run = items[i : i + count]
                ne = tuple(geo_to_ned(geo, v.x, v.y, 0.0)[:2] for v in run)
                polys.append(Polygon(it.command == POLY_IN, ne))
                i += count
                continue
            if it.command in (CIRCLE_IN, CIRCLE_OUT):
                n, e, _ = geo_to_ned(geo, it.x, it.y, 0.0)
                circles.append(Circle(it.command == CIRCLE_IN, (n, e), abs(it.param1)))
            i += 1
        return cls(tuple(polys), tuple(circles))

    @property
    def empty(self) -> bool:
        return not self.polygons and not self.circles

    def check(self, p_ned_m: Vec3, home_ned_m: Vec3, max_hor_m: float, max_ver_m: float) -> str | None:
        n, e, d = p_ned_m
        if max_hor_m > 0.0 and math.hypot(n - home_ned_m[0], e - home_ned_m[1]) > max_hor_m:
            return f"over GF_MAX_HOR_DIST {max_hor_m:g} m"
        if max_ver_m > 0.0 and home_ned_m[2] - d > max_ver_m:
            return f"over GF_MAX_VER_DIST {max_ver_m:g} m"
        any_inclusion = False
        inside_inclusion = False
        for poly in self.polygons:
            inside = inside_polygon(n, e, poly.vertices_ne_m)
            if poly.inclusion:
                any_inclusion = True
                inside_inclusion = inside_inclusion or inside
            elif inside:
                return "inside exclusion polygon"
        for c in self.circles:
            inside = math.hypot(n - c.center_ne_m[0], e - c.center_ne_m[1]) <= c.radius_m
            if c.inclusion:
                any_inclusion = True
                inside_inclusion = inside_inclusion or inside
            elif inside:
                return "inside exclusion circle"
        if any_inclusion and not inside_inclusion:
            return "outside inclusion fence"
        return None
