"""QGroundControl ``.plan`` files: read, check, write, and turn into MAVLink mission items.

The format (QGC's ``PlanMasterController``, ``MissionController``, ``GeoFenceController``,
``RallyPointController``; version 1 of the file, 2 of each part)::

    {"fileType": "Plan", "version": 1, "groundStation": "QGroundControl",
     "mission": {"version": 2, "firmwareType": 12, "vehicleType": 2, "cruiseSpeed": 15,
                 "hoverSpeed": 5, "plannedHomePosition": [lat, lon, alt_amsl],
                 "items": [{"type": "SimpleItem", "command": 16, "frame": 3,
                            "autoContinue": true, "doJumpId": 1,
                            "params": [p1, p2, p3, p4, lat, lon, alt]},
                           {"type": "ComplexItem", "complexItemType": "survey",
                            "TransectStyleComplexItem": {"Items": [SimpleItem, ...], ...}, ...}]},
     "geoFence": {"version": 2, "polygons": [{"inclusion": true, "polygon": [[lat, lon], ...]}],
                  "circles": [{"inclusion": false, "circle": {"center": [lat, lon], "radius": r}}]},
     "rallyPoints": {"version": 2, "points": [[lat, lon, alt], ...]}}

``null`` in ``params`` is NaN (QGC writes NaN so: "unchanged", e.g. a waypoint's yaw). A DO_JUMP
names its target by ``doJumpId`` in the file and by sequence number on the vehicle; it is
rewritten both ways, as QGC does. A
ComplexItem is flown as the SimpleItems QGC generated and saved with it
(``TransectStyleComplexItem.Items``: survey and corridor scan); one without them (a structure scan,
a landing pattern) is refused with its name, since generating its items is QGC's geometry. Every
problem is a ``PlanError`` that names the file, the item (1-based, as QGC numbers them) and the
field. Fence polygons become NAV_FENCE_POLYGON_VERTEX_INCLUSION/EXCLUSION items (param1 = the
vertex count), circles NAV_FENCE_CIRCLE_INCLUSION/EXCLUSION (param1 = radius), rally points
NAV_RALLY_POINT (relative altitude), as QGC uploads them to PX4.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink

from .items import FENCE, GLOBAL_FRAMES, MISSION, RALLY, MissionItem, command_label

LatLon = tuple[float, float]
FILE_VERSION = 1
MISSION_VERSION = 2
FENCE_VERSION = 2
RALLY_VERSION = 2
_FENCE_POLYGON = {
    True: mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
    False: mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
}
_FENCE_CIRCLE = {
    True: mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
    False: mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION,
}


class PlanError(ValueError):
    """A plan that cannot be used; the message names the file, the item and the problem."""


@dataclass(frozen=True, slots=True)
class FencePolygon:
    vertices_deg: tuple[LatLon, ...]  # (lat, lon), at least 3, not closed (the last != the first)
    inclusion: bool


@dataclass(frozen=True, slots=True)
class FenceCircle:
    center_deg: LatLon
    radius_m: float
    inclusion: bool


@dataclass(frozen=True, slots=True)
class RallyPoint:
    lat_deg: float
    lon_deg: float
    alt_m: float  # above home (MAV_FRAME_GLOBAL_RELATIVE_ALT), as QGC plans them


@dataclass(frozen=True, slots=True)
class Plan:
    """A plan: the mission items, the geofence and the rally points."""

    mission: tuple[MissionItem, ...] = ()
    polygons: tuple[FencePolygon, ...] = ()
    circles: tuple[FenceCircle, ...] = ()
    rally: tuple[RallyPoint, ...] = ()
    home: tuple[float, float, float] | None = None  # planned home (lat, lon, alt AMSL)
    cruise_speed_m_s: float = math.nan
    hover_speed_m_s: float = math.nan
    source: str = "<plan>"

    def items(self, mission_type: int) -> tuple[MissionItem, ...]:
        """The MAVLink items of one part (MAV_MISSION_TYPE_MISSION, _FENCE or _RALLY)."""
        if mission_type == MISSION:
            return self.mission
        if mission_type == FENCE:
            return fence_items(self.polygons, self.circles)
        if mission_type == RALLY:
            return tuple(
                MissionItem(
                    mavlink.MAV_CMD_NAV_RALLY_POINT,
                    mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT,
                    x=r.lat_deg,
                    y=r.lon_deg,
                    z=r.alt_m,
                )
                for r in self.rally
            )
        raise ValueError(f"mission type {mission_type} is none of mission (0), fence (1), rally (2)")

    def summary(self) -> str:
        return (
            f"{len(self.mission)} mission items, {len(self.polygons)} fence polygons, "
            f"{len(self.circles)} fence circles, {len(self.rally)} rally points"
        )


def fence_items(
    polygons: tuple[FencePolygon, ...], circles: tuple[FenceCircle, ...]
) -> tuple[MissionItem, ...]:
    out: list[MissionItem] = []
    for poly in polygons:
        n = float(len(poly.vertices_deg))
        cmd = _FENCE_POLYGON[poly.inclusion]
        out += [MissionItem(cmd, mavlink.MAV_FRAME_GLOBAL, n, x=lat, y=lon) for lat, lon in poly.vertices_deg]
    for c in circles:
        cmd = _FENCE_CIRCLE[c.inclusion]
        out.append(
            MissionItem(cmd, mavlink.MAV_FRAME_GLOBAL, c.radius_m, x=c.center_deg[0], y=c.center_deg[1])
        )
    return tuple(out)


# -- reading --------------------------------------------------------------------------------------


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _number(v: Any, where: str, what: str, *, null_ok: bool = False) -> float:
    if v is None and null_ok:
        return math.nan
    if not _is_number(v):
        raise PlanError(f"{where}: {what} must be a number, got {v!r}")
    return float(v)


def _finite(v: Any, where: str, what: str) -> float:
    out = _number(v, where, what, null_ok=True)
    if not math.isfinite(out):
        raise PlanError(f"{where}: {what} must be finite, got {v!r}")
    return out


def _lat_lon(lat: Any, lon: Any, where: str) -> LatLon:
    la, lo = _finite(lat, where, "latitude"), _finite(lon, where, "longitude")
    if not -90.0 <= la <= 90.0:
        raise PlanError(f"{where}: latitude {la} is outside -90..90 deg")
    if not -180.0 <= lo <= 180.0:
        raise PlanError(f"{where}: longitude {lo} is outside -180..180 deg")
    return la, lo


def _table(v: Any, where: str) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise PlanError(f"{where}: must be a JSON object, got {type(v).__name__}")
    return v


def _array(v: Any, where: str) -> list[Any]:
    if not isinstance(v, list):
        raise PlanError(f"{where}: must be a JSON array, got {type(v).__name__}")
    return v


def _version(part: dict[str, Any], want: int, where: str) -> None:
    v = part.get("version")
    if v != want or isinstance(v, bool):
        raise PlanError(f"{where}: version {v!r} is not supported (QGroundControl writes {want})")


def _simple_item(raw: Any, where: str) -> MissionItem:
    item = _table(raw, where)
    command = item.get("command")
    if not isinstance(command, int) or isinstance(command, bool) or not 0 <= command <= 0xFFFF:
        raise PlanError(f"{where}: command must be a MAV_CMD number (0..65535), got {command!r}")
    where = f"{where} ({command_label(command)})"
    frame = item.get("frame", mavlink.MAV_FRAME_MISSION)
    if not isinstance(frame, int) or isinstance(frame, bool) or frame not in mavlink.enums["MAV_FRAME"]:
        raise PlanError(f"{where}: frame must be a MAV_FRAME number, got {frame!r}")
    params = _array(item.get("params"), f"{where}: params")
    if len(params) != 7:
        raise PlanError(
            f"{where}: params must hold 7 values (param1..4, lat/x, lon/y, alt/z), got {len(params)}"
        )
    p = [_number(v, where, f"param{i + 1}", null_ok=True) for i, v in enumerate(params)]
    for i in range(4):
        if math.isinf(p[i]):
            raise PlanError(f"{where}: param{i + 1} must be finite or null, got {params[i]!r}")
    if frame in GLOBAL_FRAMES:
        x, y = _lat_lon(params[4], params[5], where)
        z = _finite(params[6], where, "altitude (param7)")
    else:
        x, y, z = (0.0 if math.isnan(v) else v for v in p[4:])
        for name, v in (("param5", x), ("param6", y), ("param7", z)):
            if not math.isfinite(v):
                raise PlanError(f"{where}: {name} must be finite or null, got {v!r}")
    auto = item.get("autoContinue", True)
    if not isinstance(auto, bool):
        raise PlanError(f"{where}: autoContinue must be true or false, got {auto!r}")
    return MissionItem(command, frame, p[0], p[1], p[2], p[3], x, y, z, auto)


Entry = tuple[MissionItem, Any, str]  # an item, its doJumpId in the file, where it is


def _jump_id(raw: dict[str, Any]) -> Any:
    return raw.get("doJumpId")


def _complex_item(raw: dict[str, Any], where: str) -> list[Entry]:
    kind = raw.get("complexItemType", "?")
    where = f"{where} ({kind})"
    transect = raw.get("TransectStyleComplexItem")
    generated = transect.get("Items") if isinstance(transect, dict) else None
    if not isinstance(generated, list) or not generated:
        raise PlanError(
            f"{where}: ComplexItem {kind!r} is not supported without the items QGroundControl "
            "generated for it (TransectStyleComplexItem.Items: survey, corridor scan); "
            "convert it to waypoints in QGroundControl"
        )
    out: list[Entry] = []
    for j, sub in enumerate(generated):
        sub_where = f"{where}, generated item {j + 1}"
        if not isinstance(sub, dict) or sub.get("type", "SimpleItem") != "SimpleItem":
            raise PlanError(f"{sub_where}: must be a SimpleItem")
        out.append((_simple_item(sub, sub_where), _jump_id(sub), sub_where))
    return out


def _resolve_jumps(entries: list[Entry]) -> tuple[MissionItem, ...]:
    """QGC's DO_JUMP names its target by doJumpId; the vehicle's by sequence number (0-based, as
    QGC uploads to PX4): param1 rewritten, an unknown target refused."""
    seq_of: dict[Any, int] = {}
    for seq, (_, jump_id, _) in enumerate(entries):
        if jump_id is not None and not isinstance(jump_id, bool):
            seq_of.setdefault(jump_id, seq)
    out = []
    for item, _, where in entries:
        if item.command != mavlink.MAV_CMD_DO_JUMP:
            out.append(item)
            continue
        target = int(item.param1) if math.isfinite(item.param1) else None
        if target not in seq_of:
            raise PlanError(f"{where} (DO_JUMP): to doJumpId {item.param1:g}, which no item has")
        out.append(replace(item, param1=float(seq_of[target])))
    return tuple(out)


def _mission(
    raw: Any, where: str
) -> tuple[tuple[MissionItem, ...], tuple[float, float, float] | None, float, float]:
    part = _table(raw, where)
    _version(part, MISSION_VERSION, where)
    entries: list[Entry] = []
    for i, raw_item in enumerate(_array(part.get("items", []), f"{where}.items")):
        iw = f"item {i + 1}"
        it = _table(raw_item, iw)
        kind = it.get("type")
        if kind == "SimpleItem":
            entries.append((_simple_item(it, iw), _jump_id(it), iw))
        elif kind == "ComplexItem":
            entries += _complex_item(it, iw)
        else:
            raise PlanError(f"{iw}: type must be SimpleItem or ComplexItem, got {kind!r}")
    home = None
    if part.get("plannedHomePosition") is not None:
        h = _array(part["plannedHomePosition"], f"{where}.plannedHomePosition")
        if len(h) != 3:
            raise PlanError(f"{where}.plannedHomePosition: must be [lat, lon, alt], got {h!r}")
        lat, lon = _lat_lon(h[0], h[1], f"{where}.plannedHomePosition")
        home = (lat, lon, _finite(h[2], f"{where}.plannedHomePosition", "altitude"))
    speeds = []
    for key in ("cruiseSpeed", "hoverSpeed"):
        v = part.get(key)
        speeds.append(math.nan if v is None else _finite(v, where, key))
    return _resolve_jumps(entries), home, speeds[0], speeds[1]


def _inclusion(raw: dict[str, Any], where: str) -> bool:
    inc = raw.get("inclusion", True)
    if not isinstance(inc, bool):
        raise PlanError(f"{where}: inclusion must be true or false, got {inc!r}")
    return inc


def _fence(raw: Any, where: str) -> tuple[tuple[FencePolygon, ...], tuple[FenceCircle, ...]]:
    part = _table(raw, where)
    _version(part, FENCE_VERSION, where)
    polygons = []
    for i, raw_poly in enumerate(_array(part.get("polygons", []), f"{where}.polygons")):
        pw = f"fence polygon {i + 1}"
        p = _table(raw_poly, pw)
        verts = _array(p.get("polygon"), f"{pw}: polygon")
        pts = []
        for j, raw_vertex in enumerate(verts):
            vw = f"{pw}, vertex {j + 1}"
            v = _array(raw_vertex, vw)
            if len(v) < 2:
                raise PlanError(f"{vw}: must be [lat, lon], got {v!r}")
            pts.append(_lat_lon(v[0], v[1], vw))
        if len(pts) >= 2 and pts[0] == pts[-1]:
            pts.pop()
        if len(pts) < 3:
            raise PlanError(f"{pw}: needs at least 3 vertices, got {len(pts)}")
        polygons.append(FencePolygon(tuple(pts), _inclusion(p, pw)))
    circles = []
    for i, raw_circle in enumerate(_array(part.get("circles", []), f"{where}.circles")):
        cw = f"fence circle {i + 1}"
        c = _table(raw_circle, cw)
        circle = _table(c.get("circle"), f"{cw}: circle")
        center = _array(circle.get("center"), f"{cw}: center")
        if len(center) < 2:
            raise PlanError(f"{cw}: center must be [lat, lon], got {center!r}")
        radius = _finite(circle.get("radius"), cw, "radius")
        if radius <= 0.0:
            raise PlanError(f"{cw}: radius must be > 0 m, got {radius}")
        circles.append(FenceCircle(_lat_lon(center[0], center[1], cw), radius, _inclusion(c, cw)))
    return tuple(polygons), tuple(circles)


def _rally(raw: Any, where: str) -> tuple[RallyPoint, ...]:
    part = _table(raw, where)
    _version(part, RALLY_VERSION, where)
    out = []
    for i, raw_point in enumerate(_array(part.get("points", []), f"{where}.points")):
        rw = f"rally point {i + 1}"
        p = _array(raw_point, rw)
        if len(p) != 3:
            raise PlanError(f"{rw}: must be [lat, lon, alt], got {p!r}")
        lat, lon = _lat_lon(p[0], p[1], rw)
        out.append(RallyPoint(lat, lon, _finite(p[2], rw, "altitude")))
    return tuple(out)


def parse_plan(text: str, source: str = "<plan>") -> Plan:
    """A plan from the text of a ``.plan`` file; PlanError names what is wrong and where."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanError(
            f"{source}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
        ) from None
    try:
        top = _table(doc, "the file")
        if top.get("fileType") != "Plan":
            raise PlanError(f"fileType must be 'Plan', got {top.get('fileType')!r}")
        _version(top, FILE_VERSION, "the file")
        if "mission" not in top:
            raise PlanError("no 'mission' object")
        mission, home, cruise, hover = _mission(top["mission"], "mission")
        polygons: tuple[FencePolygon, ...] = ()
        circles: tuple[FenceCircle, ...] = ()
        if top.get("geoFence") is not None:
            polygons, circles = _fence(top["geoFence"], "geoFence")
        rally = _rally(top["rallyPoints"], "rallyPoints") if top.get("rallyPoints") is not None else ()
    except PlanError as exc:
        raise PlanError(f"{source}: {exc}") from None
    return Plan(mission, polygons, circles, rally, home, cruise, hover, source)


