"""The impairment model (pure): datagrams in with their arrival time, datagrams out when due.

No socket and no clock: the caller passes ``now_s`` (seconds on its own clock) to every call.
``admit`` decides a datagram's fate (cut, dropped, delayed, duplicated, held back to be
reordered) and ``due`` hands back, in sending order, what is due by ``now_s``; ``next_due_s`` says
when to ask again. Every datagram that is not sent is counted once, under the reason it was lost:

    received + duplicated == forwarded + dropped + cut + overflow + no_client + waiting

per direction (``no_client``, ``send_errors`` and ``recv_errors`` are the I/O edge's; of the
forwarded datagrams, ``send_errors`` were refused by the socket).
"""

from __future__ import annotations

import heapq
import itertools
import math
import random
from dataclasses import asdict, dataclass, replace

from .settings import DIRECTIONS, Direction, NetemSettings, NetemSettingsError, directions_of


@dataclass(slots=True)
class DirectionCounters:
    received: int = 0  # datagrams that came in
    forwarded: int = 0  # datagrams released to be sent (copies included)
    dropped: int = 0  # lost at random (drop_pct)
    duplicated: int = 0  # extra copies made (dup_pct)
    reordered: int = 0  # datagrams sent after the next one that arrived (reorder_pct)
    delayed: int = 0  # datagrams given a delay > 0
    cut: int = 0  # lost to a cut: arrived, or due, while their direction was cut
    overflow: int = 0  # lost because max_queued datagrams were already waiting
    no_client: int = 0  # down: arrived before any client was heard (edge)
    send_errors: int = 0  # forwarded but refused by the socket (edge)
    recv_errors: int = 0  # errors reading the socket (edge)

    def as_dict(self) -> dict[str, int]:
        return asdict(self)


@dataclass(frozen=True, slots=True)
class Release:
    """One datagram to send, and how it got here (times on the caller's clock, seconds)."""

    direction: Direction
    data: bytes
    index: int  # its arrival number in its direction, from 0 (a copy has its original's)
    arrived_s: float
    delay_s: float  # the delay drawn for it (0 if its direction is not impaired)
    due_s: float  # arrived_s + delay_s, later if an earlier datagram was due later (order kept)
    copy: bool  # the duplicate of the datagram with the same index
    reordered: bool  # held back and sent after the next datagram that arrived


@dataclass(slots=True)
class _Held:
    releases: list[Release]  # the held datagram (and its copy)
    deadline_s: float  # sent alone at this time if no other datagram passed it


