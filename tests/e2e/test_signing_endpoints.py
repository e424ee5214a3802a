"""MAVLink 2 signing at every receiving endpoint, over real UDP with the real programs: the SITL
vehicle (API and GCS links), the companion (a Cobot link and the GCS link) and the GCS.

At each: a frame signed with the key gets through; an unsigned frame, one signed with another
key, the same signed frame sent again (replayed) and one with a timestamp an hour old (stale)
are rejected and counted by reason in the endpoint's own stats; the endpoint signs what it sends
with its link's id; and after a restart (the signing state persisted beside the key) it still
rejects every frame captured before the restart, while fresh frames get through.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning, SigningState, Verdict
from sitl_models.sitl_process import SitlProcess, free_udp_port

pytestmark = [pytest.mark.sitl]
ROOT = Path(__file__).resolve().parents[1]
KEY = bytes(range(64, 96))
COMPANION_LINK_ID = {"cobot0": 0, "cobot1": 1, "gcs": 2}


class Peer:
    """A test endpoint on its own socket: signs like an honest peer, forges like an intruder."""

    def __init__(self, sysid: int, compid: int, link_id: int, port: int = 0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.codec = new_codec(sysid, compid)
        self.signing = LinkSigning(KEY, link_id, SigningState(), name=f"peer{sysid}")
        self.verify = LinkSigning(KEY, 255, SigningState(), name=f"peer{sysid}-rx")
        self.sent: list[bytes] = []  # every valid frame sent: what an eavesdropper could replay
        self.last_from: tuple[str, int] | None = None  # where the last frame came from

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def frame(self, msg: Any) -> bytes:
        return bytes(msg.pack(self.codec))

    def signed(self, msg: Any) -> bytes:
        raw = self.signing.sign(self.frame(msg))
        assert raw is not None
        self.sent.append(raw)
        return raw

    def hostile(self, msg: Any) -> dict[str, bytes]:
        """The four frames every signed endpoint must refuse (the replay is of a valid one)."""
        raw = self.frame(msg)
        wrong = LinkSigning(os.urandom(32), self.signing.link_id, SigningState()).sign(raw)
        old = SigningState(unix_clock=lambda: time.time() - 3600.0)
        stale = LinkSigning(KEY, (self.signing.link_id + 77) % 256, old).sign(raw)
        assert wrong is not None
        assert stale is not None
        assert self.sent
        return {"unsigned": raw, "wrong_key": wrong, "replayed": self.sent[-1], "stale": stale}

    def send(self, raw: bytes, addr: tuple[str, int]) -> None:
        self.sock.sendto(raw, addr)

    def receive(self, want: Callable[[Any, bytes], bool], timeout_s: float = 20.0) -> tuple[Any, bytes]:
        """The first received frame that ``want(msg, raw)``; every frame must carry our key's
        signature (checked on the raw frame)."""
        mav = new_codec(254, 1)
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                data, addr = self.sock.recvfrom(65535)
            except TimeoutError:
                break
            self.last_from = (str(addr[0]), int(addr[1]))
            for m in mav.parse_buffer(data) or []:
                raw = bytes(m.get_msgbuf())
                if m.get_type() == "BAD_DATA":
                    continue
                assert self.verify.check(raw) is Verdict.SIGNED, (m.get_type(), raw.hex())
                if want(m, raw):
                    return m, raw
        raise AssertionError("nothing matching arrived")

    def drain(self) -> None:
        """Forget what is queued (frames of a process that has exited)."""
        self.sock.setblocking(False)
        with contextlib.suppress(BlockingIOError):
            while True:
                self.sock.recvfrom(65535)

    def close(self) -> None:
        self.sock.close()


def _rejections(stats: dict[str, int]) -> tuple[int, int, int, int]:
    return (stats["unsigned_rejected"], stats["bad_signature"], stats["replayed"], stats["stale"])


def _ack_of(command: int) -> Callable[[Any, bytes], bool]:
    return lambda m, _raw: m.get_type() == "COMMAND_ACK" and m.command == command


def _cmd(codec: Any, target: int, command: int, p1: float = 0.0) -> Any:
    return codec.command_long_encode(target, 1, command, 0, p1, 0, 0, 0, 0, 0, 0)


# -- the SITL vehicle -----------------------------------------------------------------------------

REQ = d.MAV_CMD_REQUEST_MESSAGE
AUTOPILOT_VERSION = float(d.MAVLINK_MSG_ID_AUTOPILOT_VERSION)


def _sitl(api: Peer, gcs: Peer, tmp: Path, *extra: str) -> SitlProcess:
    (tmp / "k.key").write_text(KEY.hex())
    api.drain()
    gcs.drain()
    args = ["--key", str(tmp / "k.key"), "--signing-state", str(tmp / "sitl.state"), *extra]
    return SitlProcess(cobots=1, api_remote_ports=[api.port], gcs_remote_port=gcs.port, extra_args=args)


def test_sitl_vehicle_rejects_and_counts_and_remembers_across_a_restart(tmp_path: Path) -> None:
    api = Peer(191, 191, COMPANION_LINK_ID["cobot0"])  # the companion on the API link
    gcs = Peer(255, 190, 0)  # a GCS on the GCS link, which accepts unsigned too here
    try:
        with _sitl(api, gcs, tmp_path, "--accept-unsigned", "gcs") as sitl:
            api_addr = ("127.0.0.1", sitl.ready["cobots"][0]["api_bind"])
            gcs_addr = ("127.0.0.1", sitl.ready["cobots"][0]["gcs_bind"])
            # What the vehicle sends is signed, with PX4 SITL's link ids: 1 on the API link, 0 on the GCS's.
            _, raw = api.receive(lambda m, _r: m.get_type() == "HEARTBEAT")
            assert raw[-13] == 1
            _, raw = gcs.receive(lambda m, _r: m.get_type() == "HEARTBEAT")
            assert raw[-13] == 0
            api.send(api.signed(_cmd(api.codec, 1, REQ, AUTOPILOT_VERSION)), api_addr)
            api.receive(_ack_of(REQ))
            for raw in api.hostile(_cmd(api.codec, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)).values():
                api.send(raw, api_addr)
            api.send(api.signed(_cmd(api.codec, 1, REQ, AUTOPILOT_VERSION)), api_addr)
            api.receive(_ack_of(REQ))  # handled after the four before it (one socket, in order)
            hb, _ = api.receive(lambda m, _r: m.get_type() == "HEARTBEAT")
            assert not hb.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED  # the forged arm did nothing
            # The GCS link takes an unsigned command (--accept-unsigned gcs), never a forged one.
            gcs.send(gcs.frame(_cmd(gcs.codec, 1, REQ, AUTOPILOT_VERSION)), gcs_addr)
            gcs.receive(_ack_of(REQ))
            gcs.send(gcs.signed(_cmd(gcs.codec, 1, REQ, AUTOPILOT_VERSION)), gcs_addr)
            gcs.receive(_ack_of(REQ))
            gcs.send(
                gcs.hostile(_cmd(gcs.codec, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1.0))["wrong_key"], gcs_addr
            )
            gcs.send(gcs.signed(_cmd(gcs.codec, 1, REQ, AUTOPILOT_VERSION)), gcs_addr)
            gcs.receive(_ack_of(REQ))
        stopped = sitl.stopped
        assert stopped is not None
        sg = stopped["vehicles"][0]["signing"]
        assert _rejections(sg["cobot0-api"]) == (1, 1, 1, 1)
        assert sg["cobot0-api"]["accepted"] == 2
        assert sg["cobot0-gcs"]["unsigned_accepted"] >= 1
        assert sg["cobot0-gcs"]["bad_signature"] == 1
        assert stopped["vehicles"][0]["links"]["cobot0-api"]["signature_rejected"] == 4
        # Restarted with the same state: everything captured before is a replay; fresh frames pass.
        captured = list(api.sent)
        with _sitl(api, gcs, tmp_path) as sitl:
            api_addr = ("127.0.0.1", sitl.ready["cobots"][0]["api_bind"])
            api.receive(lambda m, _r: m.get_type() == "HEARTBEAT")
            for raw in captured:
                api.send(raw, api_addr)
            api.send(api.signed(_cmd(api.codec, 1, REQ, AUTOPILOT_VERSION)), api_addr)
            api.receive(_ack_of(REQ))
        stopped = sitl.stopped
        assert stopped is not None
        sg = stopped["vehicles"][0]["signing"]["cobot0-api"]
        assert (sg["replayed"], sg["accepted"]) == (len(captured), 1)
    finally:
        api.close()
        gcs.close()


# -- the companion --------------------------------------------------------------------------------


class Companion:
    """``shapeshifter companion`` with every link signed, between test sockets."""

    def __init__(self, tmp: Path, cobots: tuple[Peer, Peer], gcs: Peer) -> None:
        (tmp / "k.key").write_text(KEY.hex())
        self.stats = tmp / "companion_stats.json"
        self.ports = (free_udp_port(), free_udp_port())
        gcs.drain()
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "shapeshifter.cli", "companion", "--key", str(tmp / "k.key"),
             "--signing-state", str(tmp / "companion.state"), "--stats", str(self.stats),
             "--cobot0", f"udpin:127.0.0.1:{self.ports[0]}", "--cobot1", f"udpin:127.0.0.1:{self.ports[1]}",
             "--gcs", f"udpout:127.0.0.1:{gcs.port}"],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        # It is up when its (signed) heartbeat reaches the GCS.
        try:
            gcs.receive(lambda m, _r: m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 191, 30.0)
        except AssertionError:
            self.proc.kill()
            raise AssertionError(f"companion not up: {self.proc.communicate()[1][-2000:]}") from None

    def addr(self, index: int) -> tuple[str, int]:
        return ("127.0.0.1", self.ports[index])

    def stop(self) -> dict[str, Any]:
        self.proc.send_signal(signal.SIGTERM)
        _, err = self.proc.communicate(timeout=30)
        assert self.proc.returncode == 0, err
        stats: dict[str, Any] = json.loads(self.stats.read_text())
        return stats


@pytest.fixture
def peers() -> Iterator[tuple[Peer, Peer, Peer]]:
    cobot0, cobot1 = Peer(1, 1, 1), Peer(2, 1, 1)  # as the SITL's API links (link id 1)
    gcs = Peer(255, 190, 0)
    yield cobot0, cobot1, gcs
    for p in (cobot0, cobot1, gcs):
        p.close()


def _attitude(p: Peer, t_ms: int) -> Any:
    return p.codec.attitude_encode(t_ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def _attitude_at_gcs(t_ms: int) -> Callable[[Any, bytes], bool]:
    return lambda m, _r: m.get_type() == "ATTITUDE" and m.get_srcSystem() == 1 and m.time_boot_ms == t_ms


def _at_cobot(command: int) -> Callable[[Any, bytes], bool]:
    return lambda m, _r: m.get_type() == "COMMAND_LONG" and m.command == command


def test_companion_rejects_and_counts_on_cobot_and_gcs_links_and_across_a_restart(
    tmp_path: Path, peers: tuple[Peer, Peer, Peer]
) -> None:
    cobot0, cobot1, gcs = peers
    c = Companion(tmp_path, (cobot0, cobot1), gcs)
    try:
        hb = cobot0.codec.heartbeat_encode(2, 12, 0, 0, 3)
        cobot0.send(cobot0.signed(hb), c.addr(0))
        cobot1.send(cobot1.signed(cobot1.codec.heartbeat_encode(2, 12, 0, 0, 3)), c.addr(1))
        # Cobot -> GCS: forwarded, re-signed with the GCS link's id.
        cobot0.send(cobot0.signed(_attitude(cobot0, 1)), c.addr(0))
        _, raw = gcs.receive(_attitude_at_gcs(1))
        assert raw[-13] == COMPANION_LINK_ID["gcs"]
        for raw in cobot0.hostile(_attitude(cobot0, 666)).values():
            cobot0.send(raw, c.addr(0))
        cobot0.send(cobot0.signed(_attitude(cobot0, 2)), c.addr(0))
        gcs.receive(_attitude_at_gcs(2))
        # GCS -> Cobot 1: forwarded, re-signed with the cobot0 link's id; the hostile ones are not.
        gcs.send(gcs.signed(_cmd(gcs.codec, 1, d.MAV_CMD_REQUEST_MESSAGE, 1.0)), _gcs_addr(gcs))
        _, raw = cobot0.receive(_at_cobot(d.MAV_CMD_REQUEST_MESSAGE))
        assert raw[-13] == COMPANION_LINK_ID["cobot0"]
        for raw in gcs.hostile(_cmd(gcs.codec, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1.0)).values():
            gcs.send(raw, _gcs_addr(gcs))
        gcs.send(gcs.signed(_cmd(gcs.codec, 1, d.MAV_CMD_DO_SET_MODE, 1.0)), _gcs_addr(gcs))
        cobot0.receive(_at_cobot(d.MAV_CMD_DO_SET_MODE))
    finally:
        stats = c.stop()
    sg = stats["signing"]
    assert _rejections(sg["cobot0"]) == (1, 1, 1, 1)
    assert _rejections(sg["gcs"]) == (1, 1, 1, 1)
    assert sg["cobot0"]["accepted"] == 3
    assert sg["gcs"]["accepted"] == 2
    # Restarted: frames captured before on either link are replays; fresh ones still pass.
    before = (list(cobot0.sent), list(gcs.sent))
    c = Companion(tmp_path, (cobot0, cobot1), gcs)
    try:
        for raw in before[0]:
            cobot0.send(raw, c.addr(0))
        cobot0.send(cobot0.signed(_attitude(cobot0, 3)), c.addr(0))
        gcs.receive(_attitude_at_gcs(3))
        for raw in before[1]:
            gcs.send(raw, _gcs_addr(gcs))
        gcs.send(gcs.signed(_cmd(gcs.codec, 1, d.MAV_CMD_DO_SET_MODE, 2.0)), _gcs_addr(gcs))
        cobot0.receive(lambda m, _r: _at_cobot(d.MAV_CMD_DO_SET_MODE)(m, _r) and m.param1 == 2.0)
    finally:
        stats = c.stop()
    sg = stats["signing"]
    assert (sg["cobot0"]["replayed"], sg["cobot0"]["accepted"]) == (len(before[0]), 1)
    assert (sg["gcs"]["replayed"], sg["gcs"]["accepted"]) == (len(before[1]), 1)
    # SIGKILLed (no exit save): the state written in the background (every second) already holds
    # the last frame, so after the restart it is a replay too.
    c = Companion(tmp_path, (cobot0, cobot1), gcs)
    cobot0.send(cobot0.signed(_attitude(cobot0, 4)), c.addr(0))
    gcs.receive(_attitude_at_gcs(4))
    last = int.from_bytes(cobot0.sent[-1][-12:-6], "little")
    state = tmp_path / "companion.state"
    end = time.monotonic() + 30.0
    while not _state_has(state, (1, 1, 1), last):
        assert time.monotonic() < end, "the signing state was not written within 30 s"
        time.sleep(0.05)
    c.proc.kill()
    c.proc.communicate(timeout=30)
    c = Companion(tmp_path, (cobot0, cobot1), gcs)
    try:
        cobot0.send(cobot0.sent[-1], c.addr(0))
        cobot0.send(cobot0.signed(_attitude(cobot0, 5)), c.addr(0))
        gcs.receive(_attitude_at_gcs(5))
    finally:
        stats = c.stop()
    assert (stats["signing"]["cobot0"]["replayed"], stats["signing"]["cobot0"]["accepted"]) == (1, 1)


def _state_has(path: Path, stream: tuple[int, int, int], ts: int) -> bool:
    with contextlib.suppress(OSError, ValueError):
        streams = {tuple(s[:3]): s[3] for s in json.loads(path.read_text())["streams"]}
        return int(streams.get(stream, -1)) >= ts
    return False


def _gcs_addr(gcs: Peer) -> tuple[str, int]:
    """The companion's GCS link is udpout from an ephemeral port: where its frames come from."""
    assert gcs.last_from is not None
    return gcs.last_from


