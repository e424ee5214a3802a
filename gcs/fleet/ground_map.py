"""The ground learnt along the track: the companion's C_rr estimates, kept in order (pure).

Each SHAPESHIFTER_GROUND_ESTIMATE is one :class:`GroundPoint`: the window's mean position (the
leading Cobot's local NED, moved into the GCS's world frame by that Cobot's offset), C_rr and its
sigma, the slope along the travel, the distance of steady rolling it spans. ``crr_map`` writes the
points as the planner's ground map (``shapeshifter plan --crr-map FILE``, ``sitl_models/ground.py``):
each estimate a disc of half its window's length (at least ``min_radius_m``), listed in time
order so that the newest wins where they overlap, on a background that is the median of the
estimates (or the one given).
"""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True, slots=True)
class GroundPoint:
    t_vehicle_s: float
    north_m: float  # GCS world frame
    east_m: float
    crr: float
    crr_sigma: float
    slope_rad: float
    distance_m: float
    samples: int


class GroundMap:
    """The estimates heard, oldest first; ``refused`` counts those that were not finite."""

    def __init__(self, max_points: int = 100_000) -> None:
        self.points: list[GroundPoint] = []
        self.max_points = max_points
        self.refused = 0

    def add(self, msg: Any, offset_ned_m: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> GroundPoint | None:
        """One SHAPESHIFTER_GROUND_ESTIMATE; None (counted) if a value is not finite."""
        values = (msg.north, msg.east, msg.crr, msg.crr_sigma, msg.slope, msg.distance)
        if not all(math.isfinite(v) for v in values) or msg.crr < 0.0:
            self.refused += 1
            return None
        t_s = msg.time_usec * 1e-6 if msg.time_usec < 1e15 else math.nan
        p = GroundPoint(
            t_s,
            msg.north + offset_ned_m[0],
            msg.east + offset_ned_m[1],
            msg.crr,
            msg.crr_sigma,
            msg.slope,
            msg.distance,
            int(msg.samples),
        )
        self.points.append(p)
        if len(self.points) > self.max_points:
            del self.points[: len(self.points) - self.max_points]
        return p

    @property
    def latest(self) -> GroundPoint | None:
        return self.points[-1] if self.points else None

    def crr_map(self, background_crr: float | None = None, min_radius_m: float = 1.0) -> dict[str, Any]:
        """The planner's ground-map JSON object (module doc)."""
        if background_crr is None:
            background_crr = statistics.median(p.crr for p in self.points) if self.points else 0.02
        return {
            "background_crr": min(max(background_crr, 0.0), 1.0),
            "patches": [
                {
                    "north_m": p.north_m,
                    "east_m": p.east_m,
                    "radius_m": max(0.5 * p.distance_m, min_radius_m),
                    "crr": min(max(p.crr, 0.0), 1.0),
                    "crr_sigma": p.crr_sigma,
                }
                for p in self.points
            ],
        }

    def write(self, path: Path, background_crr: float | None = None) -> None:
        path.write_text(json.dumps(self.crr_map(background_crr), indent=1) + "\n", encoding="utf-8")
