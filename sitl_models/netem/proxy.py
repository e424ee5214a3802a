"""The fault-injection link's I/O edge: a UDP proxy between a client and a target.

    client --(up)--> [listen socket | Impairment | target-side socket] --(up)--> target
    client <-(down)- [listen socket | Impairment | target-side socket] <-(down)- target

The client is whoever sends to the listening port (its last address gets the replies, as a
MAVLink ``udpin`` link answers); the target-side socket has its own ephemeral port, so the target
sees the proxy as its client. Nothing here decodes the datagrams.

:class:`ProxyLoop` is handed its two sockets and a clock; its selector loop (``run``) waits at
most ``max_wait_s`` (or until the next datagram is due), reads at most ``batch`` datagrams per
socket per pass, sends what is due and stops when its stop event is set (``request_stop`` also
wakes the selector). :class:`NetemProxy` opens the sockets and runs the loop in a thread for tests
and scripts.
"""

from __future__ import annotations

import contextlib
import math
import selectors
import socket
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from types import TracebackType

from .model import DirectionCounters, Impairment, Release
from .settings import Direction, NetemSettings, NetemSettingsError

Address = tuple[str, int]

_RECV_BUFFER_BYTES = 4 * 1024 * 1024
_MAX_DATAGRAM = 65535


def parse_address(text: str) -> Address:
    """``HOST:PORT`` (an IPv4 host or name; port 0..65535)."""
    host, sep, port_text = text.rpartition(":")
    if not sep or not host:
        raise NetemSettingsError(f"netem: address {text!r}: expected HOST:PORT")
    try:
        port = int(port_text)
    except ValueError:
        raise NetemSettingsError(f"netem: address {text!r}: port {port_text!r} is not a number") from None
    if not 0 <= port <= 65535:
        raise NetemSettingsError(f"netem: address {text!r}: port {port} out of range 0..65535")
    return host, port


@dataclass(frozen=True, slots=True)
class Delivery:
    """A datagram the proxy sent: its release and when it left (``sent_s``, the proxy's clock)."""

    release: Release
    sent_s: float

    @property
    def direction(self) -> Direction:
        return self.release.direction

    @property
    def index(self) -> int:
        return self.release.index


@dataclass(slots=True)
class ProxySockets:
    """The proxy's two sockets: ``client_side`` bound to the listening address, ``target_side``
    (any local port) sending to ``target``."""

    client_side: socket.socket
    target_side: socket.socket
    target: Address

    def close(self) -> None:
        self.client_side.close()
        self.target_side.close()


def open_sockets(listen: Address, target: Address) -> ProxySockets:
    """Bind the listening socket and open the target-side one (``OSError`` says why not)."""
    resolved = (socket.gethostbyname(target[0]), target[1])
    client_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    target_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for s in (client_side, target_side):
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RECV_BUFFER_BYTES)
            s.setblocking(False)
        client_side.bind(listen)
        target_side.bind(("127.0.0.1" if resolved[0].startswith("127.") else "0.0.0.0", 0))
    except OSError:
        client_side.close()
        target_side.close()
        raise
    return ProxySockets(client_side, target_side, resolved)


