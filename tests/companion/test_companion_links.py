"""Links on real sockets and a real pty; the router's forwarding rules through real UDP."""

from __future__ import annotations

import os
import select
import socket
import time

import pytest

from companion.bridge.framing import FrameSplitter
from companion.bridge.links import DATAGRAM_MAX_BYTES, LinkError, SerialLink, UdpLink, open_link
from companion.bridge.router import Router
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning, SigningState, Verdict

VEH1 = new_codec(1, 1)
VEH2 = new_codec(2, 1)
GCS = new_codec(255, 190)


def _udp_peer() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    s.settimeout(2.0)
    return s


def _port(s: socket.socket) -> int:
    return int(s.getsockname()[1])


def _read_until(link: UdpLink | SerialLink, n: int, timeout_s: float = 2.0) -> list[object]:
    frames: list[object] = []
    end = time.monotonic() + timeout_s
    while len(frames) < n and time.monotonic() < end:
        select.select([link.fileno()], [], [], 0.05)
        frames += link.read_frames()
    return frames


def _recv_frames(sock: socket.socket, n: int, timeout_s: float = 2.0) -> list[object]:
    sp = FrameSplitter()
    out: list[object] = []
    sock.settimeout(timeout_s)
    while len(out) < n:
        data, _ = sock.recvfrom(65535)
        out += sp.split(data)
    return out


def _no_more(sock: socket.socket, wait_s: float = 0.15) -> bool:
    sock.settimeout(wait_s)
    try:
        sock.recvfrom(65535)
    except TimeoutError:
        return True
    return False


def _hb(mav: object) -> bytes:
    return bytes(mav.heartbeat_encode(2, 12, 0, 0, 4).pack(mav))  # type: ignore[attr-defined]


def test_udpin_learns_its_peer_and_udpout_sends_to_its_address() -> None:
    link = open_link("udpin:127.0.0.1:0", "in")
    assert isinstance(link, UdpLink)
    peer = _udp_peer()
    assert not link.send(_hb(VEH1))  # no peer yet: dropped and counted
    assert link.stats.tx_dropped == 1
    peer.sendto(_hb(VEH1), link.local_address)
    frames = _read_until(link, 1)
    assert len(frames) == 1
    assert link.send(_hb(GCS))
    assert _recv_frames(peer, 1)[0].sysid == 255  # type: ignore[attr-defined]

    out = open_link(f"udpout:127.0.0.1:{_port(peer)}", "out")
    assert out.send(_hb(GCS))
    assert _recv_frames(peer, 1)[0].sysid == 255  # type: ignore[attr-defined]
    assert isinstance(out, UdpLink)
    peer.sendto(_hb(VEH2), ("127.0.0.1", out.local_address[1]))
    assert len(_read_until(out, 1)) == 1
    for x in (link, out):
        x.close()
    peer.close()


