"""The hardware path, ``--cobot0 /dev/tty...,BAUD``, through a pseudo-terminal pair: the real
companion process holds the pty's terminal end as its Cobot 0 link (raw mode, 921600 baud), the
test plays the Cobot on the other end and the GCS on UDP. Frames cross both ways, byte streams
cut at arbitrary points included; and with ``--key`` the serial link is signed like any other."""

from __future__ import annotations

import contextlib
import json
import os
import select
import signal
import socket
import subprocess
import sys
import time
import tty
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.bridge.framing import Frame, FrameSplitter
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import LinkSigning, SigningState, Verdict

pytestmark = [pytest.mark.sitl]
ROOT = Path(__file__).resolve().parents[2]
KEY = bytes(range(7, 39))
VEH = new_codec(1, 1)
GCS = new_codec(255, 190)


class Rig:
    """A companion with Cobot 0 on a pty, Cobot 1 and the GCS on UDP."""

    def __init__(self, tmp: Path, *extra: str) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        os.set_blocking(self.master, False)
        self.gcs = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.gcs.bind(("127.0.0.1", 0))
        self.gcs.settimeout(20.0)
        cobot1 = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        cobot1.bind(("127.0.0.1", 0))
        port1 = cobot1.getsockname()[1]
        cobot1.close()
        self.stats = tmp / "stats.json"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "shapeshifter.cli", "companion",
             "--cobot0", f"{os.ttyname(self.slave)},921600", "--cobot1", f"udpin:127.0.0.1:{port1}",
             "--gcs", f"udpout:127.0.0.1:{self.gcs.getsockname()[1]}", "--stats", str(self.stats), *extra],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        self.gcs_splitter = FrameSplitter()
        self.tty_splitter = FrameSplitter()
        self.companion_addr: tuple[str, int] | None = None
        self._at_gcs: deque[Frame] = deque()  # frames received, not yet looked at
        self._at_cobot: deque[Frame] = deque()
        self.at_gcs(lambda f: f.sysid == 191 and f.msgid == d.MAVLINK_MSG_ID_HEARTBEAT)  # it is up

    def at_gcs(self, want: Callable[[Frame], bool]) -> Frame:
        """The next frame the GCS gets that ``want`` picks (those before it are passed over; those
        after it, in the same datagram, wait for the next call)."""
        end = time.monotonic() + 20.0
        while True:
            while self._at_gcs:
                f = self._at_gcs.popleft()
                if want(f):
                    return f
            if time.monotonic() >= end:
                break
            try:
                data, addr = self.gcs.recvfrom(65535)
            except TimeoutError:
                break
            self.companion_addr = (str(addr[0]), int(addr[1]))
            self._at_gcs.extend(self.gcs_splitter.split(data))
        raise AssertionError(f"nothing matching reached the GCS; companion: {self._stderr()}")

    def at_cobot(self, want: Callable[[Frame], bool]) -> Frame:
        """The next frame on the Cobot's tty that ``want`` picks (as :meth:`at_gcs`)."""
        end = time.monotonic() + 20.0
        while True:
            while self._at_cobot:
                f = self._at_cobot.popleft()
                if want(f):
                    return f
            if time.monotonic() >= end:
                break
            select.select([self.master], [], [], 0.1)
            with contextlib.suppress(BlockingIOError):
                self._at_cobot.extend(self.tty_splitter.feed(os.read(self.master, 4096)))
        raise AssertionError(f"nothing matching reached the Cobot's tty; companion: {self._stderr()}")

    def to_companion_tty(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            select.select([], [self.master], [], 1.0)
            view = view[os.write(self.master, view) :]

    def _stderr(self) -> str:
        if self.proc.poll() is None:
            return "running"
        return self.proc.communicate()[1][-2000:]

    def stop(self) -> dict[str, Any]:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        _, err = self.proc.communicate(timeout=30)
        assert self.proc.returncode == 0, err
        stats: dict[str, Any] = json.loads(self.stats.read_text())
        return stats

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.communicate()
        for fd in (self.master, self.slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        self.gcs.close()


@pytest.fixture
def rig(tmp_path: Path) -> Iterator[Rig]:
    r = Rig(tmp_path)
    try:
        yield r
    finally:
        r.close()


def _attitude(t_ms: int) -> bytes:
    return bytes(VEH.attitude_encode(t_ms, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0).pack(VEH))


def test_frames_cross_a_serial_cobot_link_both_ways(rig: Rig) -> None:
    # Cobot -> companion over the tty -> GCS over UDP, byte for byte (unsigned links forward as is).
    hb = bytes(VEH.heartbeat_encode(2, 12, 0, 0, 3).pack(VEH))
    rig.to_companion_tty(hb)
    got = rig.at_gcs(lambda f: f.sysid == 1 and f.msgid == d.MAVLINK_MSG_ID_HEARTBEAT)
    assert got.raw == hb
    # A byte stream cut anywhere, with junk between frames, still gives every frame.
    stream = b"".join(_attitude(t) + b"\x00junk" for t in range(10, 30))
    for i in range(0, len(stream), 7):
        rig.to_companion_tty(stream[i : i + 7])
    seen = set()
    while len(seen) < 20:
        f = rig.at_gcs(lambda f: f.sysid == 1 and f.msgid == d.MAVLINK_MSG_ID_ATTITUDE)
        seen.add(int.from_bytes(f.payload[:4], "little"))
    assert seen == set(range(10, 30))
    # GCS -> companion over UDP -> the Cobot over the tty.
    assert rig.companion_addr is not None
    cmd = bytes(GCS.command_long_encode(1, 1, d.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0).pack(GCS))
    rig.gcs.sendto(cmd, rig.companion_addr)
    got = rig.at_cobot(lambda f: f.msgid == d.MAVLINK_MSG_ID_COMMAND_LONG and f.sysid == 255)
    assert got.raw == cmd
    # The companion's own traffic to the Cobot (its heartbeat) goes down the tty too.
    rig.at_cobot(lambda f: f.sysid == 191 and f.msgid == d.MAVLINK_MSG_ID_HEARTBEAT)
    stats = rig.stop()
    link = stats["links"]["cobot0"]
    assert link["frames"] >= 21
    assert link["junk_bytes"] == 20 * 5
    assert link["bad_crc"] == 0
    assert link["tx_frames"] >= 2


def test_a_signed_serial_cobot_link(tmp_path: Path) -> None:
    key = tmp_path / "k.key"
    key.write_text(KEY.hex())
    r = Rig(tmp_path, "--key", str(key))
    try:
        cobot = LinkSigning(KEY, 1, SigningState())
        hb = cobot.sign(bytes(VEH.heartbeat_encode(2, 12, 0, 0, 3).pack(VEH)))
        assert hb is not None
        r.to_companion_tty(bytes(VEH.heartbeat_encode(2, 12, 0, 0, 3).pack(VEH)))  # unsigned: refused
        r.to_companion_tty(hb)
        got = r.at_gcs(lambda f: f.sysid == 1 and f.msgid == d.MAVLINK_MSG_ID_HEARTBEAT)
        assert got.raw[-13] == 2  # re-signed by the companion's GCS link
        check = LinkSigning(KEY, 0, SigningState())
        assert check.check(got.raw) is Verdict.SIGNED
        down = r.at_cobot(lambda f: f.sysid == 191 and f.msgid == d.MAVLINK_MSG_ID_HEARTBEAT)
        assert down.signed
        assert down.raw[-13] == 0
        assert check.check(down.raw) is Verdict.SIGNED
        stats = r.stop()
        assert stats["signing"]["cobot0"]["unsigned_rejected"] == 1
        assert stats["signing"]["cobot0"]["accepted"] == 1
    finally:
        r.close()
