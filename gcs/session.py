"""A running ground station: the link, the tlog, the recorder, and an I/O thread between them.

``GcsSession`` is what the console, mission files and the demo drive. Its I/O thread receives
datagrams, decodes them, writes each frame to the tlog, hands it to the recorder (fleet state and
rerun), sends the GCS heartbeat (1 Hz) and the setpoint streams, and wakes waiters. Every message the
GCS sends passes through the same path (decoded from its own bytes), so the tlog and the recording
hold both directions. Callers in other threads use ``command_long`` (COMMAND_LONG with MAVSDK's
retries: 0.5 s, 3 retries, IN_PROGRESS extends the wait), ``wait_until`` (on vehicle time) and
``start_stream``/``stop_stream``. Never call them from an event callback (the I/O thread).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

from .events import Event, Kind, Level
from .fleet import Fleet
from .frames import FrameDecoder
from .link import Address, UdpLink
from .names import command_name, result_name
from .signing import enable_signing
from .tlog import TlogWriter, wall_time_us
from .viewer import ViewerProcess
from .viz.recorder import TelemetryRecorder

GCS_SYSID = 255
GCS_COMPID = mavlink.MAV_COMP_ID_MISSIONPLANNER  # 190, as QGroundControl
NO_ACK = -1  # CommandResult.result when no COMMAND_ACK came after the last retry
LOCAL = -2  # refused by the GCS itself before anything was sent


@dataclass(frozen=True, slots=True)
class CommandResult:
    """What became of an operator command: accepted, or refused with the reason."""

    name: str
    target: str
    accepted: bool
    result: int  # MAV_RESULT, NO_ACK or LOCAL
    reason: str = ""
    attempts: int = 0
    elapsed_s: float = 0.0
    parts: tuple[CommandResult, ...] = field(default=())

    @property
    def result_name(self) -> str:
        if self.result == NO_ACK:
            return "NO_ACK"
        if self.result == LOCAL:
            return "REFUSED_LOCALLY"
        return result_name(self.result)

    def __bool__(self) -> bool:
        return self.accepted

    def __str__(self) -> str:
        text = f"{self.name} -> {self.target}: {self.result_name}"
        if self.reason:
            text += f" ({self.reason})"
        return text


def refused(name: str, target: str, reason: str) -> CommandResult:
    return CommandResult(name, target, False, LOCAL, reason)


class _Stream:
    __slots__ = ("build", "next_s", "period_s", "until_s")

    def __init__(self, period_s: float, build: Callable[[Any, float], Any], until_s: float) -> None:
        self.period_s = period_s
        self.build = build
        self.next_s = 0.0
        self.until_s = until_s


class GcsSession:
    """One ground station on one link. Use as a context manager, or ``start()``/``close()``."""

    def __init__(
        self,
        link: UdpLink,
        recorder: TelemetryRecorder,
        *,
        tlog: TlogWriter | None = None,
        decoder: FrameDecoder | None = None,
        gcs_sysid: int = GCS_SYSID,
        gcs_compid: int = GCS_COMPID,
        heartbeat_period_s: float = 1.0,
        ack_timeout_s: float = 0.5,
        retries: int = 3,
        signing_key: bytes | None = None,
    ) -> None:
        self.link = link
        self.recorder = recorder
        self.fleet: Fleet = recorder.fleet
        self.tlog = tlog
        self.decoder = decoder or FrameDecoder()
        if recorder.counters is None:
            recorder.counters = self.decoder.counters
        self.gcs_sysid = gcs_sysid
        self.gcs_compid = gcs_compid
        self.heartbeat_period_s = heartbeat_period_s
        self.ack_timeout_s = ack_timeout_s
        self.retries = retries
        self._codec: Any = new_codec(gcs_sysid, gcs_compid)
        if signing_key is not None:  # sign what we send; the decoder (given the key) checks what comes
            enable_signing(self._codec, signing_key, sign_outgoing=True)
        self._self_decoder = FrameDecoder()
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._thread: threading.Thread | None = None
        self._running = False
        self._streams: dict[str, _Stream] = {}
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
            self.recorder.flush()
            if self.tlog is not None:
                self.tlog.close()
        rec = self.recorder.rec
        try:
            rec.flush(timeout_sec=10.0)
        finally:
            rec.disconnect()
            self.link.close()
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
            now = time.monotonic()
            wait = min(wait, max(0.0, min(s.next_s for s in self._streams.values()) - now))
        datagrams = self.link.recv_all() if self.link.wait_readable(wait) else []
        now_us = wall_time_us()
        with self._lock:
            for data, addr in datagrams:
                self.ingest(data, now_us, addr)
            self._send_due(time.monotonic())
            self.recorder.tick(now_us * 1e-6)
            if self.tlog is not None:
                self.tlog.tick()
            self._cond.notify_all()

    def ingest(self, datagram: bytes, t_us: int, addr: Address | None = None) -> int:
        """Decode one datagram received at ``t_us`` (wall, us) and record each message (the hot
        path; the benchmark drives it too)."""
        t_wall_s = t_us * 1e-6
        msgs = self.decoder.decode(datagram)
        tlog = self.tlog
        handle = self.recorder.handle
        for msg in msgs:
            if addr is not None:
                self._peer_of[msg._header.srcSystem] = addr
            if tlog is not None:
                tlog.write(t_us, msg.get_msgbuf())
            handle(msg, t_wall_s)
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
        for key, st in list(self._streams.items()):
            if now >= st.until_s:
                del self._streams[key]
                continue
            if now >= st.next_s:
                st.next_s = max(st.next_s + st.period_s, now)
                msg = st.build(self._codec, now)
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
            peer = self._peer_of.get(target_sysid) if target_sysid else None
            sent = self.link.send(frame, peer) > 0
            now_us = wall_time_us()
            for m in self._self_decoder.decode(frame):
                if self.tlog is not None:
                    self.tlog.write(now_us, m.get_msgbuf())
                self.recorder.handle(m, now_us * 1e-6)
            return sent

    @property
    def codec(self) -> Any:
        """The encoder (``codec.xxx_encode(...)``) whose messages ``send`` accepts."""
        return self._codec

    def start_stream(
        self, key: str, rate_hz: float, build: Callable[[Any, float], Any], duration_s: float = math.inf
    ) -> None:
        """Send ``build(codec, now_monotonic_s)`` at ``rate_hz`` (replacing a stream of that key)."""
        with self._lock:
            self._streams[key] = _Stream(1.0 / rate_hz, build, time.monotonic() + duration_s)

    def stop_stream(self, key: str) -> bool:
        with self._lock:
            return self._streams.pop(key, None) is not None

    def streams(self) -> list[str]:
        with self._lock:
            return sorted(self._streams)

    def operator_event(self, kind: Kind, level: Level, text: str, sysid: int = 0) -> None:
        """Log an event that only the live GCS knows (in the recording, not derivable from the tlog)."""
        with self._lock:
            ev = Event(self.fleet.t_vehicle_s, wall_time_us() * 1e-6, sysid, kind, level, text)
            self.recorder.log_operator_event(ev)

    # -- commands ----------------------------------------------------------------------------

    def command(self, name: str, *args: Any, **kwargs: Any) -> CommandResult:
        """Run an operator command (``gcs.commands.COMMANDS``), e.g. ``command("takeoff", 1, alt_m=5)``,
        ``command("roll", "distance", 10.0, rate_rad_s=1.0)``; returns the ack or the refusal."""
        from .commands import execute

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

        return self._command(target_sysid, target_compid, command, build, name or command_name(command))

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

        return self._command(target_sysid, target_compid, command, build, name or command_name(command))

    def _command(
        self, target_sysid: int, target_compid: int, command: int, build: Callable[[int], Any], label: str
    ) -> CommandResult:
        """Send ``build(attempt)`` until its COMMAND_ACK comes: MAVSDK's 0.5 s, 3 retries; an
        IN_PROGRESS ack extends the wait; a refusal's reason is the target's STATUSTEXT."""
        target = f"{target_sysid}/{target_compid}"
        if not self.link.peers:
            return refused(label, target, "no system heard yet: nothing to send to")
        t_start = time.monotonic()
        with self._cond:
            first_ack = self.fleet.ack_count
            since_wall = time.time() - 0.05
            attempts = 0
            ack = None
            while attempts <= self.retries and ack is None:
                self.send(build(attempts), target_sysid)
                attempts += 1
                deadline = time.monotonic() + self.ack_timeout_s
                while True:
                    found = self._find_ack(first_ack, target_sysid, target_compid, command)
                    if found is not None and found.result == mavlink.MAV_RESULT_IN_PROGRESS:
                        first_ack = found.index + 1
                        deadline = time.monotonic() + 3.0 * self.ack_timeout_s
                        continue
                    if found is not None:
                        ack = found
                        break
                    remaining = deadline - time.monotonic()
                    if remaining <= 0:
                        break
                    self._cond.wait(remaining)
            elapsed = time.monotonic() - t_start
            if ack is None:
                res = CommandResult(
                    label,
                    target,
                    False,
                    NO_ACK,
                    f"no COMMAND_ACK after {attempts} attempts",
                    attempts,
                    elapsed,
                )
                self.operator_event(Kind.OPERATOR, Level.WARN, str(res), target_sysid)
                return res
            accepted = ack.result == mavlink.MAV_RESULT_ACCEPTED
            reason = ""
            if not accepted:
                self._cond.wait_for(lambda: self.texts_since(since_wall, target_sysid) != "", 0.15)
                reason = self.texts_since(since_wall, target_sysid)
            return CommandResult(label, target, accepted, ack.result, reason, attempts, elapsed)

    def _find_ack(self, first: int, sysid: int, compid: int, command: int) -> Any:
        for a in self.fleet.acks_since(first):
            if a.command != command or a.sysid != sysid:
                continue
            if compid and a.compid != compid:
                continue
            if a.target_system not in (0, self.gcs_sysid):
                continue
            return a
        return None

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
        wall_cap = wall_timeout_s if wall_timeout_s is not None else 30.0 + 3.0 * timeout_s
        w0 = time.monotonic()
        with self._cond:
            t0 = self.fleet.t_vehicle_s if self.fleet.t_vehicle_s > 0 else None
            while True:
                try:
                    if predicate(self.fleet):
                        return True
                except KeyError:
                    pass
                tv = self.fleet.t_vehicle_s
                if tv > 0 and (t0 is None or tv < t0):
                    t0 = tv  # first telemetry, or the vehicle clock restarted
                if t0 is not None and tv - t0 >= timeout_s:
                    return False
                if time.monotonic() - w0 >= wall_cap:
                    return False
                self._cond.wait(0.05)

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