def test_queued_frames_leave_in_one_datagram_in_order_and_within_the_mtu() -> None:
    peer = _udp_peer()
    out = open_link(f"udpout:127.0.0.1:{_port(peer)}", "out")
    frames = [bytes(VEH1.attitude_encode(k, 0, 0, 0, 0, 0, 0).pack(VEH1)) for k in range(3)]
    assert all(out.queue(f) for f in frames)
    assert _no_more(peer, 0.05)  # nothing leaves before the flush
    assert out.flush()
    data, _ = peer.recvfrom(65535)
    assert data == b"".join(frames)
    assert out.flush()  # nothing queued: nothing sent
    assert _no_more(peer, 0.05)
    # send() lets what was queued go first, then its frame, each datagram in order.
    assert out.queue(frames[0])
    assert out.send(frames[1])
    assert [peer.recvfrom(65535)[0] for _ in range(2)] == [frames[0], frames[1]]
    # A queue longer than one datagram holds is split on frame boundaries.
    many = [bytes(VEH1.attitude_encode(k, 0, 0, 0, 0, 0, 0).pack(VEH1)) for k in range(100)]
    for f in many:
        assert out.queue(f)
    assert out.flush()
    got: list[bytes] = []
    while sum(len(g) for g in got) < sum(len(f) for f in many):
        got.append(peer.recvfrom(65535)[0])
    assert all(len(g) <= DATAGRAM_MAX_BYTES for g in got)
    assert len(got) == -(-sum(len(f) for f in many) // (DATAGRAM_MAX_BYTES // len(many[0]) * len(many[0])))
    assert b"".join(got) == b"".join(many)
    assert out.stats.tx_frames == 3 + 2 + 100
    # No peer yet (udpin): a queued frame is dropped at once and counted.
    lonely = open_link("udpin:127.0.0.1:0", "in")
    assert not lonely.queue(frames[0])
    assert lonely.flush()
    assert lonely.stats.tx_dropped == 1
    for x in (out, lonely):
        x.close()
    peer.close()


def test_bad_specs_are_clear_errors() -> None:
    with pytest.raises(LinkError, match="unknown scheme"):
        open_link("tcp:127.0.0.1:5760", "x")
    with pytest.raises(LinkError, match="HOST:PORT"):
        open_link("udpin:nowhere", "x")
    with pytest.raises(LinkError, match="cannot open"):
        open_link("/dev/does-not-exist,921600", "x")
    with pytest.raises(LinkError, match="baud"):
        open_link("/dev/null,fast", "x")


def test_serial_link_through_a_pty_pair() -> None:
    master, slave = os.openpty()
    name = os.ttyname(slave)
    link = open_link(f"{name},921600", "serial")
    assert isinstance(link, SerialLink)
    try:
        # Vehicle side writes frames with junk and splits across writes; the link reassembles.
        stream = b"\x00\x01" + _hb(VEH1) + _hb(VEH1)
        os.write(master, stream[:7])
        time.sleep(0.02)
        os.write(master, stream[7:])
        frames = _read_until(link, 2)
        assert [f.sysid for f in frames] == [1, 1]  # type: ignore[attr-defined]
        assert link.splitter.stats.junk_bytes == 2
        # And the other direction.
        assert link.send(_hb(GCS))
        r, _, _ = select.select([master], [], [], 2.0)
        assert r
        got = FrameSplitter().feed(os.read(master, 4096))
        assert got[0].sysid == 255
    finally:
        link.close()
        os.close(master)
        os.close(slave)


def _router_rig(
    gcs_signing: LinkSigning | None = None,
) -> tuple[Router, list[UdpLink], UdpLink, list[socket.socket], socket.socket]:
    gcs_sock = _udp_peer()
    c0 = open_link("udpin:127.0.0.1:0", "cobot0")
    c1 = open_link("udpin:127.0.0.1:0", "cobot1")
    g = open_link(f"udpout:127.0.0.1:{_port(gcs_sock)}", "gcs", gcs_signing)
    assert isinstance(c0, UdpLink)
    assert isinstance(c1, UdpLink)
    assert isinstance(g, UdpLink)
    v1, v2 = _udp_peer(), _udp_peer()
    router = Router([c0, c1], g, 191, (1, 2))
    # Vehicles announce themselves so that the udpin links learn where they are.
    v1.sendto(_hb(VEH1), c0.local_address)
    v2.sendto(_hb(VEH2), c1.local_address)
    for i, link in enumerate((c0, c1)):
        for f in _read_until(link, 1):
            router.from_cobot(i, f)  # type: ignore[arg-type]
    router.flush()
    assert len(_recv_frames(gcs_sock, 2)) == 2
    return router, [c0, c1], g, [v1, v2], gcs_sock


def _pump_gcs(router: Router, g: UdpLink, n: int) -> list[bool]:
    handled = [router.from_gcs(f) for f in _read_until(g, n)]  # type: ignore[arg-type]
    router.flush()
    return handled


def test_router_forwards_by_target_through_udp() -> None:
    router, cobots, g, (v1, v2), gcs_sock = _router_rig()
    gaddr = ("127.0.0.1", g.local_address[1])
    # GCS -> targeted at Cobot 2 only.
    gcs_sock.sendto(bytes(GCS.command_long_encode(2, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(GCS)), gaddr)
    assert _pump_gcs(router, g, 1) == [False]
    assert _recv_frames(v2, 1)[0].target_system == 2  # type: ignore[attr-defined]
    assert _no_more(v1)
    # GCS broadcast (HEARTBEAT has no target) -> both Cobots and the companion.
    gcs_sock.sendto(_hb(GCS), gaddr)
    assert _pump_gcs(router, g, 1) == [True]
    assert len(_recv_frames(v1, 1)) == 1
    assert len(_recv_frames(v2, 1)) == 1
    # GCS -> the companion's sysid: handled locally, not forwarded.
    gcs_sock.sendto(bytes(GCS.command_long_encode(191, 191, 46101, 0, 0, 0, 0, 0, 0, 0, 0).pack(GCS)), gaddr)
    assert _pump_gcs(router, g, 1) == [True]
    assert _no_more(v1)
    assert _no_more(v2)
    # Unknown target -> dropped and counted.
    gcs_sock.sendto(bytes(GCS.command_long_encode(77, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(GCS)), gaddr)
    assert _pump_gcs(router, g, 1) == [False]
    assert router.stats.no_route == 1
    # Vehicle -> GCS; an ack targeted at the companion stays local; TIMESYNC is answered locally.
    v1.sendto(bytes(VEH1.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(VEH1)), cobots[0].local_address)
    v1.sendto(bytes(VEH1.command_ack_encode(400, 0, 0, 0, 191, 191).pack(VEH1)), cobots[0].local_address)
    v1.sendto(bytes(VEH1.timesync_encode(0, 123).pack(VEH1)), cobots[0].local_address)
    frames = _read_until(cobots[0], 3)
    assert all(router.from_cobot(0, f) for f in frames)  # type: ignore[arg-type]
    router.flush()
    got = _recv_frames(gcs_sock, 1)
    assert [f.msgid for f in got] == [30]  # type: ignore[attr-defined]
    assert _no_more(gcs_sock)
    assert router.stats.local_only == 3  # the command to 191, the ack, the TIMESYNC
    for s in (v1, v2, gcs_sock):
        s.close()


def test_malformed_frames_are_counted_not_forwarded() -> None:
    router, cobots, _g, (v1, _v2), gcs_sock = _router_rig()
    bad = bytearray(bytes(VEH1.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(VEH1)))
    bad[12] ^= 0x55
    v1.sendto(bytes(bad), cobots[0].local_address)
    v1.sendto(b"\xfd\xff\x00garbage", cobots[0].local_address)
    v1.sendto(os.urandom(300).replace(b"\xfd", b"").replace(b"\xfe", b""), cobots[0].local_address)
    v1.sendto(bytes(VEH1.attitude_encode(2, 0, 0, 0, 0, 0, 0).pack(VEH1)), cobots[0].local_address)
    frames = _read_until(cobots[0], 1)
    for f in frames:
        router.from_cobot(0, f)  # type: ignore[arg-type]
    router.flush()
    assert len(_recv_frames(gcs_sock, 1)) == 1
    assert _no_more(gcs_sock)
    st = cobots[0].splitter.stats
    assert st.bad_crc == 1
    assert st.truncated == 1
    assert st.junk_bytes >= 290


def test_signed_gcs_link() -> None:
    key = os.urandom(32)
    signing = LinkSigning(key, 2, SigningState(), name="gcs")
    router, cobots, g, (v1, v2), gcs_sock = _router_rig(signing)
    gaddr = ("127.0.0.1", g.local_address[1])
    gcs_signer = LinkSigning(key, 3, SigningState())
    cmd = bytes(GCS.command_long_encode(2, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(GCS))
    signed = gcs_signer.sign(cmd)
    assert signed is not None
    gcs_sock.sendto(cmd, gaddr)  # unsigned: dropped
    gcs_sock.sendto(signed, gaddr)  # signed: forwarded
    gcs_sock.sendto(signed, gaddr)  # replayed: dropped
    forged = LinkSigning(os.urandom(32), 3, SigningState()).sign(cmd)
    assert forged is not None
    gcs_sock.sendto(forged, gaddr)  # wrong key: dropped
    _pump_gcs(router, g, 1)
    assert len(_recv_frames(v2, 1)) == 1
    assert _no_more(v2)
    s = signing.stats
    assert (s.unsigned_rejected, s.accepted, s.replayed, s.bad_signature) == (1, 1, 1, 1)
    # Vehicle frames reach the GCS signed with the key and the GCS link's id (the rig's heartbeats too).
    v1.sendto(bytes(VEH1.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(VEH1)), cobots[0].local_address)
    for f in _read_until(cobots[0], 1):
        router.from_cobot(0, f)  # type: ignore[arg-type]
    router.flush()
    got = _recv_frames(gcs_sock, 1)[0]
    assert got.signed
    assert got.raw[-13] == 2
    assert LinkSigning(key, 9, SigningState()).check(got.raw) is Verdict.SIGNED  # type: ignore[attr-defined]
    # pymavlink (what a GCS uses) accepts our signature; and we accept pymavlink's.
    gcs_mav = new_codec(255, 190)
    gcs_mav.signing.secret_key = key
    gcs_mav.signing.sign_outgoing = True
    gcs_mav.signing.link_id = 5
    gcs_mav.signing.timestamp = int((time.time() - 1420070400) * 100_000)
    msg = gcs_mav.decode(bytearray(got.raw))  # type: ignore[attr-defined]
    assert msg.get_type() == "ATTITUDE"
    assert msg.get_signed()
    gcs_sock.sendto(
        bytes(gcs_mav.command_long_encode(2, 1, 401, 0, 0, 0, 0, 0, 0, 0, 0).pack(gcs_mav)), gaddr
    )
    _pump_gcs(router, g, 1)
    assert _recv_frames(v2, 1)[0].msgid == 76  # type: ignore[attr-defined]
    for x in (v1, v2, gcs_sock):
        x.close()


def test_signed_udpin_link_learns_its_peer_only_from_accepted_frames() -> None:
    """Junk, unsigned and forged datagrams from another address do not divert the link's sends."""
    key = os.urandom(32)
    link = open_link("udpin:127.0.0.1:0", "cobot0", LinkSigning(key, 0, SigningState(), name="cobot0"))
    assert isinstance(link, UdpLink)
    vehicle, intruder = _udp_peer(), _udp_peer()
    veh = LinkSigning(key, 1, SigningState())
    hb = veh.sign(_hb(VEH1))
    assert hb is not None
    vehicle.sendto(hb, link.local_address)
    assert len(_read_until(link, 1)) == 1
    assert link.remote == vehicle.getsockname()
    forged = LinkSigning(os.urandom(32), 1, SigningState()).sign(_hb(VEH1))
    assert forged is not None
    for junk in (b"\x00" * 20, _hb(VEH1), forged, hb):  # junk, unsigned, wrong key, replayed
        intruder.sendto(junk, link.local_address)
    assert _read_until(link, 1, timeout_s=0.3) == []
    assert link.remote == vehicle.getsockname()
    assert link.signing is not None
    s = link.signing.stats
    assert (s.unsigned_rejected, s.bad_signature, s.replayed) == (1, 1, 1)
    # What the link sends is signed with its own link id.
    assert link.send(_hb(GCS))
    got = _recv_frames(vehicle, 1)[0]
    assert got.raw[-13] == 0
    assert veh.check(got.raw) is Verdict.SIGNED
    for x in (vehicle, intruder):
        x.close()
    link.close()
