"""The GCS's UDP endpoint: ``udpin`` (bind and listen, as QGroundControl on 14550) or ``udpout``.

A link is handed to ``GcsSession``; nothing here decodes MAVLink. Replies go to the address each
system was last heard from, so one endpoint serves a companion that forwards both Cobots and
vehicles that send to 14550 directly. A sender becomes a peer (``add_peer``: broadcasts and the
heartbeat go to every peer) only once the session accepted a frame of it.
"""

from __future__ import annotations

import select
import socket
from dataclasses import dataclass

Address = tuple[str, int]

_RECV_BUFFER_BYTES = 4 * 1024 * 1024
_MAX_DATAGRAM = 65535


class LinkError(ValueError):
    """A connection string that cannot be used; the message shows the accepted forms."""


@dataclass(frozen=True, slots=True)
class Endpoint:
    mode: str  # "udpin" or "udpout"
    host: str
    port: int


def parse_endpoint(text: str) -> Endpoint:
    """``udpin:HOST:PORT`` / ``udpout:HOST:PORT`` (``udp:`` means udpin, as in pymavlink)."""
    parts = text.split(":")
    if len(parts) != 3 or parts[0] not in ("udpin", "udpout", "udp"):
        raise LinkError(f"connection {text!r}: expected udpin:HOST:PORT or udpout:HOST:PORT")
    mode = "udpin" if parts[0] == "udp" else parts[0]
    try:
        port = int(parts[2])
    except ValueError:
        raise LinkError(f"connection {text!r}: port {parts[2]!r} is not a number") from None
    if not 0 <= port <= 65535:
        raise LinkError(f"connection {text!r}: port {port} out of range")
    return Endpoint(mode, parts[1] or "0.0.0.0", port)


class UdpLink:
    """A UDP socket, either bound (udpin) or with a default destination (udpout)."""

    def __init__(self, sock: socket.socket, default_peer: Address | None = None) -> None:
        self._sock = sock
        self._sock.setblocking(False)
        self.default_peer = default_peer
        self.peers: list[Address] = [default_peer] if default_peer else []
        self.datagrams_in = 0
        self.datagrams_out = 0
        self.send_errors = 0

    @property
    def local_address(self) -> Address:
        host, port = self._sock.getsockname()[:2]
        return str(host), int(port)

    def fileno(self) -> int:
        return self._sock.fileno()

    def wait_readable(self, timeout_s: float) -> bool:
        r, _, _ = select.select([self._sock], [], [], max(0.0, timeout_s))
        return bool(r)

    def recv_all(self, limit: int = 512) -> list[tuple[bytes, Address]]:
        """Every datagram waiting now (up to ``limit``), without blocking."""
        out: list[tuple[bytes, Address]] = []
        sock = self._sock
        for _ in range(limit):
            try:
                data, addr = sock.recvfrom(_MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except ConnectionRefusedError:  # an ICMP error for an earlier send (udpout)
                continue
            out.append((data, (str(addr[0]), int(addr[1]))))
        self.datagrams_in += len(out)
        return out

    def add_peer(self, peer: Address) -> None:
        """Send to ``peer`` too from now on (the session calls it for a sender of accepted frames:
        junk, unsigned or forged datagrams never make their source a peer)."""
        if peer not in self.peers:
            self.peers.append(peer)

    def send(self, data: bytes, peer: Address | None = None) -> int:
        """Send to ``peer``, else to every known peer; returns how many datagrams left."""
        targets = [peer] if peer else self.peers
        sent = 0
        for addr in targets:
            try:
                self._sock.sendto(data, addr)
                sent += 1
            except OSError:
                self.send_errors += 1
        self.datagrams_out += sent
        return sent

    def close(self) -> None:
        self._sock.close()


def open_link(text: str) -> UdpLink:
    """Open the endpoint a connection string names (the CLI's ``--connect``)."""
    ep = parse_endpoint(text)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RECV_BUFFER_BYTES)
    if ep.mode == "udpin":
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((ep.host, ep.port))
        except OSError as exc:
            sock.close()
            raise LinkError(f"cannot listen on udp {ep.host}:{ep.port}: {exc.strerror}") from exc
        return UdpLink(sock)
    sock.bind(("0.0.0.0", 0))
    return UdpLink(sock, default_peer=(socket.gethostbyname(ep.host), ep.port))
