"""Local limits: what the GCS refuses before it sends anything, unless the operator adds ``force``.

QGroundControl and MAVProxy send what they are told and leave the judgement to the vehicle; an
operator typing ``goto 1 10000 0 -3`` or ``takeoff 1 alt_m=5000`` means a typo more often than a
flight. So the GCS checks, against the Cobot's own state where that matters, and refuses with the
number that was exceeded:

* ``goto``: the target at most ``goto_max_m`` (horizontal) from where the Cobot is now, and at most
  ``max_alt_m`` above the Home-base datum;
* ``orbit``: the whole circle as a ``goto`` target: its far side at most ``goto_max_m`` from the
  Cobot, the altitude at most ``max_alt_m``, and every point of it inside the geofence;
* ``takeoff``: ``alt_m`` at most ``max_alt_m``;
* ``roll``: a rate (``roll rate W``, ``roll distance D rate_rad_s=R``) at most the companion's own
  limit, as it reports it (SHAPESHIFTER_CONFIGURATION ``max_roll_rate``: the same number its
  rolling supervisor refuses above, so the two can never disagree);
* a geofence (``[geofence]`` of a mission file: ``north_m``/``east_m`` ranges and ``max_alt_m``,
  world NED about the Home-base, once a mission file that has one was run; and the polygons and
  circles of a QGroundControl plan's fence once the plan was uploaded) on ``goto`` targets and
  take-off altitudes.

``force`` (a bare word among the arguments: ``goto 1 300 0 -3 force``) sends the command anyway;
the vehicle and the companion still judge it. The checks are pure functions of the fleet's picture
and the limits (``check``), called by ``table.execute``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import GeoOrigin
from gcs.plan.plan_file import Plan

FORCE = "force"


class GeofenceError(ValueError):
    """A ``[geofence]`` table that cannot be used."""


@dataclass(frozen=True, slots=True)
class Zone:
    """A polygon (world north/east vertices, m) or a circle (centre, radius) of a plan's fence:
    an inclusion zone to stay in, or an exclusion zone to stay out of."""

    inclusion: bool
    vertices_ne_m: tuple[tuple[float, float], ...] = ()
    center_ne_m: tuple[float, float] = (math.nan, math.nan)
    radius_m: float = 0.0

    def contains(self, north_m: float, east_m: float) -> bool:
        if not self.vertices_ne_m:
            return math.hypot(north_m - self.center_ne_m[0], east_m - self.center_ne_m[1]) <= self.radius_m
        inside = False  # ray casting along +east
        v = self.vertices_ne_m
        for (n1, e1), (n2, e2) in zip(v, v[1:] + v[:1], strict=True):
            if (n1 > north_m) != (n2 > north_m):
                e_cross = e1 + (north_m - n1) * (e2 - e1) / (n2 - n1)
                if east_m < e_cross:
                    inside = not inside
        return inside


@dataclass(frozen=True, slots=True)
class Geofence:
    """A box in world NED about the Home-base (m), a ceiling above the datum (m), and the zones of
    an uploaded plan's fence (as PX4 judges them: inside at least one inclusion zone, if there is
    one, and inside no exclusion zone)."""

    north_m: tuple[float, float] = (-math.inf, math.inf)
    east_m: tuple[float, float] = (-math.inf, math.inf)
    max_alt_m: float = math.inf
    source: str = ""
    zones: tuple[Zone, ...] = ()

    def outside(self, north_m: float, east_m: float, alt_m: float) -> str | None:
        """Why the point is outside the fence (NaN coordinates are not checked), or None."""
        for axis, value, (lo, hi) in (("north", north_m, self.north_m), ("east", east_m, self.east_m)):
            if not math.isnan(value) and not lo <= value <= hi:
                return f"{axis} {value:g} m is outside the geofence's {lo:g} .. {hi:g} m{self._of()}"
        if not math.isnan(alt_m) and alt_m > self.max_alt_m:
            return f"altitude {alt_m:g} m is above the geofence's {self.max_alt_m:g} m{self._of()}"
        if self.zones and not (math.isnan(north_m) or math.isnan(east_m)):
            where = f"N {north_m:g} E {east_m:g} m"
            inclusions = [z for z in self.zones if z.inclusion]
            if inclusions and not any(z.contains(north_m, east_m) for z in inclusions):
                return f"{where} is outside the plan's inclusion fence{self._of()}"
            if any(z.contains(north_m, east_m) for z in self.zones if not z.inclusion):
                return f"{where} is inside the plan's exclusion fence{self._of()}"
        return None

    def _of(self) -> str:
        return f" ({self.source})" if self.source else ""

    def describe(self) -> str:
        zones = f", {len(self.zones)} plan fence zones" if self.zones else ""
        return (
            f"geofence north {self.north_m[0]:g} .. {self.north_m[1]:g} m, east {self.east_m[0]:g} .. "
            f"{self.east_m[1]:g} m, altitude <= {self.max_alt_m:g} m{zones}{self._of()}"
        )


def with_plan_fence(limits: OperatorLimits, plan: Plan, origin: GeoOrigin | None) -> OperatorLimits:
    """The limits once ``plan`` was uploaded: its fence (polygons, circles) replaces the zones of
    the geofence (a plan without one clears them, as the upload clears the vehicle's)."""
    if origin is None:
        return limits

    def ne(lat_lon: tuple[float, float]) -> tuple[float, float]:
        n, e, _ = origin.to_ned(lat_lon[0], lat_lon[1], origin.alt_m)
        return (n, e)

    zones = tuple(Zone(p.inclusion, tuple(ne(v) for v in p.vertices_deg)) for p in plan.polygons) + tuple(
        Zone(c.inclusion, center_ne_m=ne(c.center_deg), radius_m=c.radius_m) for c in plan.circles
    )
    fence = limits.geofence or Geofence()
    if not zones and not fence.zones:
        return limits
    source = f"plan {Path(plan.source).name}" if zones else fence.source
    return dataclasses.replace(limits, geofence=dataclasses.replace(fence, zones=zones, source=source))


def parse_geofence(raw: Any, source: str) -> Geofence:
    """``[geofence]`` of a mission file: ``north_m = [lo, hi]``, ``east_m = [lo, hi]``, ``max_alt_m``."""
    if not isinstance(raw, dict):
        raise GeofenceError(f"{source}: [geofence] must be a table")
    extra = set(raw) - {"north_m", "east_m", "max_alt_m"}
    if extra:
        known = "north_m, east_m, max_alt_m"
        raise GeofenceError(f"{source}: [geofence] has unknown keys {sorted(extra)} ({known})")

    def number(v: Any) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool) and not math.isnan(v)

    ranges: dict[str, tuple[float, float]] = {}
    for key in ("north_m", "east_m"):
        v = raw.get(key, [-math.inf, math.inf])
        if not (isinstance(v, list) and len(v) == 2 and all(number(x) for x in v) and v[0] < v[1]):
            raise GeofenceError(f"{source}: [geofence] {key} must be [lower, upper] in m, got {v!r}")
        ranges[key] = (float(v[0]), float(v[1]))
    alt = raw.get("max_alt_m", math.inf)
    if not (number(alt) and alt > 0):
        raise GeofenceError(f"{source}: [geofence] max_alt_m must be a number > 0, got {alt!r}")
    return Geofence(ranges["north_m"], ranges["east_m"], float(alt), source)


