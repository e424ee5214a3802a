"""Per-link message rates, with MAVLink's SET_MESSAGE_INTERVAL semantics, on vehicle time.

``interval_us``: -1 stops the stream, 0 restores the link's default, > 0 sets the interval. A
stream is at most once per vehicle tick (the IMU period, 4 ms): faster requests are clamped to it
and GET_MESSAGE_INTERVAL reports what is actually used. Due times accumulate (next += interval),
so a 30 Hz stream on a 250 Hz tick averages 30 Hz.

The ``hot`` streams keep their interval and next due time in two float arrays (``iv``, ``nx``:
NaN for off / never sent), where the compiled telemetry (``jit_telemetry.pack_hot``) reads and
advances them with the same rule; ``due_cold`` gives the other streams due, ``due`` all of them.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np
from numpy.typing import NDArray

_EPS = 1e-9


class StreamTable:
    def __init__(
        self,
        defaults_hz: Mapping[int, float],
        known_ids: Iterable[int],
        tick_s: float,
        hot: tuple[int, ...] = (),
    ) -> None:
        self._known = frozenset(known_ids)
        self._tick_s = tick_s
        self._default: dict[int, float | None] = {
            mid: (1.0 / hz if hz > 0.0 else None) for mid, hz in defaults_hz.items()
        }
        self.interval_s: dict[int, float | None] = dict(self._default)
        self.hot = hot
        self._hot_col = {mid: c for c, mid in enumerate(hot)}
        self.iv: NDArray[np.float64] = np.full(len(hot), math.nan)
        self.nx: NDArray[np.float64] = np.full(len(hot), math.nan)
        for mid, c in self._hot_col.items():
            iv = self.interval_s.get(mid)
            self.iv[c] = math.nan if iv is None else iv
        self._next: dict[int, float] = {}
        self._soonest = -math.inf  # no cold stream is due before this vehicle time

    def attach(self, iv: NDArray[np.float64], nx: NDArray[np.float64]) -> None:
        """Keep the hot streams' schedule in these arrays (a fleet's rows; values kept)."""
        iv[:], nx[:] = self.iv, self.nx
        self.iv, self.nx = iv, nx

    def known(self, msg_id: int) -> bool:
        return msg_id in self._known

    def set_interval(self, msg_id: int, interval_us: float) -> bool:
        """Apply SET_MESSAGE_INTERVAL; False for a message this vehicle cannot stream."""
        if msg_id not in self._known or not math.isfinite(interval_us):
            return False
        if interval_us < 0:
            self.interval_s[msg_id] = None
        elif interval_us == 0:
            self.interval_s[msg_id] = self._default.get(msg_id)
        else:
            self.interval_s[msg_id] = max(interval_us * 1e-6, self._tick_s)
        c = self._hot_col.get(msg_id)
        if c is not None:
            iv = self.interval_s[msg_id]
            self.iv[c] = math.nan if iv is None else iv
            self.nx[c] = math.nan
        self._next.pop(msg_id, None)
        self._soonest = -math.inf
        return True

    def interval_us(self, msg_id: int) -> int:
        """MESSAGE_INTERVAL.interval_us: -1 off, 0 unknown message, else the interval."""
        if msg_id not in self._known:
            return 0
        iv = self.interval_s.get(msg_id)
        return -1 if iv is None else round(iv * 1e6)

    def due(self, t_s: float) -> list[int]:
        """Ids due at vehicle time ``t_s``, hot and cold (advances their schedule)."""
        due = {mid for mid, c in self._hot_col.items() if self._hot_due(c, t_s)}
        due.update(self.due_cold(t_s))
        return [mid for mid in self.interval_s if mid in due]

    def _hot_due(self, c: int, t_s: float) -> bool:
        iv = float(self.iv[c])
        if math.isnan(iv):
            return False
        nxt = float(self.nx[c])
        if not math.isnan(nxt) and t_s + _EPS < nxt:
            return False
        nxt = t_s + iv if math.isnan(nxt) else nxt + iv
        self.nx[c] = t_s + iv if nxt <= t_s else nxt
        return True

    @property
    def soonest(self) -> float:
        """No stream that is not hot is due before this vehicle time (-inf: check)."""
        return self._soonest

    def due_cold(self, t_s: float) -> list[int]:
        """Ids of the streams that are not hot due at vehicle time ``t_s`` (advances them)."""
        if t_s + _EPS < self._soonest:
            return []
        out = []
        soonest = math.inf
        for mid, iv in self.interval_s.items():
            if iv is None or mid in self._hot_col:
                continue
            nxt = self._next.get(mid)
            if nxt is None or t_s + _EPS >= nxt:
                out.append(mid)
                nxt = t_s + iv if nxt is None else nxt + iv
                if nxt <= t_s:  # fell behind (time jumped): restart from now
                    nxt = t_s + iv
                self._next[mid] = nxt
            soonest = min(soonest, nxt)
        self._soonest = soonest
        return out
