"""Messages the GCS sends periodically (setpoint streams), keyed so that a new one replaces the
old: a pure schedule on the caller's clock (the session's I/O thread, monotonic seconds)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

Build = Callable[[Any, float], Any]  # (codec, now_s) -> message


class _Stream:
    __slots__ = ("build", "next_s", "period_s", "until_s")

    def __init__(self, period_s: float, build: Build, until_s: float) -> None:
        self.period_s = period_s
        self.build = build
        self.next_s = 0.0  # the first one goes out at once
        self.until_s = until_s


class StreamTable:
    def __init__(self) -> None:
        self._streams: dict[str, _Stream] = {}

    def __bool__(self) -> bool:
        return bool(self._streams)

    def start(
        self, key: str, rate_hz: float, build: Build, now_s: float, duration_s: float = math.inf
    ) -> None:
        self._streams[key] = _Stream(1.0 / rate_hz, build, now_s + duration_s)

    def stop(self, key: str) -> bool:
        return self._streams.pop(key, None) is not None

    def clear(self) -> None:
        self._streams.clear()

    def keys(self) -> list[str]:
        return sorted(self._streams)

    def next_due_s(self) -> float:
        return min((s.next_s for s in self._streams.values()), default=math.inf)

    def due(self, now_s: float) -> list[Build]:
        """The builders to send now (each stream's next send moves on one period, never behind
        ``now_s``); streams past their duration are dropped."""
        out: list[Build] = []
        for key, st in list(self._streams.items()):
            if now_s >= st.until_s:
                del self._streams[key]
                continue
            if now_s >= st.next_s:
                st.next_s = max(st.next_s + st.period_s, now_s)
                out.append(st.build)
        return out
