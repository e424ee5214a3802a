"""The vehicles of one world ticked together: one compiled call senses them all, one ticks them all.

``Fleet`` gives every vehicle a row of shared arrays (``Vehicle.attach``); per tick ``control``
runs ``fc.jit_tick.vehicle_tick`` over all rows and lets each vehicle do what was left to Python
(a commander event, operator messages), ``sample`` reads every Cobot's sensors
(``World.sense``) and ``publish`` packs the high-rate telemetry of every link in one call
(``jit_telemetry.pack_hot``), queued with the rest until ``flush``. A vehicle ticked on its own
(``Vehicle.control``, ``publish``) does the same on its own rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sitl_models.vehicle.fc.jit_tick import vehicle_tick
from sitl_models.vehicle.fc.rows import new_rows
from sitl_models.vehicle.mavlink.jit_telemetry import Telemetry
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
        self.links = [lk for v in self.vehicles for lk in v.links]
        self.tel = Telemetry(len(self.links))
        self._lj = np.array([j for j, v in enumerate(self.vehicles) for _ in v.links], dtype=np.int64)
        start = 0
        for v in self.vehicles:
            v.attach_links(self.tel.rows(start, start + len(v.links)))
            start += len(v.links)

    def control(self, dt_s: float) -> None:
        """Every vehicle's ``control`` in one compiled call (and Python where a tick needs it)."""
        for v in self.vehicles:
            v.refresh_gains()
        bad = vehicle_tick(self.V, self.K, self.world.S, dt_s)
        for v in self.vehicles:
            v.after_tick(dt_s, 0)
        self.world.nan_commands += bad

    def publish(self) -> None:
        """Every vehicle's ``publish``, the hot messages of all links in one compiled call; the
        frames stay queued on the links (``flush``). A vehicle's other streams are looked at only
        on the ticks where one may be due."""
        t = self.world.t_s
        self.tel.pack(self.links, self.V, self.K, self.world.S, self._lj, t)
        self.tel.queue(self.links)
        for v in self.vehicles:
            if t + 1e-9 >= v.cold_due_at():
                v.publish_cold(t)

    def flush(self) -> None:
        for lk in self.links:
            lk.flush()

    def sample(self) -> None:
        """Every vehicle's ``sample``: the same noise draws, in one compiled call."""
        self.world.sense(self.V, self.indices)
