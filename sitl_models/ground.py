"""Ground properties over a terrain: the rolling-resistance coefficient C_rr as a field.

A ``CrrField`` is a background C_rr (firm plain) with circular patches of other ground (sand,
dune, loose regolith) laid on it; where patches overlap, the one listed last wins. It is pure data
with one query, ``crr_at(north_m, east_m)``. The planner (``shapeshifter plan --crr-map FILE``)
reads one from a JSON file:

    {"background_crr": 0.02,
     "patches": [{"north_m": 300, "east_m": 0, "radius_m": 60, "crr": 0.15}]}

Positions are metres in the Home-base's NED frame (as the terrains of ``terrain.py``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path


class GroundError(ValueError):
    """A C_rr field or file that cannot be used; the message says which value or file."""


def _check_crr(crr: float, where: str) -> float:
    if not (isinstance(crr, int | float) and math.isfinite(crr) and 0.0 <= crr <= 1.0):
        raise GroundError(f"{where}: C_rr must be a number within [0, 1], got {crr!r}")
    return float(crr)


@dataclass(frozen=True, slots=True)
class CrrPatch:
    """A disc of ground with its own C_rr."""

    north_m: float
    east_m: float
    radius_m: float
    crr: float

    def __post_init__(self) -> None:
        if (
            not all(math.isfinite(x) for x in (self.north_m, self.east_m, self.radius_m))
            or self.radius_m <= 0
        ):
            raise GroundError(
                f"patch at ({self.north_m}, {self.east_m}): need finite position and radius_m > 0"
            )
        _check_crr(self.crr, f"patch at ({self.north_m}, {self.east_m})")

    def contains(self, north_m: float, east_m: float) -> bool:
        return math.hypot(north_m - self.north_m, east_m - self.east_m) < self.radius_m


@dataclass(frozen=True, slots=True)
class CrrField:
    """Background C_rr with patches (the last listed patch that contains a point wins)."""

    background_crr: float
    patches: tuple[CrrPatch, ...] = ()

    def __post_init__(self) -> None:
        _check_crr(self.background_crr, "background_crr")

    def crr_at(self, north_m: float, east_m: float) -> float:
        for patch in reversed(self.patches):
            if patch.contains(north_m, east_m):
                return patch.crr
        return self.background_crr

    def to_json(self) -> str:
        return json.dumps(
            {
                "background_crr": self.background_crr,
                "patches": [
                    {"north_m": p.north_m, "east_m": p.east_m, "radius_m": p.radius_m, "crr": p.crr}
                    for p in self.patches
                ],
            },
            indent=2,
        )


def uniform_field(crr: float) -> CrrField:
    return CrrField(_check_crr(crr, "--crr"))


def load_crr_field(path: str | Path) -> CrrField:
    """Read a C_rr map (module doc); ``GroundError`` names the file and what is wrong in it."""
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise GroundError(f"C_rr map {p}: cannot read: {exc.strerror or exc}") from exc
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise GroundError(f"C_rr map {p}: not JSON: {exc}") from exc
    if not isinstance(data, dict) or "background_crr" not in data:
        raise GroundError(f"C_rr map {p}: expected an object with 'background_crr' and 'patches'")
    try:
        patches = tuple(
            CrrPatch(float(q["north_m"]), float(q["east_m"]), float(q["radius_m"]), q["crr"])
            for q in data.get("patches", [])
        )
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, GroundError):
            raise GroundError(f"C_rr map {p}: {exc}") from exc
        raise GroundError(f"C_rr map {p}: each patch needs north_m, east_m, radius_m, crr ({exc})") from exc
    try:
        return CrrField(data["background_crr"], patches)
    except GroundError as exc:
        raise GroundError(f"C_rr map {p}: {exc}") from exc
