"""Local NED <-> latitude/longitude on a sphere (Titan's mean radius from the configuration).

The local frame's origin is the world's (``world.origin_lat_deg``, ``origin_lon_deg``,
``origin_alt_m``); the mapping is the equirectangular one about the origin (as PX4's
map_projection for small distances): lat = lat0 + north / R, lon = lon0 + east / (R cos lat0),
alt = alt0 - down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from companion.airframe.params import World


@dataclass(frozen=True, slots=True)
class GeoOrigin:
    lat_deg: float
    lon_deg: float
    alt_m: float
    radius_m: float

    @classmethod
    def of(cls, world: World) -> GeoOrigin:
        return cls(world.origin_lat_deg, world.origin_lon_deg, world.origin_alt_m, world.body_radius_m)


def ned_to_geo(o: GeoOrigin, north_m: float, east_m: float, down_m: float) -> tuple[float, float, float]:
    """(lat_deg, lon_deg, alt_m above the datum) of a local NED point."""
    lat = o.lat_deg + math.degrees(north_m / o.radius_m)
    lon = o.lon_deg + math.degrees(east_m / (o.radius_m * math.cos(math.radians(o.lat_deg))))
    lon = (lon + 180.0) % 360.0 - 180.0
    return lat, lon, o.alt_m - down_m


def geo_to_ned(o: GeoOrigin, lat_deg: float, lon_deg: float, alt_m: float) -> tuple[float, float, float]:
    north = math.radians(lat_deg - o.lat_deg) * o.radius_m
    dlon = (lon_deg - o.lon_deg + 180.0) % 360.0 - 180.0
    east = math.radians(dlon) * o.radius_m * math.cos(math.radians(o.lat_deg))
    return north, east, o.alt_m - alt_m