class Impairment:
    """Seeded impairment of both directions of one link, on the caller's clock."""

    def __init__(self, settings: NetemSettings, start_s: float = 0.0) -> None:
        self.settings = settings
        self.start_s = start_s
        self.counters: dict[Direction, DirectionCounters] = {d: DirectionCounters() for d in DIRECTIONS}
        self._rng = {d: random.Random(settings.seed * 2 + k) for k, d in enumerate(DIRECTIONS)}
        self._impaired = settings.impaired_directions
        self._index = dict.fromkeys(DIRECTIONS, 0)
        self._last_due_s = dict.fromkeys(DIRECTIONS, -math.inf)
        self._waiting = dict.fromkeys(DIRECTIONS, 0)
        self._queue: list[tuple[float, int, Release]] = []
        self._order = itertools.count()
        self._held: dict[Direction, _Held] = {}
        self._cuts: list[tuple[float, float, frozenset[Direction]]] = []
        if settings.cut_at_s is not None and settings.cut_for_s is not None:
            t0 = start_s + settings.cut_at_s
            self._cuts.append((t0, t0 + settings.cut_for_s, settings.cut_directions))

    # ---- cuts ----------------------------------------------------------------------------
    def cut(self, now_s: float, seconds: float, which: str = "both") -> None:
        """Cut ``which`` (up, down, both) for ``seconds`` from ``now_s``."""
        if not (math.isfinite(seconds) and seconds > 0.0):
            raise NetemSettingsError(f"netem: a cut lasts a finite time > 0 s, got {seconds!r}")
        self._cuts.append((now_s, now_s + seconds, directions_of(which)))

    def restore(self, now_s: float, which: str = "both") -> int:
        """End now every cut in force in ``which``; returns how many were ended (a cut in both
        directions ended in one keeps going in the other)."""
        dirs = directions_of(which)
        ended = 0
        for k, (a, b, cut_dirs) in enumerate(list(self._cuts)):
            if a <= now_s < b and cut_dirs & dirs:
                self._cuts[k] = (a, now_s, cut_dirs)
                if cut_dirs - dirs:
                    self._cuts.append((now_s, b, cut_dirs - dirs))
                ended += 1
        return ended

    def cutting(self, direction: Direction, t_s: float) -> bool:
        return any(a <= t_s < b and direction in dirs for a, b, dirs in self._cuts)

    def cuts(self) -> list[tuple[float, float, str]]:
        """Every cut so far: (start s, end s, directions) on the caller's clock."""
        return [(a, b, "both" if len(d) == 2 else next(iter(d)).value) for a, b, d in self._cuts]

    # ---- datagrams in --------------------------------------------------------------------
    def admit(self, direction: Direction, data: bytes, now_s: float) -> None:
        """A datagram arrived at ``now_s``: decide its fate (see :class:`NetemSettings`)."""
        s = self.settings
        c = self.counters[direction]
        c.received += 1
        index = self._index[direction]
        self._index[direction] = index + 1
        rng = self._rng[direction]
        u_drop, u_dup, u_reorder, g = rng.random(), rng.random(), rng.random(), rng.gauss(0.0, 1.0)
        self._expire_held(now_s)
        if self.cutting(direction, now_s):
            c.cut += 1
            return
        impaired = direction in self._impaired
        if impaired and 100.0 * u_drop < s.drop_pct:
            c.dropped += 1
            return
        if self._waiting[direction] >= s.max_queued:
            c.overflow += 1
            return
        delay_s = max(0.0, s.delay_ms + s.jitter_ms * g) * 1e-3 if impaired else 0.0
        if delay_s > 0.0:
            c.delayed += 1
        due_s = max(now_s + delay_s, self._last_due_s[direction])
        self._last_due_s[direction] = due_s
        copies = 2 if impaired and 100.0 * u_dup < s.dup_pct else 1
        c.duplicated += copies - 1
        made = [Release(direction, data, index, now_s, delay_s, due_s, k == 1, False) for k in range(copies)]
        held = self._held.pop(direction, None)
        if held is not None:  # this one passes the held datagram, which follows it at once
            for r in made:
                self._push(r)
            for r in held.releases:
                self._push(replace(r, due_s=due_s, reordered=True))
            return
        if impaired and 100.0 * u_reorder < s.reorder_pct:
            self._held[direction] = _Held(made, due_s + s.reorder_hold_ms * 1e-3)
            self._waiting[direction] += len(made)
            return
        for r in made:
            self._push(r)

    def _push(self, r: Release) -> None:
        heapq.heappush(self._queue, (r.due_s, next(self._order), r))
        if not r.reordered:  # a held datagram was counted as waiting when it was held
            self._waiting[r.direction] += 1

    def _expire_held(self, now_s: float) -> None:
        for direction, held in list(self._held.items()):
            if held.deadline_s <= now_s:
                del self._held[direction]
                self._last_due_s[direction] = max(self._last_due_s[direction], held.deadline_s)
                for r in held.releases:
                    late = replace(r, due_s=held.deadline_s)
                    heapq.heappush(self._queue, (held.deadline_s, next(self._order), late))

    # ---- datagrams out -------------------------------------------------------------------
    def due(self, now_s: float) -> list[Release]:
        """Everything due by ``now_s``, in sending order; a datagram due during a cut is lost."""
        self._expire_held(now_s)
        out: list[Release] = []
        q = self._queue
        while q and q[0][0] <= now_s:
            _, _, r = heapq.heappop(q)
            self._waiting[r.direction] -= 1
            c = self.counters[r.direction]
            if self.cutting(r.direction, r.due_s):
                c.cut += 1
                continue
            c.forwarded += 1
            if r.reordered and not r.copy:
                c.reordered += 1
            out.append(r)
        return out

    def next_due_s(self) -> float | None:
        """When something is next due (a queued datagram or a held one's deadline), or None."""
        times = [q[0] for q in self._queue[:1]] + [h.deadline_s for h in self._held.values()]
        return min(times) if times else None

    def waiting(self, direction: Direction) -> int:
        return self._waiting[direction]

    def snapshot(self) -> dict[Direction, DirectionCounters]:
        return {d: replace(c) for d, c in self.counters.items()}
