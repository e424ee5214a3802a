"""MAVLink endpoints as pymavlink spells them: ``udpin:HOST:PORT``, ``udpout:HOST:PORT``, serial.

* ``udpin:0.0.0.0:14540`` (also ``udp:``) binds and listens; replies go to the address the last
  datagram came from (pymavlink's semantics). Before any datagram, sends are dropped and counted.
* ``udpout:127.0.0.1:14550`` sends to a fixed address and receives on the same socket.
* ``/dev/ttyAMA0,921600`` (or ``serial:/dev/ttyAMA0:921600``) opens a tty raw at that baud rate
  (POSIX termios; a pty works the same way, which is how the tests exercise it).

Links are opened by :func:`open_link` (the only place a socket or a tty is opened) and handed to
the companion; their constructors take an open socket or file descriptor. Reads are non-blocking
and return checked :class:`~companion.bridge.framing.Frame` objects; a link never raises on bad input.

``send`` sends one frame now; ``queue`` keeps frames for one datagram that ``flush`` sends (the
companion queues what a pass of its loop sends on a link and flushes it at the end: one
``sendto`` for a tick's frames instead of one per frame, as PX4's MAVLink module packs a UDP
datagram). A datagram holds at most ``DATAGRAM_MAX_BYTES`` (one 1500-byte Ethernet frame, no IP
fragmentation); a frame that would overflow it flushes what is queued first. A serial link
writes queued frames at once (a byte stream has no datagrams).

A link with ``signing`` (a :class:`mavlink_dialect.signing.LinkSigning`) signs every frame it
sends (a forwarded frame is re-signed with this link's key, link id and timestamp) and returns
only the frames its policy accepts; the others are counted in ``signing.stats`` by reason. A
``udpin`` link learns its peer only from a datagram holding a frame it accepted (signed, or
unsigned where unsigned traffic is accepted), so junk or forged datagrams cannot divert the
motor commands.
"""

from __future__ import annotations

import contextlib
import errno
import os
import socket
import termios
import tty
from dataclasses import dataclass
from typing import Protocol

from mavlink_dialect.signing import LinkSigning, Verdict

from .framing import Frame, FrameSplitter

SOCKET_BUFFER_BYTES = 4 * 1024 * 1024
MAX_DATAGRAM = 65535
DATAGRAM_MAX_BYTES = 1472  # 1500-byte Ethernet MTU - IPv4 (20) - UDP (8) headers
SERIAL_PENDING_LIMIT = 64 * 1024
DEFAULT_BAUD = 921600
_SO_RCVBUFFORCE = int(getattr(socket, "SO_RCVBUFFORCE", 33))  # Linux values where Python lacks them
_SO_SNDBUFFORCE = int(getattr(socket, "SO_SNDBUFFORCE", 32))


class LinkError(ValueError):
    """A link specification that cannot be opened; the message names it."""


@dataclass(slots=True)
class LinkStats:
    rx_packets: int = 0
    rx_bytes: int = 0
    tx_frames: int = 0
    tx_bytes: int = 0
    tx_dropped: int = 0  # no peer yet, socket full, or serial buffer overflow
    rx_errors: int = 0
    rx_dropped: int = 0  # datagrams read and dropped unparsed (over the per-pass cap of a flood)

    def as_dict(self) -> dict[str, int]:
        return {
            "rx_packets": self.rx_packets,
            "rx_bytes": self.rx_bytes,
            "tx_frames": self.tx_frames,
            "tx_bytes": self.tx_bytes,
            "tx_dropped": self.tx_dropped,
            "rx_errors": self.rx_errors,
            "rx_dropped": self.rx_dropped,
        }


class Link(Protocol):
    """What the companion needs from an endpoint."""

    name: str
    spec: str
    stats: LinkStats
    splitter: FrameSplitter
    signing: LinkSigning | None

    def fileno(self) -> int: ...

    def read_frames(self, max_packets: int = 256) -> list[Frame]:
        """All frames that can be read now without blocking (at most ``max_packets`` reads)."""

    def discard(self, max_packets: int) -> int:
        """Read and drop (counted, unparsed) what is waiting, at most ``max_packets`` reads."""

    def send(self, raw: bytes) -> bool:
        """Send one frame now; False (and counted) if it had to be dropped."""

    def queue(self, raw: bytes) -> bool:
        """Keep one frame for the next :meth:`flush`; False (and counted) if it had to be dropped."""

    def flush(self) -> bool:
        """Send what :meth:`queue` kept (one datagram per ``DATAGRAM_MAX_BYTES``); False if dropped."""

    def close(self) -> None: ...


