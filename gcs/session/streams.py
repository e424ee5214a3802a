"""Messages the GCS sends periodically (setpoint streams), keyed so that a new one replaces the
old: a pure schedule on the caller's clock (the session's I/O thread, monotonic seconds).

A stream can name who judges it (``Refuser``: a sysid and the beginnings of its refusal texts, as
the companion's "roll setpoint refused: ..."): ``refusal(sysid, text)`` stops the streams that
text refuses and keeps the text, ``refused(key)``, until the key is started again."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

Build = Callable[[Any, float], Any]  # (codec, now_s) -> message
Refuser = tuple[int, tuple[str, ...]]  # (sysid, refusal text prefixes)


class _Stream:
    __slots__ = ("build", "next_s", "period_s", "refused_by", "until_s")

    def __init__(self, period_s: float, build: Build, until_s: float, refused_by: Refuser | None) -> None:
        self.period_s = period_s
        self.build = build
        self.next_s = 0.0  # the first one goes out at once
        self.until_s = until_s
        self.refused_by = refused_by


class StreamTable:
    def __init__(self) -> None:
        self._streams: dict[str, _Stream] = {}
        self._refused: dict[str, str] = {}

    def __bool__(self) -> bool:
        return bool(self._streams)

    def start(
        self,
        key: str,
        rate_hz: float,
        build: Build,
        now_s: float,
        duration_s: float = math.inf,
        refused_by: Refuser | None = None,
    ) -> None:
        self._streams[key] = _Stream(1.0 / rate_hz, build, now_s + duration_s, refused_by)
        self._refused.pop(key, None)

    def refusal(self, sysid: int, text: str) -> list[str]:
        """A text from ``sysid``: the keys of the streams it refuses, stopped."""
        out = []
        for key, st in list(self._streams.items()):
            r = st.refused_by
            if r is not None and r[0] == sysid and text.startswith(r[1]):
                del self._streams[key]
                self._refused[key] = text
                out.append(key)
        return out

    def refused(self, key: str) -> str | None:
        """The text that stopped stream ``key`` since it was last started, if any."""
        return self._refused.get(key)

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
