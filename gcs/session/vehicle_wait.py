"""Waiting on the vehicles' clock: a condition over the fleet, with a timeout in vehicle seconds
(the SITL may run several times faster than real time, or in lockstep slower) and a wall-time
cap for a vehicle whose clock stops; ``VehicleTimer`` counts one vehicle's seconds for a
protocol's resends (the mission protocol's), with wall time standing in while that clock is
silent."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

from gcs.fleet.fleet import Fleet

POLL_S = 0.05  # re-check at least this often (the I/O thread also notifies, at most every 2 ms)
STALL_S = 1.0  # wall seconds without a step of the vehicle's clock before wall time counts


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


class VehicleTimer:
    """Seconds elapsed on one vehicle's clock since ``restart`` (``clock()``: that vehicle's
    latest telemetry time, 0 before any), so a timeout lasts as long as the vehicle counts it
    at any speed of a SITL (ten times real time in lockstep, or a tenth). While that clock
    stands still for more than ``STALL_S`` of wall time (a silent link, a stopped vehicle) the
    wall's seconds beyond that count instead, so a dead link still times out, ``STALL_S`` late.
    A clock that goes back (the vehicle restarted) counts on from its new value. Against a
    real vehicle the two clocks run together: the timeouts are QGroundControl's."""

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self.elapsed_s = 0.0
        self._t_vehicle_s = 0.0
        self._w_step = self._w_last = 0.0
        self.restart()

    def restart(self) -> None:
        now = time.monotonic()
        self.elapsed_s = 0.0
        self._t_vehicle_s = self._clock()
        self._w_step = self._w_last = now

    def update(self) -> float:
        """The elapsed seconds now (call it after each wake-up)."""
        now, tv = time.monotonic(), self._clock()
        if tv != self._t_vehicle_s:
            if tv > self._t_vehicle_s:
                self.elapsed_s += tv - self._t_vehicle_s
            self._t_vehicle_s, self._w_step = tv, now
        elif now - self._w_step > STALL_S:
            self.elapsed_s += now - max(self._w_last, self._w_step + STALL_S)
        self._w_last = now
        return self.elapsed_s