class UdpLink:
    """A UDP endpoint on an open, non-blocking socket. ``remote`` None: learn the peer (udpin)."""

    def __init__(
        self,
        sock: socket.socket,
        name: str,
        spec: str,
        remote: tuple[str, int] | None,
        signing: LinkSigning | None = None,
    ) -> None:
        self.sock = sock
        self.name = name
        self.spec = spec
        self.remote = remote
        self.learn_peer = remote is None
        self.stats = LinkStats()
        self.splitter = FrameSplitter()
        self.signing = signing
        self._scratch = bytearray(MAX_DATAGRAM)
        self._queued: list[bytes] = []
        self._queued_bytes = 0

    def fileno(self) -> int:
        return self.sock.fileno()

    @property
    def local_address(self) -> tuple[str, int]:
        addr = self.sock.getsockname()
        return (str(addr[0]), int(addr[1]))

    def read_frames(self, max_packets: int = 256) -> list[Frame]:
        out: list[Frame] = []
        stats = self.stats
        split = self.splitter.split
        for _ in range(max_packets):
            try:
                data, addr = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                # ECONNREFUSED after a send to a closed port (udpout): not our input's fault.
                stats.rx_errors += 1
                break
            stats.rx_packets += 1
            stats.rx_bytes += len(data)
            frames = split(data)
            if self.signing is not None:
                frames, peer = authenticated(self.signing, frames)
            else:
                peer = bool(frames)
            if peer and self.learn_peer:
                self.remote = addr
            out.extend(frames)
        return out

    def discard(self, max_packets: int) -> int:
        n = 0
        scratch = self._scratch
        for _ in range(max_packets):
            try:
                self.sock.recv_into(scratch)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.stats.rx_errors += 1
                break
            n += 1
        self.stats.rx_dropped += n
        return n

    def send(self, raw: bytes) -> bool:
        self.flush()  # what was queued leaves first
        return self.queue(raw) and self.flush()

    def queue(self, raw: bytes) -> bool:
        if self.remote is None:
            self.stats.tx_dropped += 1
            return False
        if self.signing is not None:
            signed = self.signing.sign(raw)
            if signed is None:
                self.stats.tx_dropped += 1
                return False
            raw = signed
        if self._queued and self._queued_bytes + len(raw) > DATAGRAM_MAX_BYTES:
            self.flush()
        self._queued.append(raw)
        self._queued_bytes += len(raw)
        return True

    def flush(self) -> bool:
        frames = self._queued
        if not frames:
            return True
        data = frames[0] if len(frames) == 1 else b"".join(frames)
        self._queued = []
        self._queued_bytes = 0
        remote = self.remote  # set: queue() takes nothing before there is a peer
        try:
            if remote is None:
                raise OSError("no peer")
            self.sock.sendto(data, remote)
        except OSError:
            self.stats.tx_dropped += len(frames)
            return False
        self.stats.tx_frames += len(frames)
        self.stats.tx_bytes += len(data)
        return True

    def close(self) -> None:
        self.sock.close()


class SerialLink:
    """A byte-stream endpoint (tty or pty) on an open, non-blocking file descriptor."""

    def __init__(self, fd: int, name: str, spec: str, signing: LinkSigning | None = None) -> None:
        self.fd = fd
        self.name = name
        self.spec = spec
        self.stats = LinkStats()
        self.splitter = FrameSplitter()
        self.signing = signing
        self._pending = bytearray()

    def fileno(self) -> int:
        return self.fd

    def read_frames(self, max_packets: int = 256) -> list[Frame]:
        out: list[Frame] = []
        for _ in range(max_packets):
            try:
                data = os.read(self.fd, 4096)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:
                if exc.errno == errno.EIO:  # pty whose other side is closed
                    self.stats.rx_errors += 1
                    break
                raise
            if not data:
                break
            self.stats.rx_packets += 1
            self.stats.rx_bytes += len(data)
            frames = self.splitter.feed(data)
            if self.signing is not None:
                frames = authenticated(self.signing, frames)[0]
            out.extend(frames)
        self.flush()
        return out

    def discard(self, max_packets: int) -> int:
        """Nothing: a byte stream cannot drop whole frames, and its baud rate bounds a flood."""
        return 0

    def flush(self) -> bool:
        """Write what is pending as far as the tty takes it now; False if a write error dropped it."""
        while self._pending:
            try:
                n = os.write(self.fd, self._pending)
            except (BlockingIOError, InterruptedError):
                return True
            except OSError:
                self.stats.tx_dropped += 1
                self._pending.clear()
                return False
            del self._pending[:n]
        return True

    def queue(self, raw: bytes) -> bool:
        return self.send(raw)  # a byte stream: written at once, as far as the tty takes it

    def send(self, raw: bytes) -> bool:
        if self.signing is not None:
            signed = self.signing.sign(raw)
            if signed is None:
                self.stats.tx_dropped += 1
                return False
            raw = signed
        if len(self._pending) + len(raw) > SERIAL_PENDING_LIMIT:
            self.flush()
            if len(self._pending) + len(raw) > SERIAL_PENDING_LIMIT:
                self.stats.tx_dropped += 1
                return False
        self._pending += raw
        self.stats.tx_frames += 1
        self.stats.tx_bytes += len(raw)
        self.flush()
        return True

    def close(self) -> None:
        with contextlib.suppress(OSError):
            os.close(self.fd)


