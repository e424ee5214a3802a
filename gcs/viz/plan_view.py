"""Each Cobot's plan in the 3D scene, and its progress.

Entities (world NED, metres, through the world origin): ``world/plan/N`` the mission's path (a
line strip through the items that have a position) and ``world/plan/N/items`` its items as points
labelled ``seq COMMAND``; ``world/plan/N/fence`` the fence polygons and circles (inclusion green,
exclusion red); ``world/plan/N/rally`` the rally points; ``world/plan/N/current`` the item being
flown (MISSION_CURRENT). The items reached are events (``gcs/fleet/mission_track.py``). Drawn
when the fleet's picture of the plan changes (an upload or a download acknowledged), so a replay
draws the same.
"""

from __future__ import annotations

import math

import rerun as rr

from gcs.fleet.mission_track import MissionProgress
from gcs.fleet.tracks import CobotTrack, GeoOrigin
from gcs.plan.items import FENCE, MISSION, RALLY, MissionItem
from mavlink_dialect.generated import shapeshifter as mavlink

from . import entities as ent

Vec3 = tuple[float, float, float]
_RELATIVE = frozenset({mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT})
_INCLUSION = frozenset(
    {mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION}
)
_CIRCLES = frozenset({mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION})


def home_amsl_m(track: CobotTrack | None, origin: GeoOrigin) -> float:
    """The Cobot's home altitude AMSL (what relative altitudes are above): from its
    GLOBAL_POSITION_INT, else the world origin's."""
    if track is not None and math.isfinite(track.global_alt_m - track.relative_alt_m):
        return track.global_alt_m - track.relative_alt_m
    return origin.alt_m


def item_ned(item: MissionItem, origin: GeoOrigin, home_amsl: float) -> Vec3 | None:
    """World NED of an item with a position; None for one without (a command, an RTL)."""
    if not item.has_position:
        return None
    alt = item.z + (home_amsl if item.frame in _RELATIVE else 0.0)
    if item.frame not in _RELATIVE and item.frame not in (
        mavlink.MAV_FRAME_GLOBAL,
        mavlink.MAV_FRAME_GLOBAL_INT,
    ):
        alt = home_amsl + item.z  # terrain frames: drawn above home
    return origin.to_ned(item.x, item.y, alt)


def _circle(center: Vec3, radius_m: float, n: int = 48) -> list[Vec3]:
    return [
        (center[0] + radius_m * math.cos(a), center[1] + radius_m * math.sin(a), center[2])
        for a in (2.0 * math.pi * k / n for k in range(n + 1))
    ]


def log_plan(
    rec: rr.RecordingStream,
    sysid: int,
    progress: MissionProgress,
    origin: GeoOrigin,
    track: CobotTrack | None,
) -> None:
    home = home_amsl_m(track, origin)
    base = ent.plan(sysid)
    mission = progress.plans.get(MISSION, ())
    placed = [(seq, it, item_ned(it, origin, home)) for seq, it in enumerate(mission)]
    points = [(seq, it, p) for seq, it, p in placed if p is not None]
    rec.log(base, rr.LineStrips3D([[p for _, _, p in points]], colors=[(255, 255, 255)], radii=0.03))
    rec.log(
        f"{base}/items",
        rr.Points3D(
            [p for _, _, p in points],
            radii=0.12,
            colors=[(250, 250, 120)],
            labels=[f"{seq} {it.label}" for seq, it, _ in points],
        ),
    )
    strips: list[list[Vec3]] = []
    colours: list[tuple[int, int, int]] = []
    fence = progress.plans.get(FENCE, ())
    i = 0
    while i < len(fence):
        it = fence[i]
        colour = (60, 220, 90) if it.command in _INCLUSION else (230, 60, 60)
        centre = origin.to_ned(it.x, it.y, home)
        if it.command in _CIRCLES:
            strips.append(_circle(centre, it.param1))
            i += 1
        else:
            n = max(1, int(it.param1))
            verts = [origin.to_ned(v.x, v.y, home) for v in fence[i : i + n]]
            strips.append([*verts, verts[0]])
            i += n
        colours.append(colour)
    rec.log(f"{base}/fence", rr.LineStrips3D(strips, colors=colours, radii=0.04))
    rally = [item_ned(it, origin, home) for it in progress.plans.get(RALLY, ())]
    rally_points = [p for p in rally if p is not None]
    rec.log(
        f"{base}/rally",
        rr.Points3D(rally_points, radii=0.15, colors=[(80, 160, 255)], labels=["rally"] * len(rally_points)),
    )


def log_current(
    rec: rr.RecordingStream,
    sysid: int,
    progress: MissionProgress,
    origin: GeoOrigin,
    track: CobotTrack | None,
) -> None:
    """The item being flown, as a larger point (none when it has no position)."""
    mission = progress.plans.get(MISSION, ())
    seq = progress.current_seq
    p = item_ned(mission[seq], origin, home_amsl_m(track, origin)) if 0 <= seq < len(mission) else None
    rec.log(
        f"{ent.plan(sysid)}/current",
        rr.Points3D(
            [p] if p is not None else [],
            radii=0.25,
            colors=[(255, 140, 0)],
            labels=[f"current: {seq}"] if p else [],
        ),
    )