@dataclass(frozen=True, slots=True)
class OperatorLimits:
    # Horizontal, from where the Cobot is now: beyond the demo's return from a 100 m roll (and
    # the campaigns' legs), short of a typo's extra zero.
    goto_max_m: float = 1000.0
    max_alt_m: float = 20.0  # above the Home-base datum: take-off and goto targets
    geofence: Geofence | None = None

    def describe(self, fleet: Fleet) -> str:
        comp = fleet.companion
        rate = comp.max_roll_rate_rad_s if comp is not None else math.nan
        roll = "not reported" if math.isnan(rate) else f"{rate:.2f} rad/s (the companion's)"
        fence = self.geofence.describe() if self.geofence is not None else "no geofence"
        return (
            f"limits: goto <= {self.goto_max_m:g} m away, altitude <= {self.max_alt_m:g} m, "
            f"roll rate <= {roll}; {fence} ('force' overrides)"
        )


def change_limits(limits: OperatorLimits, args: Sequence[str], kwargs: Mapping[str, str]) -> OperatorLimits:
    """The console's ``limits goto_max_m=200 max_alt_m=30 fence=off``; ValueError says what is wrong."""
    if args:
        raise ValueError(f"name=value only, got {' '.join(args)!r} (goto_max_m, max_alt_m, fence=off)")
    out = limits
    for key, value in kwargs.items():
        if key == "fence":
            if value.lower() != "off":
                raise ValueError("fence=off clears the geofence; a mission file's [geofence] sets one")
            out = dataclasses.replace(out, geofence=None)
        elif key in ("goto_max_m", "max_alt_m"):
            number = float(value)
            if not number > 0:  # also NaN
                raise ValueError(f"{key} must be > 0 m, got {value!r}")
            if key == "goto_max_m":
                out = dataclasses.replace(out, goto_max_m=number)
            else:
                out = dataclasses.replace(out, max_alt_m=number)
        else:
            raise ValueError(f"unknown limit {key!r} (goto_max_m, max_alt_m, fence=off)")
    return out


