"""The vehicles of one world ticked together: one compiled call senses them all, one ticks them all.

``Fleet`` gives every vehicle a row of shared arrays (``Vehicle.attach``); per tick ``control``
runs ``fc.jit_tick.vehicle_tick`` over all rows and lets each vehicle do what was left to Python
(a commander event, operator messages), and ``sample`` reads every Cobot's sensors
(``World.sense``). A vehicle ticked on its own (``Vehicle.control``) does the same on its one row.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sitl_models.vehicle.fc.jit_tick import vehicle_tick
from sitl_models.vehicle.fc.rows import new_rows
from sitl_models.world_api import WorldLike

from .vehicle import Vehicle


class Fleet:
    def __init__(self, world: WorldLike, vehicles: Sequence[Vehicle]) -> None:
        if len({v.index for v in vehicles}) != len(vehicles):
            raise ValueError("two vehicles fly the same Cobot")
        if any(v.world is not world for v in vehicles):
            raise ValueError("every vehicle of a fleet flies in its world")
        self.world = world
        self.vehicles = list(vehicles)
        self.V, self.K = new_rows(len(self.vehicles))
        for j, v in enumerate(self.vehicles):
            v.attach(self.V, self.K, j)
        self.indices = np.array([v.index for v in self.vehicles], dtype=np.int64)

    def control(self, dt_s: float) -> None:
        """Every vehicle's ``control`` in one compiled call (and Python where a tick needs it)."""
        for v in self.vehicles:
            v.refresh_gains()
        bad = vehicle_tick(self.V, self.K, self.world.S, dt_s)
        for v in self.vehicles:
            v.after_tick(dt_s, 0)
        self.world.nan_commands += bad

    def sample(self) -> None:
        """Every vehicle's ``sample``: the same noise draws, in one compiled call."""
        self.world.sense(self.V, self.indices)
