"""Waiting on the vehicles' clock: a condition over the fleet, with a timeout in vehicle seconds
(the SITL may run several times faster than real time, or in lockstep slower) and a wall-time
cap for a vehicle whose clock stops."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from gcs.fleet.fleet import Fleet

POLL_S = 0.05  # re-check at least this often (the I/O thread also notifies on every step)


def default_wall_cap_s(timeout_s: float) -> float:
    return 30.0 + 3.0 * timeout_s


def wait_on_vehicle_time(
    cond: threading.Condition,
    fleet: Fleet,
    predicate: Callable[[Fleet], bool],
    timeout_s: float,
    wall_timeout_s: float | None = None,
) -> bool:
    """True once ``predicate(fleet)`` holds (checked under ``cond``); False after ``timeout_s`` of
    vehicle time -- counted from the first telemetry, again if the vehicle clock restarts -- or
    ``wall_timeout_s`` (default 30 s + 3 x timeout). A predicate that raises KeyError
    (``fleet.cobot(3)`` before Cobot 3 was heard) is false."""
    wall_cap = wall_timeout_s if wall_timeout_s is not None else default_wall_cap_s(timeout_s)
    w0 = time.monotonic()
    with cond:
        t0 = fleet.t_vehicle_s if fleet.t_vehicle_s > 0 else None
        while True:
            try:
                if predicate(fleet):
                    return True
            except KeyError:
                pass
            tv = fleet.t_vehicle_s
            if tv > 0 and (t0 is None or tv < t0):
                t0 = tv  # first telemetry, or the vehicle clock restarted
            if t0 is not None and tv - t0 >= timeout_s:
                return False
            if time.monotonic() - w0 >= wall_cap:
                return False
            cond.wait(POLL_S)
