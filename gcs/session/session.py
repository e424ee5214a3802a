"""A running ground station: the link, its fleet, the tlog, a sink, and an I/O thread between them.

``GcsSession`` is what the console, mission files and the demo drive. It owns its ``Fleet`` (the
picture of every system); its I/O thread receives datagrams, decodes them, writes each frame to
the tlog, applies it to the fleet and hands it to the sink (``sink.py``: the rerun recorder, or
none for a headless session, which then imports no rerun), sends the GCS heartbeat (1 Hz) and the
setpoint streams, and wakes waiters (at most every ``NOTIFY_PERIOD_S``, 2 ms: what a step changed
is seen by then). Every message the
GCS sends passes through the same path (decoded from its own bytes), so the tlog and the recording
hold both directions. Callers in other threads use ``command_long``/``command_int`` (MAVSDK's
retries, ``command_protocol.py``), ``wait_until`` (on vehicle time, ``vehicle_wait.py``) and
``start_stream``/``stop_stream`` (``streams.py``). Never call them from an event callback (the I/O
thread). The value a command returns is ``command_result.CommandResult`` (re-exported here).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from gcs.fleet.events import Event, Kind, Level
from gcs.fleet.fleet import Fleet
from gcs.fleet.names import command_name
from gcs.fleet.tracks import GeoOrigin
from gcs.link.decode import FrameDecoder
from gcs.link.udp import Address, UdpLink
from gcs.operator.limits import OperatorLimits
from gcs.recording.tlog import TlogWriter, wall_time_us
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning

from .command_protocol import run_command
from .result import LOCAL, NO_ACK, CommandResult, refused
from .sink import EventCallback, NoSink, SinkFactory, TelemetrySink, feed, tick
from .streams import Build, Refuser, StreamTable
from .vehicle_wait import wait_on_vehicle_time

if TYPE_CHECKING:
    from gcs.viz.viewer import ViewerProcess

GCS_SYSID = 255
GCS_COMPID = mavlink.MAV_COMP_ID_MISSIONPLANNER  # 190, as QGroundControl
NOTIFY_PERIOD_S = 0.002  # the I/O thread wakes waiters at most this often (wall seconds)
__all__ = ["GCS_COMPID", "GCS_SYSID", "LOCAL", "NO_ACK", "CommandResult", "GcsSession", "refused"]


class GcsSession:
    """One ground station on one link. Use as a context manager, or ``start()``/``close()``.

    ``sink(fleet, counters)`` builds the sink that records this session's fleet (e.g.
    ``gcs.app.new_recorder``); without one the session is headless. ``origin`` is the world's
    geodetic origin (the fleet's local NED <-> lat/lon for ``goto``).
    """

    def __init__(
        self,
        link: UdpLink,
        sink: SinkFactory | None = None,
        *,
        origin: GeoOrigin | None = None,
        tlog: TlogWriter | None = None,
        decoder: FrameDecoder | None = None,
        gcs_sysid: int = GCS_SYSID,
        gcs_compid: int = GCS_COMPID,
        heartbeat_period_s: float = 1.0,
        ack_timeout_s: float = 0.5,
        retries: int = 3,
        signing: LinkSigning | None = None,
    ) -> None:
        self.link = link
        self.fleet = Fleet(gcs_sysid, origin)
        self.tlog = tlog
        self.decoder = decoder or FrameDecoder()
        self.sink: TelemetrySink = NoSink() if sink is None else sink(self.fleet, self.decoder.counters)
        self.on_event: list[EventCallback] = [self._watch_refusals]  # the I/O thread's: never block
        self.limits = OperatorLimits()  # what the operator commands refuse locally (without force)
        self.gcs_sysid = gcs_sysid
        self.gcs_compid = gcs_compid
        self.heartbeat_period_s = heartbeat_period_s
        self.ack_timeout_s = ack_timeout_s
        self.retries = retries
        self._codec: Any = new_codec(gcs_sysid, gcs_compid)
        # Signs what we send (the decoder, given the same signing, checks what comes); its state is
        # closed (written a last time) by close().
        self.signing = signing
        self._self_decoder = FrameDecoder()
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._notified_at = -math.inf
        self._unnotified = False
        self._thread: threading.Thread | None = None
        self._running = False
        self._streams = StreamTable()
        self._peer_of: dict[int, Address] = {}
        self._next_heartbeat = 0.0
        self._t0_mono = time.monotonic()
        self.viewer: ViewerProcess | None = None  # stopped by close()
        self._closed = False
        self.loop_errors = 0
        self.last_error = ""

    # -- life cycle --------------------------------------------------------------------------

    def start(self) -> GcsSession:
        if self._thread is not None:
            return self
        self._running = True
        self._thread = threading.Thread(target=self._run, name="gcs-io", daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop the I/O thread, flush the recording and the tlog, close the link, stop the viewer
        process if the session has one. Idempotent."""
        if self._closed:
            return
        self._closed = True
        self._running = False
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        with self._lock:
            self._streams.clear()
            self.sink.flush()
            if self.tlog is not None:
                self.tlog.close()
        try:
            self.sink.close(timeout_s=10.0)
        finally:
            self.link.close()
            if self.signing is not None:
                self.signing.state.close()
            if self.viewer is not None:
                self.viewer.stop()

    def __enter__(self) -> GcsSession:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the I/O thread ----------------------------------------------------------------------

    def _run(self) -> None:
        while self._running:
            try:
                self._step()
            except Exception as exc:  # one bad message must not stop the ground station
                self.loop_errors += 1
                self.last_error = f"{type(exc).__name__}: {exc}"
                if self.loop_errors <= 3:
                    self.operator_event(Kind.OPERATOR, Level.ERROR, f"GCS loop error: {self.last_error}")

    def _step(self) -> None:
        wait = 0.02
        if self._streams:
            wait = min(wait, max(0.0, self._streams.next_due_s() - time.monotonic()))
        if self._unnotified:
            wait = min(wait, max(0.0, self._notified_at + NOTIFY_PERIOD_S - time.monotonic()))
        datagrams = self.link.recv_all() if self.link.wait_readable(wait) else []
        now_us = wall_time_us()
        with self._lock:
            for data, addr in datagrams:
                self.ingest(data, now_us, addr)
            now = time.monotonic()
            self._send_due(now)
            tick(self.fleet, self.sink, now_us * 1e-6, self.on_event)
            if self.tlog is not None:
                self.tlog.tick()
            # Waiters (wait_until, commands) wake at most every NOTIFY_PERIOD_S: a lockstep SITL
            # steps the loop thousands of times a second, and each wake-up costs both threads.
            if now - self._notified_at >= NOTIFY_PERIOD_S:
                self._cond.notify_all()
                self._notified_at = now
                self._unnotified = False
            else:
                self._unnotified = True

    def ingest(self, datagram: bytes, t_us: int, addr: Address | None = None) -> int:
        """Decode one datagram received at ``t_us`` (wall, us) and record each message (the hot
        path; the benchmark drives it too)."""
        t_wall_s = t_us * 1e-6
        msgs = self.decoder.decode(datagram)
        if msgs and addr is not None:
            self.link.add_peer(addr)
        tlog = self.tlog
        fleet, sink, on_event = self.fleet, self.sink, self.on_event
        for msg in msgs:
            if addr is not None:
                self._peer_of[msg._header.srcSystem] = addr
            if tlog is not None:
                tlog.write(t_us, msg.get_msgbuf())
            feed(fleet, sink, msg, t_wall_s, on_event)
        return len(msgs)

    def _send_due(self, now: float) -> None:
        if now >= self._next_heartbeat and self.link.peers:
            self._next_heartbeat = now + self.heartbeat_period_s
            self.send(
                self._codec.heartbeat_encode(
                    mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, mavlink.MAV_STATE_ACTIVE
                ),
                0,
            )
        for build in self._streams.due(now):
            msg = build(self._codec, now)
            self.send(msg, getattr(msg, "target_system", 0))

    # -- sending -----------------------------------------------------------------------------

    @property
    def time_boot_ms(self) -> int:
        """Milliseconds since the session started (the GCS's own boot clock)."""
        return int((time.monotonic() - self._t0_mono) * 1000) & 0xFFFFFFFF

    def send(self, msg: Any, target_sysid: int = 0) -> bool:
        """Pack and send a message built with this session's codec; it is recorded like incoming
        traffic. Goes to the peer ``target_sysid`` was heard from (all peers when unknown)."""
        with self._lock:
            frame = bytes(msg.pack(self._codec))
            if self.signing is not None:
                signed = self.signing.sign(frame)
                if signed is None:
                    return False
                frame = signed
            peer = self._peer_of.get(target_sysid) if target_sysid else None
            sent = self.link.send(frame, peer) > 0
            now_us = wall_time_us()
            for m in self._self_decoder.decode(frame):
                if self.tlog is not None:
                    self.tlog.write(now_us, m.get_msgbuf())
                feed(self.fleet, self.sink, m, now_us * 1e-6, self.on_event)
            return sent

    @property
    def codec(self) -> Any:
        """The encoder (``codec.xxx_encode(...)``) whose messages ``send`` accepts."""
        return self._codec

    def start_stream(
        self,
        key: str,
        rate_hz: float,
        build: Build,
        duration_s: float = math.inf,
        refused_by: Refuser | None = None,
    ) -> None:
        """Send ``build(codec, now_monotonic_s)`` at ``rate_hz`` (replacing a stream of that key).
        ``refused_by`` (sysid, text prefixes): a STATUSTEXT of that sysid that begins so stops the
        stream (an event says so) and is kept as ``stream_refusal(key)``."""
        with self._lock:
            self._streams.start(key, rate_hz, build, time.monotonic(), duration_s, refused_by)

    def stream_refusal(self, key: str) -> str | None:
        """Why stream ``key`` was refused (and stopped) since it was last started, or None."""
        with self._lock:
            return self._streams.refused(key)

    def _watch_refusals(self, ev: Event) -> None:
        """The I/O thread's event callback: a refusal text stops the streams it concerns."""
        if ev.kind is not Kind.TEXT or not self._streams:
            return
        for key in self._streams.refusal(ev.sysid, ev.text):
            text = f"{key} setpoint stream stopped: refused by {ev.sysid} ({ev.text})"
            self.operator_event(Kind.OPERATOR, Level.WARN, text, ev.sysid)

    def stop_stream(self, key: str) -> bool:
        with self._lock:
            return self._streams.stop(key)

    def streams(self) -> list[str]:
        with self._lock:
            return self._streams.keys()

    def operator_event(self, kind: Kind, level: Level, text: str, sysid: int = 0) -> None:
        """Log an event that only the live GCS knows (in the recording, not derivable from the tlog)."""
        with self._lock:
            ev = Event(self.fleet.t_vehicle_s, wall_time_us() * 1e-6, sysid, kind, level, text)
            self.sink.log_events([ev])
            for cb in self.on_event:
                cb(ev)

    def mission_phase(self, name: str, lane: str = "phase") -> None:
        """Mark the mission's phase (``lane`` "phase": the demo's; "step": a mission file's steps)
        on the timeline of the recording, live only; "" ends it."""
        with self._lock:
            self.sink.log_phase(name, lane, wall_time_us() * 1e-6)

    # -- commands ----------------------------------------------------------------------------

    def command(self, name: str, *args: Any, **kwargs: Any) -> CommandResult:
        """Run an operator command (``gcs.operator.commands.COMMANDS``), e.g.
        ``command("takeoff", 1, alt_m=5)``, ``command("roll", "distance", 10.0, rate_rad_s=1.0)``;
        returns the ack or the refusal."""
        from gcs.operator.commands import execute

        return execute(self, name, args, kwargs)

    def command_long(
        self,
        target_sysid: int,
        target_compid: int,
        command: int,
        params: tuple[float, ...] = (),
        *,
        name: str | None = None,
    ) -> CommandResult:
        """COMMAND_LONG with retries; returns when the final ack came, or after the last retry."""
        p = (*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[:7]

        def build(attempt: int) -> Any:
            return self._codec.command_long_encode(target_sysid, target_compid, command, attempt, *p)

        return run_command(self, target_sysid, target_compid, command, build, name or command_name(command))

    def command_int(
        self,
        target_sysid: int,
        target_compid: int,
        command: int,
        frame: int,
        params: tuple[float, float, float, float],
        x: int,
        y: int,
        z: float,
        *,
        name: str | None = None,
    ) -> CommandResult:
        """COMMAND_INT (x, y: lat/lon in 1e-7 deg for a global frame, z: altitude in m) with the same
        retries as ``command_long``; a retry is the same message again (COMMAND_INT has no
        confirmation counter)."""

        def build(_attempt: int) -> Any:
            return self._codec.command_int_encode(
                target_sysid, target_compid, frame, command, 0, 0, *params, x, y, z
            )

        return run_command(self, target_sysid, target_compid, command, build, name or command_name(command))

    def texts_since(self, t_wall_s: float, sysid: int) -> str:
        """STATUSTEXTs of ``sysid`` received since ``t_wall_s``, joined (a refusal's reason)."""
        return "; ".join(t for (w, s, _, t) in self.fleet.texts if s == sysid and w >= t_wall_s)

    # -- waiting -----------------------------------------------------------------------------

    def wait_until(
        self, predicate: Callable[[Fleet], bool], timeout_s: float, *, wall_timeout_s: float | None = None
    ) -> bool:
        """Wait until ``predicate(fleet)`` holds; False after ``timeout_s`` of vehicle time (the
        SITL may run faster than real time) or ``wall_timeout_s`` (default 30 s + 3 x timeout).
        A predicate that raises KeyError (``fleet.cobot(3)`` before Cobot 3 was heard) is false."""
        return wait_on_vehicle_time(self._cond, self.fleet, predicate, timeout_s, wall_timeout_s)

    def wait_for_cobots(self, sysids: tuple[int, ...] = (1, 2), timeout_s: float = 10.0) -> bool:
        """Wait (wall time) until each Cobot sent a heartbeat."""
        return self.wait_until(
            lambda f: all(s in f.cobots and f.cobots[s].heartbeats > 0 for s in sysids),
            math.inf,
            wall_timeout_s=timeout_s,
        )

    def locked(self) -> threading.RLock:
        """Hold this while reading ``fleet`` from another thread for a consistent snapshot."""
        return self._lock

    @property
    def condition(self) -> threading.Condition:
        """The lock's condition: the I/O thread notifies it after its steps (at most every 2 ms)."""
        return self._cond
