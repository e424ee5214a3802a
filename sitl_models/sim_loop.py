"""The SITL's time edge: physics ticks paced in real time, N times faster, or in lockstep.

One vehicle tick is the IMU period (4 ms of simulation time): every vehicle runs its commander
and controller, the world steps (in its own fixed physics steps), every vehicle samples its
sensors once and sends the telemetry due, one datagram per link. Between ticks the loop waits on
the links' sockets (``epoll``, or ``select``), handling messages as they arrive; this is the only
place that waits.

* Real time (``speed`` 1) or ``speed`` N: tick k is due at wall time t0 + k tick / N. When the CPU
  cannot keep up by more than ``max_lag_s`` the schedule restarts from now (counted as an
  overrun) instead of racing to catch up. ``speed`` <= 0 runs as fast as the CPU allows.
* Lockstep: each tick's datagram on every API link ends with TIMESYNC(tc1=0, ts1=t_sim_ns) (one
  round trip per tick: the telemetry goes out with the request), and the loop does not tick
  again until each *active* link has answered TIMESYNC(tc1 != 0, ts1=that value) (MAVLink
  timesync reply semantics). A request or reply lost on the way costs ``lockstep_resend_s``
  (50 ms of wall time), not the timeout: the request is sent again each ``lockstep_resend_s``
  while its link has not answered (counted ``lockstep_resends``; a late reply to an earlier copy
  is accepted, a duplicate reply ignored). A link that stays silent for ``lockstep_timeout_s`` of
  wall time (``lockstep_start_timeout_s`` before its first reply, asking every 0.2 s meanwhile) is
  logged and dropped from the wait; with no active link the loop free-runs at ``speed``. A
  dropped link becomes active again with its next valid reply. Messages that the client sent
  before its reply are handled before the next tick, so for a seed and an answering client the
  run is deterministic (messages from a GCS arrive on wall time and are not).
"""

from __future__ import annotations

import logging
import math
import select
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.mavlink.link import UdpMavLink

from .vehicle.fleet import Fleet
from .vehicle.vehicle import Vehicle
from .world_api import WorldLike

log = logging.getLogger("shapeshifter.sitl.loop")

STARTUP_RESEND_S = 0.2  # TIMESYNC resend period before a link's first reply (its client starting)
_TIMESYNC = mavlink.MAVLINK_MSG_ID_TIMESYNC


@dataclass(frozen=True, slots=True)
class LoopOptions:
    tick_s: float = 0.004
    speed: float = 1.0
    lockstep: bool = False
    lockstep_timeout_s: float = 1.0
    lockstep_start_timeout_s: float = 10.0
    lockstep_resend_s: float = 0.05
    max_lag_s: float = 0.25

    def __post_init__(self) -> None:
        if not (math.isfinite(self.tick_s) and self.tick_s > 0.0):
            raise ValueError(f"tick must be > 0 s, got {self.tick_s}")
        if not math.isfinite(self.speed):
            raise ValueError(f"speed must be finite, got {self.speed}")
        if not self.lockstep_timeout_s > 0.0 or not self.lockstep_start_timeout_s > 0.0:
            raise ValueError("lockstep timeouts must be > 0 s")
        if not 0.0 < self.lockstep_resend_s <= self.lockstep_timeout_s:
            raise ValueError(
                f"lockstep resend must be > 0 s and <= the timeout, got {self.lockstep_resend_s}"
            )


@dataclass(slots=True)
class _LockstepLink:
    link: UdpMavLink
    active: bool = True
    ever_replied: bool = False
    pending_ns: int | None = None
    recent_ns: deque[int] = field(default_factory=lambda: deque(maxlen=512))
    timeouts: int = 0
    resends: int = 0
    last_send_s: float = 0.0


