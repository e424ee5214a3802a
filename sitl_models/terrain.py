"""Terrain height maps for the SITL: flat, a constant slope, and a synthetic Sotra Patera.

Heights are metres above the datum (positive up); the world frame is NED with its origin at the
Home-base on the datum, so the surface is at z_down = -height_m(north, east) and every terrain
here has height 0 at the origin. ``normal_ned`` is the upward unit normal in NED (its z is < 0).

``SotraPatera`` is SYNTHETIC: a smooth raised-cosine dome 1.5 km high and 40 km across, with a
1.7 km deep raised-cosine pit on its eastern flank, loosely shaped after the Sotra Patera region
(Lopes et al. 2013: Doom Mons ~1.45 km high next to a ~1.7 km deep pit). It is not a DEM.
``SotraPatera.with_home_base_at(north, east)`` moves the Home-base onto the feature (the centres
shift, and the datum rises to the ground there, so the height at the origin stays 0);
``sotra-flank`` (``terrain_by_name``) is the demo's spot on the dome's gentle southern flank.

Each terrain packs itself into a small float array (``params``) that the compiled physics step
evaluates with ``terrain_eval``; the Python methods call the same function, so the physics and
every reader see one surface.

Ground: ``GroundedTerrain(base, CrrField)`` lays a rolling-resistance field (``ground.py``: a
background C_rr with circular patches) on any terrain. Its packed array is the base's ``NTP``
floats followed by ``[k, background_crr, (north, east, radius, crr) x k]``; ``ground_crr`` reads it
in the compiled rolling step (a terrain without a field gives the airframe's
``pair.rolling_resistance``). ``sotra-mixed`` is the demo's flank with firm plains (C_rr 0.01-0.03)
and soft patches (0.08-0.2) along the way north, where the flank steepens from 0.3 deg at the
Home-base to about 6.7 deg 10 km on. The operator never reads this field: the planner takes C_rr
from ``--crr`` or ``--crr-map`` only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from .ground import CrrField, CrrPatch
from .physics.jit import jit

KIND_FLAT = 0.0
KIND_SLOPE = 1.0
KIND_DOME = 2.0
NTP = 10


@jit
def _raised_cosine(
    north_m: float, east_m: float, cn: float, ce: float, radius_m: float, height_m: float
) -> tuple[float, float, float]:
    """height (1 + cos(pi r / R)) / 2 inside r < R, 0 outside; with its gradient (d/dN, d/dE)."""
    dn = north_m - cn
    de = east_m - ce
    r = math.sqrt(dn * dn + de * de)
    if r >= radius_m:
        return 0.0, 0.0, 0.0
    k = math.pi / radius_m
    h = 0.5 * height_m * (1.0 + math.cos(k * r))
    if r < 1e-9:
        return h, 0.0, 0.0
    dh_dr = -0.5 * height_m * k * math.sin(k * r)
    return h, dh_dr * dn / r, dh_dr * de / r


@jit
def terrain_eval(tp: NDArray[np.float64], north_m: float, east_m: float) -> tuple[float, float, float]:
    """(height_m, dh/dnorth, dh/deast) of the packed terrain ``tp`` at a point."""
    kind = tp[0]
    if kind == KIND_FLAT:
        return tp[1], 0.0, 0.0
    if kind == KIND_SLOPE:
        gn = tp[1]
        ge = tp[2]
        return gn * north_m + ge * east_m, gn, ge
    h1, n1, e1 = _raised_cosine(north_m, east_m, tp[1], tp[2], tp[3], tp[4])
    h2, n2, e2 = _raised_cosine(north_m, east_m, tp[5], tp[6], tp[7], -tp[8])
    return h1 + h2 - tp[9], n1 + n2, e1 + e2


@jit
def ground_crr(tp: NDArray[np.float64], north_m: float, east_m: float, default_crr: float) -> float:
    """C_rr of the packed terrain's ground field at a point (the last patch containing it wins);
    ``default_crr`` where the terrain carries no field."""
    if tp.shape[0] <= NTP:
        return default_crr
    k = int(tp[NTP])
    crr: float = tp[NTP + 1]
    for i in range(k):
        o = NTP + 2 + 4 * i
        dn = north_m - tp[o]
        de = east_m - tp[o + 1]
        if dn * dn + de * de < tp[o + 2] * tp[o + 2]:
            crr = tp[o + 3]
    return float(crr)


@jit
def normal_from_gradient(gn: float, ge: float) -> tuple[float, float, float]:
    """Upward unit normal in NED of the surface z_down = -h(N, E) with gradient (gn, ge)."""
    inv = 1.0 / math.sqrt(gn * gn + ge * ge + 1.0)
    return -gn * inv, -ge * inv, -inv


class Terrain(Protocol):
    """What the world needs from a terrain."""

    @property
    def params(self) -> NDArray[np.float64]: ...

    def height_m(self, north_m: float, east_m: float) -> float: ...

    def normal_ned(self, north_m: float, east_m: float) -> tuple[float, float, float]: ...


class _Packed:
    """Shared methods: evaluate the packed array with the compiled function."""

    @property
    def params(self) -> NDArray[np.float64]:
        raise NotImplementedError

    def height_m(self, north_m: float, east_m: float) -> float:
        """Height above the datum, m (positive up)."""
        return float(terrain_eval(self.params, float(north_m), float(east_m))[0])

    def normal_ned(self, north_m: float, east_m: float) -> tuple[float, float, float]:
        """Upward unit surface normal in NED."""
        _, gn, ge = terrain_eval(self.params, float(north_m), float(east_m))
        nx, ny, nz = normal_from_gradient(gn, ge)
        return float(nx), float(ny), float(nz)

    def slope_deg(self, north_m: float, east_m: float) -> float:
        _, gn, ge = terrain_eval(self.params, float(north_m), float(east_m))
        return math.degrees(math.atan(math.hypot(gn, ge)))


@dataclass(frozen=True, slots=True)
class FlatTerrain(_Packed):
    """A horizontal plane at ``level_m`` (default the datum)."""

    level_m: float = 0.0

    @property
    def params(self) -> NDArray[np.float64]:
        tp = np.zeros(NTP)
        tp[0], tp[1] = KIND_FLAT, self.level_m
        return tp


@dataclass(frozen=True, slots=True)
class SlopeTerrain(_Packed):
    """A plane through the origin rising at ``angle_deg`` towards azimuth ``uphill_azimuth_deg``
    (0 = north, 90 = east)."""

    angle_deg: float
    uphill_azimuth_deg: float = 0.0

    def __post_init__(self) -> None:
        if not -80.0 < self.angle_deg < 80.0 or not math.isfinite(self.angle_deg):
            raise ValueError(f"slope {self.angle_deg} deg: must be within (-80, 80) deg")

    @property
    def params(self) -> NDArray[np.float64]:
        g = math.tan(math.radians(self.angle_deg))
        az = math.radians(self.uphill_azimuth_deg)
        tp = np.zeros(NTP)
        tp[0], tp[1], tp[2] = KIND_SLOPE, g * math.cos(az), g * math.sin(az)
        return tp


@dataclass(frozen=True, slots=True)
class SotraPatera(_Packed):
    """SYNTHETIC cryovolcano (see module doc). Distances in m from the Home-base origin."""

    dome_north_m: float = 22_000.0
    dome_east_m: float = 0.0
    dome_radius_m: float = 20_000.0  # 40 km across
    dome_height_m: float = 1_500.0
    pit_north_m: float = 22_000.0
    pit_east_m: float = 10_000.0
    pit_radius_m: float = 5_000.0
    pit_depth_m: float = 1_700.0
    datum_m: float = 0.0  # subtracted from every height: the ground height at the Home-base

    def with_home_base_at(self, north_m: float, east_m: float) -> SotraPatera:
        """The same feature seen from a Home-base at (north_m, east_m) of this frame: the centres
        shift by minus that point and the datum rises to the ground there (height 0 at the origin)."""
        if not (math.isfinite(north_m) and math.isfinite(east_m)):
            raise ValueError(f"Home-base position must be finite, got ({north_m}, {east_m})")
        return replace(
            self,
            dome_north_m=self.dome_north_m - north_m,
            dome_east_m=self.dome_east_m - east_m,
            pit_north_m=self.pit_north_m - north_m,
            pit_east_m=self.pit_east_m - east_m,
            datum_m=self.datum_m + self.height_m(north_m, east_m),
        )

    @property
    def params(self) -> NDArray[np.float64]:
        return np.array(
            [
                KIND_DOME,
                self.dome_north_m,
                self.dome_east_m,
                self.dome_radius_m,
                self.dome_height_m,
                self.pit_north_m,
                self.pit_east_m,
                self.pit_radius_m,
                self.pit_depth_m,
                self.datum_m,
            ]
        )


@dataclass(frozen=True, slots=True)
class GroundedTerrain(_Packed):
    """A terrain with a rolling-resistance field laid on it (module doc)."""

    base: FlatTerrain | SlopeTerrain | SotraPatera
    ground: CrrField

    @property
    def params(self) -> NDArray[np.float64]:
        field = [float(len(self.ground.patches)), self.ground.background_crr]
        for p in self.ground.patches:
            field += [p.north_m, p.east_m, p.radius_m, p.crr]
        return np.concatenate([self.base.params, np.array(field)])

    def crr_at(self, north_m: float, east_m: float) -> float:
        return float(ground_crr(self.params, float(north_m), float(east_m), math.nan))


# The demo's Home-base on the synthetic dome's southern flank, 280 m inside its foot: the ground
# rises 0.30 deg to the north there and 0.40 deg 100 m further on (a gentle slope to roll up toward
# the summit), below the rolling resistance C_rr = 0.01 (0.57 deg), so the docked pair rests when
# its rotors stop (docs/physics.md, static rolling resistance).
SOTRA_FLANK_NORTH_M = 2_280.0

# The mixed flank's ground (TRUE field, for the SITL only): firm plains at 0.02 with a firmer
# 0.01 stretch and a 0.03 one, soft patches of 0.08, 0.2 (a 400 m dune field) and 0.12 north.
SOTRA_MIXED_GROUND = CrrField(
    0.02,
    (
        CrrPatch(250.0, 0.0, 150.0, 0.01),
        CrrPatch(700.0, 10.0, 40.0, 0.08),
        CrrPatch(1_500.0, -20.0, 200.0, 0.2),
        CrrPatch(2_400.0, 30.0, 80.0, 0.12),
        CrrPatch(3_200.0, 0.0, 300.0, 0.03),
        CrrPatch(4_200.0, -40.0, 250.0, 0.15),
    ),
)

# The planned demo's crossing (TRUE field, for the SITL only): the same flank, firm at 0.02, with one
# soft patch of 0.25 (10-40 m north of the Home-base) that a short route meets within minutes.
SOTRA_CROSSING_GROUND = CrrField(0.02, (CrrPatch(25.0, 0.0, 15.0, 0.25),))

TERRAIN_NAMES = ("flat", "slope", "sotra", "sotra-flank", "sotra-mixed", "sotra-crossing")


def terrain_by_name(name: str, slope_deg: float = 5.0) -> Terrain:
    """``flat``, ``slope`` (``slope_deg`` uphill to the north), ``sotra`` (synthetic) or
    ``sotra-flank`` (the same with the Home-base on its gentle southern flank) or ``sotra-mixed``
    (that flank with its C_rr field) or ``sotra-crossing`` (the flank with one soft patch near the
    Home-base, for the planned demo mission)."""
    if name == "flat":
        return FlatTerrain()
    if name == "slope":
        return SlopeTerrain(slope_deg)
    if name == "sotra":
        return SotraPatera()
    if name == "sotra-flank":
        return SotraPatera().with_home_base_at(SOTRA_FLANK_NORTH_M, 0.0)
    if name == "sotra-mixed":
        return GroundedTerrain(SotraPatera().with_home_base_at(SOTRA_FLANK_NORTH_M, 0.0), SOTRA_MIXED_GROUND)
    if name == "sotra-crossing":
        flank = SotraPatera().with_home_base_at(SOTRA_FLANK_NORTH_M, 0.0)
        return GroundedTerrain(flank, SOTRA_CROSSING_GROUND)
    raise ValueError(f"unknown terrain {name!r}; choose {', '.join(TERRAIN_NAMES)}")