def authenticated(signing: LinkSigning, frames: list[Frame]) -> tuple[list[Frame], bool]:
    """The frames ``signing`` accepts, and whether one may make their sender our peer."""
    check = signing.check
    good: list[Frame] = []
    peer = False
    for f in frames:
        v = check(f.raw)
        if v:
            good.append(f)
            if v >= Verdict.UNSIGNED:
                peer = True
    return good, peer


def _host_port(spec: str, rest: str) -> tuple[str, int]:
    host, sep, port = rest.rpartition(":")
    if not sep or not port.isdigit():
        raise LinkError(f"link {spec!r}: expected HOST:PORT after the scheme")
    return (host or "0.0.0.0", int(port))


def _udp_socket() -> socket.socket:
    """A non-blocking UDP socket with 4 MiB buffers, so that a burst (or a scheduling stall of the
    companion) is absorbed instead of dropped. The *FORCE options pass net.core.rmem_max/wmem_max
    where allowed (root, CAP_NET_ADMIN); otherwise the kernel caps the plain request."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    for force, plain in ((_SO_RCVBUFFORCE, socket.SO_RCVBUF), (_SO_SNDBUFFORCE, socket.SO_SNDBUF)):
        try:
            sock.setsockopt(socket.SOL_SOCKET, force, SOCKET_BUFFER_BYTES)
        except OSError:
            with contextlib.suppress(OSError):
                sock.setsockopt(socket.SOL_SOCKET, plain, SOCKET_BUFFER_BYTES)
    sock.setblocking(False)
    return sock


def _baud_constant(baud: int) -> int:
    const = getattr(termios, f"B{baud}", None)
    if not isinstance(const, int):
        raise LinkError(f"baud rate {baud} is not supported by termios")
    return const


def open_serial(path: str, baud: int, name: str, spec: str, signing: LinkSigning | None = None) -> SerialLink:
    try:
        fd = os.open(path, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError as exc:
        raise LinkError(f"link {spec!r}: cannot open {path}: {exc.strerror}") from exc
    try:
        tty.setraw(fd)
        attrs = termios.tcgetattr(fd)
        speed = _baud_constant(baud)
        attrs[4] = attrs[5] = speed
        attrs[2] |= termios.CLOCAL | termios.CREAD
        termios.tcsetattr(fd, termios.TCSANOW, attrs)
    except (termios.error, LinkError) as exc:
        os.close(fd)
        raise LinkError(f"link {spec!r}: cannot configure {path}: {exc}") from exc
    return SerialLink(fd, name, spec, signing)


def open_link(spec: str, name: str, signing: LinkSigning | None = None) -> UdpLink | SerialLink:
    """Open the endpoint ``spec`` (pymavlink connection-string syntax) for the link ``name``."""
    if spec.startswith(("udpin:", "udp:")):
        addr = _host_port(spec, spec.split(":", 1)[1])
        sock = _udp_socket()
        try:
            sock.bind(addr)
        except OSError as exc:
            sock.close()
            raise LinkError(f"link {name} {spec!r}: cannot bind {addr}: {exc.strerror}") from exc
        return UdpLink(sock, name, spec, None, signing)
    if spec.startswith("udpout:"):
        addr = _host_port(spec, spec.split(":", 1)[1])
        sock = _udp_socket()
        sock.bind(("0.0.0.0", 0))
        return UdpLink(sock, name, spec, addr, signing)
    if spec.startswith("serial:"):
        path, _, baud = spec[len("serial:") :].rpartition(":")
        if not path:
            path, baud = baud, str(DEFAULT_BAUD)
        if not baud.isdigit():
            raise LinkError(f"link {spec!r}: baud rate must be a number")
        return open_serial(path, int(baud), name, spec, signing)
    if spec.startswith("/") or spec.startswith("COM"):
        path, _, baud = spec.partition(",")
        baud = baud or str(DEFAULT_BAUD)
        if not baud.isdigit():
            raise LinkError(f"link {spec!r}: baud rate must be a number")
        return open_serial(path, int(baud), name, spec, signing)
    raise LinkError(
        f"link {name} {spec!r}: unknown scheme; use udpin:HOST:PORT, udpout:HOST:PORT or /dev/tty...,BAUD"
    )