@dataclass(slots=True)
class LoopStats:
    ticks: int = 0
    overruns: int = 0
    lockstep_waits: int = 0
    lockstep_timeouts: int = 0
    lockstep_resends: int = 0
    lockstep_wait_wall_s: float = 0.0
    wall_s: float = 0.0
    sim_s: float = 0.0

    def as_dict(self) -> dict[str, float]:
        rtf = self.sim_s / self.wall_s if self.wall_s > 0.0 else 0.0
        return {
            "ticks": self.ticks,
            "overruns": self.overruns,
            "lockstep_waits": self.lockstep_waits,
            "lockstep_timeouts": self.lockstep_timeouts,
            "lockstep_resends": self.lockstep_resends,
            "lockstep_wait_wall_s": round(self.lockstep_wait_wall_s, 3),
            "wall_s": round(self.wall_s, 3),
            "sim_s": round(self.sim_s, 3),
            "realtime_factor": round(rtf, 3),
        }


class SimLoop:
    def __init__(
        self,
        world: WorldLike,
        vehicles: Sequence[Vehicle],
        options: LoopOptions,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.world = world
        self.vehicles = list(vehicles)
        self.fleet = Fleet(world, self.vehicles)
        self.opt = options
        self._clock = clock
        self.stats = LoopStats()
        self._routes: dict[int, tuple[Vehicle, UdpMavLink]] = {}
        for v in self.vehicles:
            for lk in v.links:
                self._routes[lk.fileno()] = (v, lk)
        self._lock: dict[int, _LockstepLink] = {}
        if options.lockstep:
            for v in self.vehicles:
                self._lock[id(v.api)] = _LockstepLink(v.api)
                v.on_timesync_reply = self._on_reply
        self._fds = list(self._routes)
        # epoll where there is one: a poll per tick costs ~1 us instead of select's ~4 (24 sockets)
        self._epoll = select.epoll() if hasattr(select, "epoll") else None
        if self._epoll is not None:
            for fd in self._fds:
                self._epoll.register(fd, select.EPOLLIN)
        self._t_ns = 0
        self._waiting: list[_LockstepLink] = []
        self.stop_requested = False

    # ---- sockets -------------------------------------------------------------------------
    def poll(self, timeout_s: float) -> None:
        """Wait up to ``timeout_s`` for datagrams and handle everything that is there."""
        try:
            if self._epoll is not None:
                ready = [fd for fd, _ in self._epoll.poll(max(timeout_s, 0.0))]
            else:
                ready, _, _ = select.select(self._fds, [], [], max(timeout_s, 0.0))
        except InterruptedError:
            return
        for fd in ready:
            vehicle, link = self._routes[fd]
            for msg in link.receive():
                vehicle.handle(msg, link)

    # ---- lockstep ------------------------------------------------------------------------
    def _on_reply(self, link: UdpMavLink, ts1_ns: int) -> None:
        ls = self._lock.get(id(link))
        if ls is None:
            return
        if ls.pending_ns is not None and ts1_ns == ls.pending_ns:
            ls.pending_ns = None
        elif ts1_ns not in ls.recent_ns:
            link.counters["timesync_reply_unknown"] += 1
            return
        ls.ever_replied = True
        if not ls.active:
            ls.active = True
            log.warning("lockstep: %s answers again, locking to it", link.name)

    def _request_timesync(self) -> None:
        """Queue this tick's TIMESYNC request on every API link (it leaves with the telemetry)."""
        t_ns = round(self.world.t_s * 1e9)
        self._t_ns = t_ns
        self._waiting = []
        for ls in self._lock.values():
            ls.recent_ns.append(t_ns)
            if ls.active:
                ls.pending_ns = t_ns
                self._waiting.append(ls)
            ls.link.queue_values(_TIMESYNC, (0, t_ns))

    def _lockstep_wait(self) -> bool:
        """Wait for the active links' replies to this tick's TIMESYNC; False if none is active."""
        t_ns, waiting = self._t_ns, self._waiting
        if not waiting:
            return False
        self.stats.lockstep_waits += 1
        start = self._clock()
        for ls in waiting:
            ls.last_send_s = start
        while not self.stop_requested:
            open_ = [ls for ls in waiting if ls.pending_ns is not None and ls.active]
            if not open_:
                break
            now = self._clock()
            for ls in open_:
                limit = self.opt.lockstep_timeout_s if ls.ever_replied else self.opt.lockstep_start_timeout_s
                if now - start >= limit:
                    ls.active = False
                    ls.pending_ns = None
                    ls.timeouts += 1
                    self.stats.lockstep_timeouts += 1
                    log.warning(
                        "lockstep: no TIMESYNC reply on %s within %.1f s; free-running at speed %g",
                        ls.link.name,
                        limit,
                        self.opt.speed,
                    )
            if not any(ls.pending_ns is not None and ls.active for ls in waiting):
                break
            for ls in open_:
                # Before its first reply the client may not be up yet: ask every 0.2 s. After it,
                # a request or its reply was lost (or the client is slow): ask again, counted.
                every = self.opt.lockstep_resend_s if ls.ever_replied else STARTUP_RESEND_S
                if now - ls.last_send_s >= every:
                    ls.link.send(mavlink.MAVLink_timesync_message(0, t_ns))
                    ls.last_send_s = now
                    if ls.ever_replied:
                        ls.resends += 1
                        self.stats.lockstep_resends += 1
            due = min(
                ls.last_send_s + (self.opt.lockstep_resend_s if ls.ever_replied else STARTUP_RESEND_S)
                for ls in open_
            )
            self.poll(min(0.05, max(0.0, due - now)))
        self.stats.lockstep_wait_wall_s += self._clock() - start
        return any(ls.active for ls in self._lock.values())

    # ---- the loop ------------------------------------------------------------------------
    def tick(self) -> None:
        dt = self.opt.tick_s
        self.fleet.control(dt)
        self.world.step(dt)
        self.fleet.sample()
        self.fleet.publish()
        if self.opt.lockstep:
            self._request_timesync()
        self.fleet.flush()
        self.stats.ticks += 1

    def run(
        self, duration_s: float | None = None, periodic: tuple[float, Callable[[], None]] | None = None
    ) -> LoopStats:
        """Tick until ``stop_requested`` or ``duration_s`` of simulation time has passed.

        ``periodic`` = (wall seconds, callback): called that often (e.g. to print counters).
        """
        opt = self.opt
        sim0 = self.world.t_s
        wall_start = self._clock()
        pace_wall0, pace_sim0 = wall_start, sim0
        for v in self.vehicles:
            v.publish()
        next_periodic = wall_start + periodic[0] if periodic is not None else math.inf
        while not self.stop_requested:
            if duration_s is not None and self.world.t_s - sim0 >= duration_s - 1e-9:
                break
            if periodic is not None and self._clock() >= next_periodic:
                next_periodic += periodic[0]
                self.stats.wall_s = self._clock() - wall_start
                self.stats.sim_s = self.world.t_s - sim0
                periodic[1]()
            self.tick()
            if opt.lockstep and self._lockstep_wait():
                self.poll(0.0)
                pace_wall0, pace_sim0 = self._clock(), self.world.t_s
                continue
            if opt.speed <= 0.0:
                self.poll(0.0)
                continue
            due = pace_wall0 + (self.world.t_s - pace_sim0) / opt.speed
            now = self._clock()
            if now - due > opt.max_lag_s:
                self.stats.overruns += 1
                pace_wall0, pace_sim0 = now, self.world.t_s
                self.poll(0.0)
                continue
            while not self.stop_requested:
                now = self._clock()
                if now >= due:
                    break
                self.poll(due - now)
            self.poll(0.0)
        self.stats.wall_s = self._clock() - wall_start
        self.stats.sim_s = self.world.t_s - sim0
        return self.stats
