"""Where a session's messages go besides its fleet: the rerun recorder, or nowhere (headless).

``GcsSession`` owns its :class:`~gcs.fleet.fleet.Fleet`; every message, received or sent, goes
through :func:`feed`: into the fleet, then to the sink with the Cobot track it concerned, then the
fleet's new events to the sink and to the session's event callbacks; :func:`tick` does the
periodic work (the GCS's own alarms, then the sink's). Replay feeds a tlog through the same
functions (``TelemetryRecorder.handle``, ``replay_tlog``), so the live and the replayed recording
are made by one code path. A session without a sink records nothing and imports no rerun.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Protocol

from gcs.fleet.events import Event
from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import CobotTrack
from gcs.link.decode import DecodeCounters

EventCallback = Callable[[Event], None]


class TelemetrySink(Protocol):
    def record(self, msg: Any, track: CobotTrack | None, t_wall_s: float) -> None:
        """One message the fleet has applied (``track``: the Cobot it concerned, if any)."""

    def log_events(self, events: Sequence[Event]) -> None: ...

    def log_phase(self, name: str, lane: str, t_wall_s: float) -> None:
        """The mission's phase or step (live only); "" ends it."""

    def tick(self, t_wall_s: float) -> None:
        """Periodic work (the session's I/O loop; replay: every record)."""

    def flush(self) -> None: ...

    def close(self, timeout_s: float = 10.0) -> None:
        """Flush and close what the sink writes to (the recording); the session's last call."""


SinkFactory = Callable[[Fleet, DecodeCounters], TelemetrySink]  # the session's fleet and counters


class NoSink:
    """The headless session's sink: nothing recorded."""

    def record(self, msg: Any, track: CobotTrack | None, t_wall_s: float) -> None:
        pass

    def log_events(self, events: Sequence[Event]) -> None:
        pass

    def log_phase(self, name: str, lane: str, t_wall_s: float) -> None:
        pass

    def tick(self, t_wall_s: float) -> None:
        pass

    def flush(self) -> None:
        pass

    def close(self, timeout_s: float = 10.0) -> None:
        pass


def feed(
    fleet: Fleet, sink: TelemetrySink, msg: Any, t_wall_s: float, on_event: Sequence[EventCallback] = ()
) -> None:
    """One decoded message into ``fleet`` and ``sink``; the events it raised to both and ``on_event``."""
    track = fleet.apply(msg, t_wall_s)
    sink.record(msg, track, t_wall_s)
    if fleet.events:
        events = fleet.drain_events()
        sink.log_events(events)
        for ev in events:
            for cb in on_event:
                cb(ev)


def tick(fleet: Fleet, sink: TelemetrySink, t_wall_s: float, on_event: Sequence[EventCallback] = ()) -> None:
    """Periodic work (the session's loop; replay: every record): the GCS's own alarms
    (``Fleet.check_alarms``) to ``sink`` and ``on_event``, then the sink's own tick."""
    fleet.check_alarms(t_wall_s)
    if fleet.events:
        events = fleet.drain_events()
        sink.log_events(events)
        for ev in events:
            for cb in on_event:
                cb(ev)
    sink.tick(t_wall_s)
