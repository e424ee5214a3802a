"""Energy analysis (paper, "Energy analysis"): steady range of the rolling pair and of a flying Cobot.

``model`` holds the steady-state power models (on ``physics/power.py``), ``optimum`` the
range-maximising speed, ``sweep`` the heat map and curves, ``plots`` the figures and the .rrd,
``cli`` the ``shapeshifter energy`` subcommand. For the vehicle face: ``range_remaining_m``.
"""

from __future__ import annotations

from .model import EnergyOptions, ModelError, build_model
from .optimum import Optimum, optimum
from .range_table import range_remaining_m

__all__ = ["EnergyOptions", "ModelError", "Optimum", "build_model", "optimum", "range_remaining_m"]
