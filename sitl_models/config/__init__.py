"""Typed parameters: the Cobot, the docked pair, and the worlds (Titan, Earth)."""

from __future__ import annotations

from .loader import ConfigError, dump_effective, load_config
from .params import Battery, Cobot, Efficiency, Pair, Pem, SimConfig, World

__all__ = [
    "Battery",
    "Cobot",
    "ConfigError",
    "Efficiency",
    "Pair",
    "Pem",
    "SimConfig",
    "World",
    "dump_effective",
    "load_config",
]
