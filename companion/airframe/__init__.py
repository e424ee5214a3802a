"""The airframe the companion flies and the SITL simulates: the Cobot, the docked pair, the world.

The values live in the TOML files beside this module (``cobot.toml``: the Cobot and the pair;
``titan.toml``, ``earth.toml``: the worlds), shipped as package data and read with ``tomllib``;
``--set KEY=VALUE`` overrides any of them. This is the one copy: the companion's controllers, the
SITL's physics and vehicles and the GCS's view all load it through :func:`load_airframe`.
Derivations: docs/parameters.md.
"""

from __future__ import annotations

from .loader import WORLDS, ConfigError, dump_effective, load_airframe
from .params import Airframe, Battery, Cobot, Efficiency, Pair, Pem, World

__all__ = [
    "WORLDS",
    "Airframe",
    "Battery",
    "Cobot",
    "ConfigError",
    "Efficiency",
    "Pair",
    "Pem",
    "World",
    "dump_effective",
    "load_airframe",
]
