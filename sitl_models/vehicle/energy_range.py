"""Range left for SHAPESHIFTER_ENERGY_STATUS, from the energy analysis' own model
(``sitl_models.energy.range_table``: range per joule at the optimal steady speed).

* flying: this Cobot's remaining battery energy, on the terrain slope along its heading;
* rolling: the energy that feeds the pair's rotors -- this Cobot's plus its docked partner's,
  or twice its own when it is not docked (the partner is assumed alike) -- on the same slope.

The slope comes from the terrain height 1 m ahead of and behind the Cobot along its heading
(uphill positive). The table is built once per configuration (about 0.6 s, at start-up).
"""

from __future__ import annotations

import math

from companion.airframe.params import Airframe
from sitl_models.energy.range_table import range_remaining_m
from sitl_models.vehicle.fc.quat import yaw_of
from sitl_models.world_api import CobotState, WorldLike


def warm_up(cfg: Airframe) -> None:
    """Build the range table now (not in the middle of a run)."""
    range_remaining_m(cfg, 1.0, "fly")


def slope_along_heading_deg(world: WorldLike, st: CobotState) -> float:
    yaw = yaw_of(st.q_ned_frd)
    n, e = st.p_ned_m[0], st.p_ned_m[1]
    dn, de = math.cos(yaw), math.sin(yaw)
    ahead = world.terrain_height_m(n + dn, e + de)
    behind = world.terrain_height_m(n - dn, e - de)
    return math.degrees(math.atan2(ahead - behind, 2.0))


def ranges_m(
    cfg: Airframe, world: WorldLike, st: CobotState, partner: CobotState | None
) -> tuple[float, float]:
    """(range rolling, range flying) in metres; NaN where unknown."""
    own = st.battery.energy_remaining_J
    slope = slope_along_heading_deg(world, st)
    pair = own + (partner.battery.energy_remaining_J if partner is not None else own)
    return _range_m(cfg, pair, "roll", slope), _range_m(cfg, own, "fly", slope)


_PER_JOULE: dict[tuple[Airframe, str], tuple[float, float]] = {}  # (cfg, mode) -> (slope, m/J)


def _range_m(cfg: Airframe, energy_J: float, mode: str, slope_deg: float) -> float:
    """``range_remaining_m(cfg, energy_J, mode, slope_deg)``, the metres per joule of the last
    slope kept (a Cobot's slope changes slowly; on flat ground never): the same numbers."""
    if not (math.isfinite(energy_J) and math.isfinite(slope_deg)) or energy_J <= 0.0:
        return range_remaining_m(cfg, energy_J, mode, slope_deg)
    last = _PER_JOULE.get((cfg, mode))
    if last is None or last[0] != slope_deg:
        last = _PER_JOULE[(cfg, mode)] = (slope_deg, range_remaining_m(cfg, 1.0, mode, slope_deg))
    return energy_J * last[1]