def check(
    limits: OperatorLimits, fleet: Fleet, name: str, target: int | None, values: Mapping[str, Any]
) -> str | None:
    """Why ``name`` (bound ``values``, Cobot ``target``) is beyond a local limit, or None. Read
    ``fleet`` under the session's lock."""
    if name == "goto" and target is not None:
        return _goto(limits, fleet, target, values["north_m"], values["east_m"], values["down_m"])
    if name == "orbit" and target is not None:
        return _orbit(limits, fleet, target, values)
    if name == "takeoff":
        return _altitude(limits, values["alt_m"], "take-off altitude")
    if name == "roll":
        how = str(values["how"]).lower()
        rate = values["value"] if how == "rate" else values["rate_rad_s"] if how == "distance" else math.nan
        return _roll_rate(fleet, rate)
    return None


def _altitude(limits: OperatorLimits, alt_m: float, what: str) -> str | None:
    if math.isnan(alt_m):
        return None
    if alt_m > limits.max_alt_m:
        return f"{what} {alt_m:g} m is above the {limits.max_alt_m:g} m limit"
    if limits.geofence is not None:
        return limits.geofence.outside(math.nan, math.nan, alt_m)
    return None


def _goto(
    limits: OperatorLimits, fleet: Fleet, sysid: int, north_m: float, east_m: float, down_m: float
) -> str | None:
    if not all(math.isfinite(v) for v in (north_m, east_m, down_m)):
        return None  # the command refuses it with its own reason
    t = fleet.cobots.get(sysid)
    if t is not None and not math.isnan(t.p_world_ned_m[0]):
        away = math.hypot(north_m - t.p_world_ned_m[0], east_m - t.p_world_ned_m[1])
        if away > limits.goto_max_m:
            return (
                f"the target is {away:.0f} m from Cobot {sysid}, beyond the {limits.goto_max_m:g} m "
                "goto limit"
            )
    reason = _altitude(limits, -down_m, "target altitude")
    if reason is None and limits.geofence is not None:
        reason = limits.geofence.outside(north_m, east_m, -down_m)
    return reason


ORBIT_FENCE_POINTS = 36  # the circle's points checked against the geofence (every 10 deg)
_ORBIT_POINT = ("north_m", "east_m", "down_m", "lat_deg", "lon_deg")


def _orbit(limits: OperatorLimits, fleet: Fleet, sysid: int, values: Mapping[str, Any]) -> str | None:
    """The orbit's circle within the goto distance, the altitude limit and the geofence. The
    centre: north_m/east_m, lat_deg/lon_deg, or (none) one radius south of the Cobot, where the
    vehicle puts it; values the command refuses itself (NaN radius, half a centre) pass here."""
    r = abs(values["radius_m"])
    t = fleet.cobots.get(sysid)
    here = t.p_world_ned_m if t is not None else (math.nan, math.nan, math.nan)
    if not math.isfinite(r) or r == 0.0 or any(math.isinf(values[k]) for k in _ORBIT_POINT):
        return None
    centre = (values["north_m"], values["east_m"])
    lat, lon = values["lat_deg"], values["lon_deg"]
    if not (math.isnan(lat) or (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0)):
        return None
    if math.isnan(centre[0]) and not math.isnan(lat) and fleet.origin is not None:
        centre = fleet.origin.to_ned(lat, lon, fleet.origin.alt_m)[:2]
    elif math.isnan(centre[0]):
        centre = (here[0] - max(r, 1.0), here[1])
    if not all(math.isfinite(c) for c in centre):
        return None
    if not math.isnan(here[0]):
        far = math.hypot(centre[0] - here[0], centre[1] - here[1]) + r
        if far > limits.goto_max_m:
            return (
                f"the orbit reaches {far:.0f} m from Cobot {sysid}, beyond the {limits.goto_max_m:g} m "
                "goto limit"
            )
    alt = -values["down_m"]
    reason = _altitude(limits, alt, "orbit altitude")
    if reason is None and limits.geofence is not None:
        for k in range(ORBIT_FENCE_POINTS):
            a = 2.0 * math.pi * k / ORBIT_FENCE_POINTS
            n, e = centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)
            why = limits.geofence.outside(n, e, alt)
            if why is not None:
                return f"the orbit leaves the geofence: {why}"
    return reason


def _roll_rate(fleet: Fleet, rate_rad_s: float) -> str | None:
    comp = fleet.companion
    limit = comp.max_roll_rate_rad_s if comp is not None else math.nan
    if math.isnan(limit) or math.isnan(rate_rad_s) or abs(rate_rad_s) <= limit:
        return None
    return f"{abs(rate_rad_s):.2f} rad/s is above the companion's {limit:.2f} rad/s roll limit"
