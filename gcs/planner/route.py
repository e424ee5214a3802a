"""Cut a straight leg over a terrain into segments the energy model can price.

The leg from ``from_ne`` to ``to_ne`` is sampled every ``sample_m`` (horizontal metres). Where the
ground's C_rr differs by more than ``crr_tol`` between a sample step's ends and its middle, the
change is found by bisection to ``EDGE_M`` and becomes a sample point of its own, so a segment
ends at the edge of a patch and not up to a sample step past it (a roll planned to the sample
would run onto the patch: on the crossing's C_rr 0.25 that last 0.6 m cost 12 J of a 37 J roll).
A segment ends where the along-track slope has drifted more than ``slope_tol_deg`` from the
segment's first step, where C_rr changes by more than ``crr_tol``, or at ``max_segment_m``. A
segment's slope is that of its chord, atan(dh / horizontal length) (positive uphill in the
direction of travel), its distance the chord's length along the ground, and its C_rr the
length-weighted mean of its steps (constant within ``crr_tol``). The cross-track slope is not
priced (the energy model is planar along the slope).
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
EDGE_M = 0.05  # a ground edge is located to this (horizontal) along the track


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
    step = length / n

    def at(x: float) -> tuple[float, float]:  # the point x metres along the leg (horizontal)
        return (from_ne[0] + un * x, from_ne[1] + ue * x)

    def crr(x: float) -> float:
        p = at(x)
        return ground.crr_at(p[0], p[1])

    def edges(a: float, b: float, ca: float, cb: float, depth: int = 0) -> list[float]:
        """Ground edges within (a, b), ca and cb the C_rr just inside its ends: bisection."""
        mid = 0.5 * (a + b)
        cm = crr(mid)
        if abs(ca - cm) <= crr_tol and abs(cm - cb) <= crr_tol:
            return []
        if b - a <= EDGE_M or depth > 40:
            return [mid]
        return edges(a, mid, ca, cm, depth + 1) + edges(mid, b, cm, cb, depth + 1)

    xs = [0.0]
    for k in range(n):
        a, b = step * k, step * (k + 1) if k + 1 < n else length
        inside = min(1e-6, 0.25 * (b - a))
        xs += edges(a, b, crr(a + inside), crr(b - inside))
        xs.append(b)
    pts = [at(x) for x in xs]
    h = [terrain.height_m(p[0], p[1]) for p in pts]

    def slope_of(i: int, j: int) -> float:  # chord slope between samples i < j, deg
        return math.degrees(math.atan2(h[j] - h[i], xs[j] - xs[i]))

    crrs = [crr(0.5 * (xs[i] + xs[i + 1])) for i in range(len(xs) - 1)]
    segments: list[RouteSegment] = []
    start = 0
    last_i = len(xs) - 1
    for i in range(1, last_i + 1):
        last = i == last_i
        too_long = not last and xs[i + 1] - xs[start] > max_segment_m + 1e-9
        slope_drift = not last and abs(slope_of(i, i + 1) - slope_of(start, start + 1)) > slope_tol_deg
        crr_change = not last and abs(crrs[i] - crrs[start]) > crr_tol
        if last or too_long or slope_drift or crr_change:
            horiz = xs[i] - xs[start]
            weighted = sum(crrs[k] * (xs[k + 1] - xs[k]) for k in range(start, i))
            segments.append(
                RouteSegment(
                    start_ne=pts[start],
                    end_ne=pts[i],
                    distance_m=math.hypot(horiz, h[i] - h[start]),
                    slope_deg=slope_of(start, i),
                    crr=weighted / horiz,
                )
            )
            start = i
    return segments
