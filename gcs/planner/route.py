"""Cut a straight leg over a terrain into segments the energy model can price.

The leg from ``from_ne`` to ``to_ne`` is sampled every ``sample_m`` (horizontal metres). A segment
ends where the along-track slope has drifted more than ``slope_tol_deg`` from the segment's first
sample, where C_rr changes by more than ``crr_tol``, or at ``max_segment_m``. A segment's slope is
that of its chord, atan(dh / horizontal length) (positive uphill in the direction of travel), its
distance the chord's length along the ground, and its C_rr the mean of its samples (constant within
``crr_tol``). The cross-track slope is not priced (the energy model is planar along the slope).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from sitl_models.api import CrrField, Terrain

SAMPLE_M = 5.0
MAX_SEGMENT_M = 100.0
SLOPE_TOL_DEG = 0.5
CRR_TOL = 0.005


class RouteError(ValueError):
    """A leg that cannot be cut (bad endpoints or cutting parameters)."""


@dataclass(frozen=True, slots=True)
class RouteSegment:
    start_ne: tuple[float, float]
    end_ne: tuple[float, float]
    distance_m: float  # along the ground
    slope_deg: float  # along the track, positive uphill
    crr: float


def _check_point(name: str, p: tuple[float, float]) -> None:
    if len(p) != 2 or not all(math.isfinite(x) for x in p):
        raise RouteError(f"{name} must be two finite numbers N,E (m), got {p}")


def split_route(
    terrain: Terrain,
    ground: CrrField,
    from_ne: tuple[float, float],
    to_ne: tuple[float, float],
    sample_m: float = SAMPLE_M,
    max_segment_m: float = MAX_SEGMENT_M,
    slope_tol_deg: float = SLOPE_TOL_DEG,
    crr_tol: float = CRR_TOL,
) -> list[RouteSegment]:
    _check_point("--from", from_ne)
    _check_point("--to", to_ne)
    dn, de = to_ne[0] - from_ne[0], to_ne[1] - from_ne[1]
    length = math.hypot(dn, de)
    if length < 1e-6:
        raise RouteError(f"--from and --to are the same point {from_ne}: nothing to plan")
    if not (0.0 < sample_m <= max_segment_m):
        raise RouteError(f"need 0 < sample_m ({sample_m}) <= max_segment_m ({max_segment_m})")
    n = max(1, math.ceil(length / sample_m))
    un, ue = dn / length, de / length
    pts = [(from_ne[0] + un * length * k / n, from_ne[1] + ue * length * k / n) for k in range(n + 1)]
    h = [terrain.height_m(p[0], p[1]) for p in pts]
    step = length / n

    def slope_of(i: int, j: int) -> float:  # chord slope between samples i < j, deg
        return math.degrees(math.atan2(h[j] - h[i], step * (j - i)))

    def crr_mid(i: int) -> float:  # the ground between samples i and i + 1
        mid = 0.5 * (pts[i][0] + pts[i + 1][0]), 0.5 * (pts[i][1] + pts[i + 1][1])
        return ground.crr_at(mid[0], mid[1])

    crrs = [crr_mid(i) for i in range(n)]
    segments: list[RouteSegment] = []
    start = 0
    for i in range(1, n + 1):
        last = i == n
        too_long = step * (i + 1 - start) > max_segment_m + 1e-9
        slope_drift = not last and abs(slope_of(i, i + 1) - slope_of(start, start + 1)) > slope_tol_deg
        crr_change = not last and abs(crrs[i] - crrs[start]) > crr_tol
        if last or too_long or slope_drift or crr_change:
            horiz = step * (i - start)
            seg_crrs = crrs[start:i]
            segments.append(
                RouteSegment(
                    start_ne=pts[start],
                    end_ne=pts[i],
                    distance_m=math.hypot(horiz, h[i] - h[start]),
                    slope_deg=slope_of(start, i),
                    crr=sum(seg_crrs) / len(seg_crrs),
                )
            )
            start = i
    return segments