def load_plan(path: str | Path) -> Plan:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanError(f"{p}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise PlanError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    return parse_plan(text, str(p))


# -- from the vehicle's items, and writing -------------------------------------------------------


def plan_from_items(
    mission: tuple[MissionItem, ...],
    fence: tuple[MissionItem, ...] = (),
    rally: tuple[MissionItem, ...] = (),
    source: str = "<vehicle>",
) -> Plan:
    """The plan a vehicle holds (its three downloaded parts); PlanError on a fence that is not
    whole polygons and circles."""
    polygons: list[FencePolygon] = []
    circles: list[FenceCircle] = []
    i = 0
    while i < len(fence):
        it = fence[i]
        inclusion = it.command in (
            mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION,
            mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION,
        )
        if it.command in _FENCE_POLYGON.values():
            n = int(it.param1)
            verts = fence[i : i + n]
            if n < 3 or len(verts) < n or any(v.command != it.command for v in verts):
                raise PlanError(f"{source}: fence item {i + 1}: a polygon of {n} vertices is not whole")
            polygons.append(FencePolygon(tuple((v.x, v.y) for v in verts), inclusion))
            i += n
        elif it.command in _FENCE_CIRCLE.values():
            circles.append(FenceCircle((it.x, it.y), it.param1, inclusion))
            i += 1
        else:
            raise PlanError(f"{source}: fence item {i + 1}: {it.label} is not a fence item")
    points = tuple(RallyPoint(r.x, r.y, r.z) for r in rally)
    return Plan(mission, tuple(polygons), tuple(circles), points, source=source)


def _json_number(v: float) -> float | None:
    return None if math.isnan(v) else v


def plan_to_json(plan: Plan) -> dict[str, Any]:
    """The plan as QGroundControl writes it (SimpleItems; ``parse_plan`` reads it back equal)."""
    items = []
    for i, it in enumerate(plan.mission):
        p1 = it.param1 + 1.0 if it.command == mavlink.MAV_CMD_DO_JUMP else it.param1  # seq -> doJumpId
        params = (p1, it.param2, it.param3, it.param4, it.x, it.y, it.z)
        items.append(
            {
                "type": "SimpleItem",
                "command": it.command,
                "frame": it.frame,
                "autoContinue": it.autocontinue,
                "doJumpId": i + 1,
                "params": [_json_number(p) for p in params],
            }
        )
    mission: dict[str, Any] = {
        "version": MISSION_VERSION,
        "firmwareType": mavlink.MAV_AUTOPILOT_PX4,
        "vehicleType": mavlink.MAV_TYPE_QUADROTOR,
        "items": items,
    }
    if plan.home is not None:
        mission["plannedHomePosition"] = list(plan.home)
    for key, v in (("cruiseSpeed", plan.cruise_speed_m_s), ("hoverSpeed", plan.hover_speed_m_s)):
        if not math.isnan(v):
            mission[key] = v
    return {
        "fileType": "Plan",
        "version": FILE_VERSION,
        "groundStation": "Shapeshifter GCS",
        "mission": mission,
        "geoFence": {
            "version": FENCE_VERSION,
            "polygons": [
                {"version": 1, "inclusion": p.inclusion, "polygon": [list(v) for v in p.vertices_deg]}
                for p in plan.polygons
            ],
            "circles": [
                {
                    "version": 1,
                    "inclusion": c.inclusion,
                    "circle": {"center": list(c.center_deg), "radius": c.radius_m},
                }
                for c in plan.circles
            ],
        },
        "rallyPoints": {
            "version": RALLY_VERSION,
            "points": [[r.lat_deg, r.lon_deg, r.alt_m] for r in plan.rally],
        },
    }


def write_plan(plan: Plan, path: str | Path) -> None:
    Path(path).write_text(json.dumps(plan_to_json(plan), indent=4) + "\n", encoding="utf-8")


__all__ = [
    "FENCE",
    "MISSION",
    "RALLY",
    "FenceCircle",
    "FencePolygon",
    "MissionItem",
    "Plan",
    "PlanError",
    "RallyPoint",
    "fence_items",
    "load_plan",
    "parse_plan",
    "plan_from_items",
    "plan_to_json",
    "write_plan",
]
