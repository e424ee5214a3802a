"""The recording's text and health side: events into the ``events`` TextLog (coloured by level)
and link health samples (message rate, packets lost, heartbeat age, rejected frames)."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable

import rerun as rr

from gcs.fleet.events import Event, Level
from gcs.fleet.fleet import Fleet
from gcs.link.decode import DecodeCounters

from . import entities as ent
from .scene import at

# Readable on the viewer's light and dark themes alike: INFO and DEBUG take the theme's own text
# colour (none logged; DEBUG is filtered out of the Warnings view anyway), the rest are saturated
# and dark enough for a white background.
LEVEL_COLOURS: dict[Level, tuple[int, int, int] | None] = {
    Level.DEBUG: None,
    Level.INFO: None,
    Level.WARN: (200, 110, 0),
    Level.ERROR: (215, 40, 30),
    Level.CRITICAL: (190, 0, 150),
}


def log_events(
    rec: rr.RecordingStream, events: Iterable[Event], callbacks: list[Callable[[Event], None]]
) -> int:
    """Log each event at its own times into ``events/<level>``, then hand it to ``callbacks``;
    returns how many. One entity per level: rerun 0.41's text log view shows the level and colour
    of one row for every row of a chunk, so a chunk must never mix levels."""
    n = 0
    for ev in events:
        at(rec, ev.t_vehicle_s, ev.t_wall_s)
        who = f"[{ev.sysid}] " if ev.sysid else ""
        rec.log(
            ent.events(ev.level.value),
            rr.TextLog(
                f"{who}{ev.kind.value}: {ev.text}", level=ev.level.value, color=LEVEL_COLOURS[ev.level]
            ),
        )
        n += 1
        for cb in callbacks:
            cb(ev)
    return n


def log_health(rec: rr.RecordingStream, fleet: Fleet, counters: DecodeCounters | None, wall: float) -> None:
    """One sample of every system's link health at wall time ``wall``."""
    at(rec, fleet.t_vehicle_s, wall)
    for sysid, track in fleet.cobots.items():
        stats = fleet.links.get((sysid, 1))
        if stats is None:
            continue
        age = wall - track.last_heartbeat_wall_s if track.heartbeats else math.nan
        rec.log(ent.link(sysid, "rate_hz"), rr.Scalars(stats.rate_hz(wall)))
        rec.log(ent.link(sysid, "lost"), rr.Scalars(float(stats.lost)))
        rec.log(ent.link(sysid, "heartbeat_age_s"), rr.Scalars(age))
    comp = fleet.companion
    if comp is not None and not math.isnan(comp.last_heartbeat_wall_s):
        rec.log(ent.link(comp.sysid, "heartbeat_age_s"), rr.Scalars(wall - comp.last_heartbeat_wall_s))
    if counters is not None:
        rec.log(ent.LINK_REJECTED, rr.Scalars(float(counters.rejected)))
