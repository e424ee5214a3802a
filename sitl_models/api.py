"""What other rooms may use of the simulator's models: the energy model and the terrain.

The GCS sets the analytic energy model beside the measured energy (``gcs/fleet/energy_estimate``,
the demo's report), plans with it (``gcs/planner``, with a C_rr map of ``ground``) and draws the
terrain the SITL simulates; it imports them from here and from nowhere else in ``sitl_models``
(an import contract in ``gcs/ruff.toml`` keeps it so), so the simulator's insides can move
without the GCS noticing. The companion uses none of it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .energy.model import (
    EnergyModel,
    ModelError,
    box_area_m2,
    build_model,
    fly_power_W,
    roll_power_W,
    static_resistance_N,
)
from .energy.optimum import maximise_range, optimal_fly, optimal_roll_from_resistance
from .ground import CrrField, CrrPatch, GroundError, load_crr_field, uniform_field
from .physics.power import rotor_electrical_power_W

if TYPE_CHECKING:
    from .terrain import Terrain


# sitl_models.terrain.TERRAIN_NAMES (a test keeps them equal)
TERRAIN_NAMES = ("flat", "slope", "sotra", "sotra-flank", "sotra-mixed", "sotra-crossing")


def terrain_by_name(name: str, slope_deg: float = 5.0) -> Terrain:
    """The SITL's terrain of that name (``sitl_models.terrain``); imported on first use, as it
    compiles its height functions with numba."""
    from .terrain import terrain_by_name as by_name

    return by_name(name, slope_deg)


__all__ = [
    "TERRAIN_NAMES",
    "CrrField",
    "CrrPatch",
    "EnergyModel",
    "GroundError",
    "ModelError",
    "Terrain",
    "box_area_m2",
    "build_model",
    "fly_power_W",
    "load_crr_field",
    "maximise_range",
    "optimal_fly",
    "optimal_roll_from_resistance",
    "roll_power_W",
    "rotor_electrical_power_W",
    "static_resistance_N",
    "terrain_by_name",
    "uniform_field",
]