class ProxyLoop:
    """The selector loop over handed-in sockets; ``lock`` guards the model and the trace."""

    def __init__(
        self,
        sockets: ProxySockets,
        settings: NetemSettings,
        clock: Callable[[], float] = time.monotonic,
        *,
        trace_limit: int = 0,
        max_wait_s: float = 0.05,
        batch: int = 256,
        on_cut: Callable[[float, float, str], None] | None = None,
    ) -> None:
        self.sockets = sockets
        self.settings = settings
        self.clock = clock
        self.start_s = clock()
        self.model = Impairment(settings, self.start_s)
        self.client: Address | None = None  # the client's last address (down goes there)
        self.trace: deque[Delivery] = deque(maxlen=trace_limit) if trace_limit > 0 else deque(maxlen=0)
        self.max_wait_s = max_wait_s
        self.batch = batch
        self.lock = threading.Lock()
        self.stop_event = threading.Event()
        self.passes = 0
        self.traced = 0  # deliveries ever appended to the trace
        self._wake_w: socket.socket | None = None
        self._cut_requests: list[tuple[float, str]] = []
        self.on_cut = on_cut  # told (start s, end s, which) when a requested cut begins

    def request_stop(self) -> None:
        """Stop the loop (from any thread or a signal handler): set the event, wake the selector."""
        self.stop_event.set()
        self._wake()

    def _wake(self) -> None:
        w = self._wake_w
        if w is not None:
            with contextlib.suppress(OSError):
                w.send(b"x")

    def cut(self, seconds: float, which: str = "both") -> None:
        """Cut now (from another thread: this takes the lock the loop holds while it works)."""
        with self.lock:
            self.model.cut(self.clock(), seconds, which)

    def restore(self, which: str = "both") -> int:
        """End the cuts in force in ``which`` now (from another thread)."""
        with self.lock:
            return self.model.restore(self.clock(), which)

    def request_cut(self, seconds: float, which: str = "both") -> None:
        """Cut from the loop's own thread (a signal handler): applied at the start of the next pass."""
        self._cut_requests.append((seconds, which))
        self._wake()

    def counters(self) -> dict[Direction, DirectionCounters]:
        with self.lock:
            return self.model.snapshot()

    def deliveries(self) -> list[Delivery]:
        with self.lock:
            return list(self.trace)

    def deliveries_since(self, count: int) -> tuple[int, list[Delivery]]:
        """The deliveries after the first ``count`` ever traced (those still held), and the new count."""
        with self.lock:
            trace, total = self.trace, self.traced
            k = min(len(trace), max(0, total - count))
            n = len(trace)
            return total, [trace[i] for i in range(n - k, n)]

    def run(self, duration_s: float | None = None) -> None:
        """Forward until the stop event is set (or ``duration_s`` of the clock has passed)."""
        end_s = math.inf if duration_s is None else self.clock() + duration_s
        wake_r, wake_w = socket.socketpair()
        wake_r.setblocking(False)
        wake_w.setblocking(False)
        self._wake_w = wake_w
        sel = selectors.DefaultSelector()
        try:
            sel.register(self.sockets.client_side, selectors.EVENT_READ, Direction.UP)
            sel.register(self.sockets.target_side, selectors.EVENT_READ, Direction.DOWN)
            sel.register(wake_r, selectors.EVENT_READ, None)
            while not self.stop_event.is_set():
                now = self.clock()
                if now >= end_s:
                    break
                timeout = min(self.max_wait_s, end_s - now)
                with self.lock:
                    nxt = self.model.next_due_s()
                if nxt is not None:
                    timeout = min(timeout, nxt - now)
                ready = sel.select(max(0.0, timeout))
                with self.lock:
                    while self._cut_requests:
                        seconds, which = self._cut_requests.pop(0)
                        t = self.clock()
                        self.model.cut(t, seconds, which)
                        if self.on_cut is not None:
                            self.on_cut(t - self.start_s, t - self.start_s + seconds, which)
                    for key, _ in ready:
                        if key.data is None:
                            _drain(wake_r)
                        else:
                            self._receive(key.data)
                    self._send_due()
                self.passes += 1
        finally:
            self._wake_w = None
            sel.close()
            wake_r.close()
            wake_w.close()

    def _receive(self, direction: Direction) -> None:
        s = self.sockets
        sock = s.client_side if direction is Direction.UP else s.target_side
        c = self.model.counters[direction]
        for _ in range(self.batch):
            try:
                data, addr = sock.recvfrom(_MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                c.recv_errors += 1
                continue
            now = self.clock()
            if direction is Direction.UP:
                self.client = (str(addr[0]), int(addr[1]))
            elif self.client is None:
                c.received += 1
                c.no_client += 1
                continue
            self.model.admit(direction, data, now)

    def _send_due(self) -> None:
        s = self.sockets
        for r in self.model.due(self.clock()):
            up = r.direction is Direction.UP
            sock = s.target_side if up else s.client_side
            addr = s.target if up else self.client
            if addr is None:  # not reached: down is admitted only once a client was heard
                self.model.counters[r.direction].no_client += 1
                continue
            try:
                sock.sendto(r.data, addr)
            except OSError:
                self.model.counters[r.direction].send_errors += 1
                continue
            if self.trace.maxlen:
                self.trace.append(Delivery(r, self.clock()))
                self.traced += 1


def _drain(sock: socket.socket) -> None:
    try:
        while sock.recv(4096):
            pass
    except (BlockingIOError, InterruptedError):
        pass


class NetemProxy:
    """A fault-injection link in a thread: ``with NetemProxy(target, settings) as p: ...``.

    ``p.address`` is where clients send (``listen``, port 0: a free one); ``p.cut(seconds, which)``
    cuts now, ``p.restore(which)`` ends the cuts in force; ``p.counters`` are the counters per
    direction (a snapshot); ``p.deliveries()`` the last ``trace_limit`` datagrams sent, with their
    times on ``p.now_s()``'s clock.
    """

    def __init__(
        self,
        target: Address,
        settings: NetemSettings | None = None,
        listen: Address = ("127.0.0.1", 0),
        *,
        trace_limit: int = 0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.target = target
        self.settings = settings or NetemSettings()
        self.listen = listen
        self.trace_limit = trace_limit
        self.clock = clock
        self._loop: ProxyLoop | None = None
        self._thread: threading.Thread | None = None
        self._error: BaseException | None = None

    def start(self) -> NetemProxy:
        sockets = open_sockets(self.listen, self.target)
        self._loop = ProxyLoop(sockets, self.settings, self.clock, trace_limit=self.trace_limit)
        self._thread = threading.Thread(target=self._run, name="netem-proxy", daemon=True)
        self._thread.start()
        return self

    def _run(self) -> None:
        assert self._loop is not None
        try:
            self._loop.run()
        except BaseException as exc:  # re-raised by stop() in the caller's thread
            self._error = exc

    def stop(self) -> None:
        loop, thread = self._loop, self._thread
        if loop is None or thread is None:
            return
        loop.request_stop()
        thread.join(10.0)
        loop.sockets.close()
        self._thread = None
        if self._error is not None:
            raise RuntimeError(f"netem proxy loop failed: {self._error!r}") from self._error

    def __enter__(self) -> NetemProxy:
        return self.start()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.stop()

    @property
    def loop(self) -> ProxyLoop:
        if self._loop is None:
            raise RuntimeError("netem proxy not started (use start() or a with block)")
        return self._loop

    @property
    def address(self) -> Address:
        """The listening address (the port the OS chose for port 0)."""
        host, port = self.loop.sockets.client_side.getsockname()[:2]
        return str(host), int(port)

    @property
    def target_side_address(self) -> Address:
        """The address the target sees the proxy's datagrams come from."""
        host, port = self.loop.sockets.target_side.getsockname()[:2]
        return str(host), int(port)

    @property
    def counters(self) -> dict[Direction, DirectionCounters]:
        return self.loop.counters()

    def cut(self, seconds: float, which: str = "both") -> None:
        """Cut ``which`` (up, down, both) for ``seconds`` of the proxy's clock, from now."""
        self.loop.cut(seconds, which)

    def restore(self, which: str = "both") -> int:
        """End now the cuts in force in ``which``; how many were ended."""
        return self.loop.restore(which)

    def now_s(self) -> float:
        return self.clock()

    def deliveries(self) -> list[Delivery]:
        return self.loop.deliveries()

    def deliveries_since(self, count: int) -> tuple[int, list[Delivery]]:
        """New deliveries since a previous call returned ``count`` (start with 0): (count, new)."""
        return self.loop.deliveries_since(count)