# -- the GCS --------------------------------------------------------------------------------------


def test_gcs_rejects_and_counts_and_remembers_across_a_restart(tmp_path: Path) -> None:
    vehicle = Peer(1, 1, 0)
    state = tmp_path / "gcs.state"
    options = GcsOptions(connect="udpin:127.0.0.1:0", signing_key=KEY, signing_state=state)
    try:
        with open_gcs(load_airframe(), options) as g:
            addr = ("127.0.0.1", g.link.local_address[1])
            vehicle.send(vehicle.signed(vehicle.codec.heartbeat_encode(2, 12, 0, 0, 3)), addr)
            assert g.wait_for_cobots((1,), 10.0)
            _, raw = vehicle.receive(lambda m, _r: m.get_type() == "HEARTBEAT")  # the GCS's, signed
            assert raw[-13] == 0
            for raw in vehicle.hostile(vehicle.codec.statustext_encode(4, b"forged", 0, 0)).values():
                vehicle.send(raw, addr)
            vehicle.send(vehicle.signed(vehicle.codec.statustext_encode(6, b"genuine", 0, 0)), addr)
            assert g.wait_until(lambda f: any("genuine" in t for *_, t in f.texts), 10.0, wall_timeout_s=10.0)
            assert not any("forged" in t for *_, t in g.fleet.texts)
            assert g.signing is not None
            s = g.signing.stats
            assert (s.unsigned_rejected, s.bad_signature, s.replayed, s.stale) == (1, 1, 1, 1)
            assert g.decoder.counters.signature_rejected == 4
            intruder = Peer(1, 1, 0)
            intruder.sent.append(vehicle.sent[-1])  # captured on the way
            for raw in intruder.hostile(vehicle.codec.heartbeat_encode(2, 12, 0, 0, 3)).values():
                intruder.send(raw, addr)
            vehicle.send(vehicle.signed(vehicle.codec.statustext_encode(6, b"second", 0, 0)), addr)
            assert g.wait_until(lambda f: any("second" in t for *_, t in f.texts), 10.0, wall_timeout_s=10.0)
            assert ("127.0.0.1", intruder.port) not in g.link.peers  # never sent to
            intruder.close()
        captured = list(vehicle.sent)
        with open_gcs(load_airframe(), options) as g:
            addr = ("127.0.0.1", g.link.local_address[1])
            for raw in captured:
                vehicle.send(raw, addr)
            vehicle.send(vehicle.signed(vehicle.codec.statustext_encode(6, b"after", 0, 0)), addr)
            assert g.wait_until(lambda f: any("after" in t for *_, t in f.texts), 10.0, wall_timeout_s=10.0)
            assert g.signing is not None
            assert (g.signing.stats.replayed, g.signing.stats.accepted) == (len(captured), 1)
            assert not any("genuine" in t for *_, t in g.fleet.texts)
    finally:
        vehicle.close()
