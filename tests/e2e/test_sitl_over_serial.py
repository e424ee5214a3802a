"""The real SITL's Cobot 0 behind a pseudo-terminal, the real companion on the pty's terminal end
(``--cobot0 /dev/pts/N,921600``, the hardware path), lockstep: a bridge in the test copies the
SITL's UDP datagrams for Cobot 0 into the pty's master end and the bytes from it back, as a
flight controller's serial port would carry them. Cobot 1 and the GCS on UDP.

Promised, and checked: the companion speaks to a PX4-like vehicle over a byte stream as over UDP:
the vehicle heard (its HEARTBEAT forwarded to the GCS), lockstep kept (TIMESYNC answered over the
tty, vehicle time advancing), and the GCS's commands through the companion carried out (arm and
take-off of Cobot 0: armed, 1 m up), with no frame lost or broken on the tty (bad CRC 0, the
vehicle's sequence without gaps at the companion).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
import tty
from pathlib import Path
from typing import Any

import pytest
from pair_rig import COMPANION, free_ports

from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d

pytestmark = [pytest.mark.sitl, pytest.mark.timeout(300)]
ROOT = Path(__file__).resolve().parents[2]


class PtyBridge(threading.Thread):
    """UDP (the SITL's Cobot 0 API link) <-> the master end of a pty (the companion's tty)."""

    def __init__(self, master: int) -> None:
        super().__init__(daemon=True)
        self.master = master
        self.udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.udp.bind(("127.0.0.1", 0))
        self.port = int(self.udp.getsockname()[1])
        self.peer: tuple[str, int] | None = None  # where the SITL sends from
        self.stop_event = threading.Event()
        self.to_tty = self.from_tty = 0  # bytes

    def run(self) -> None:
        pending = b""
        while not self.stop_event.is_set():
            r, w, _ = select.select([self.udp, self.master], [self.master] if pending else [], [], 0.05)
            if self.udp in r:
                data, addr = self.udp.recvfrom(65535)
                self.peer = (str(addr[0]), int(addr[1]))
                pending += data
            if pending and (self.master in w or not r):
                with contextlib.suppress(BlockingIOError):
                    n = os.write(self.master, pending)
                    self.to_tty += n
                    pending = pending[n:]
            if self.master in r:
                with contextlib.suppress(BlockingIOError, OSError):
                    data = os.read(self.master, 65536)
                    self.from_tty += len(data)
                    if self.peer is not None and data:
                        self.udp.sendto(data, self.peer)


def test_the_companion_flies_a_sitl_cobot_over_a_pty(tmp_path: Path) -> None:
    master, slave = os.openpty()
    tty.setraw(slave)
    os.set_blocking(master, False)
    bridge = PtyBridge(master)
    bridge.start()
    (cobot1_port, gcs_port) = free_ports(2)
    gcs = loader.mavlink_connection(f"udpin:127.0.0.1:{gcs_port}", source_system=255, source_component=190)
    stats = tmp_path / "companion_stats.json"
    logs = [open(tmp_path / n, "wb") for n in ("companion.err", "sitl.out", "sitl.err")]  # noqa: SIM115
    companion = subprocess.Popen(
        [sys.executable, "-m", "shapeshifter.cli", "companion", "--cobot0", f"{os.ttyname(slave)},921600",
         "--cobot1", f"udpin:127.0.0.1:{cobot1_port}", "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--lockstep",
         "--stats", str(stats)],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=logs[0], start_new_session=True,
    )  # fmt: skip
    sitl = subprocess.Popen(
        [sys.executable, "-m", "sitl_models.cli", "--api-remote-ports", f"{bridge.port},{cobot1_port}",
         "--api-bind-ports", "0,0", "--lockstep", "--speed", "0", "--seed", "3", "--duration", "600",
         "--no-gcs-link"],
        cwd=ROOT, stdout=logs[1], stderr=logs[2], start_new_session=True,
    )  # fmt: skip
    last: dict[tuple[int, str], Any] = {}
    t_vehicle = 0.0

    def pump(seconds: float) -> None:
        nonlocal t_vehicle
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            m = gcs.recv_match(blocking=True, timeout=0.05)
            if m is None:
                continue
            last[(m.get_srcSystem(), m.get_type())] = m
            if m.get_srcSystem() == 1 and m.get_type() == "ATTITUDE":
                t_vehicle = m.time_boot_ms * 1e-3

    def wait(cond: Any, wall_s: float, what: str) -> None:
        end = time.monotonic() + wall_s
        while not cond():
            assert time.monotonic() < end, f"not {what} within {wall_s} s; seen {sorted(last)[:20]}"
            pump(0.05)

    def command(cmd: int, *params: float) -> None:
        p = [*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:7]
        gcs.mav.command_long_send(1, 1, cmd, 0, *p)

    def armed() -> bool:
        m = last.get((1, "HEARTBEAT"))
        return bool(m is not None and m.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)

    def alt_m() -> float:
        m = last.get((1, "LOCAL_POSITION_NED"))
        return -m.z if m is not None else -math.inf

    try:
        heard = ((1, "HEARTBEAT"), (2, "HEARTBEAT"), (COMPANION, "HEARTBEAT"))
        wait(lambda: all(k in last for k in heard), 120, "both Cobots and the companion heard")
        t0 = t_vehicle
        wait(lambda: t_vehicle > t0 + 2.0, 60, "2 s of vehicle time (lockstep over the tty)")
        for _ in range(10):  # the GCS resends, as a GCS does, until the vehicle says armed
            command(d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
            with contextlib.suppress(AssertionError):
                wait(armed, 2, "armed")
            if armed():
                break
        assert armed()
        command(d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)
        wait(lambda: alt_m() > 1.0, 120, "Cobot 0 (on the tty) 1 m up")
    finally:
        for p in (sitl, companion):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in (sitl, companion):
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(5)
        bridge.stop_event.set()
        bridge.join(5)
        for fd in (master, slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        for f in logs:
            f.close()
        gcs.close()
    out = json.loads(stats.read_text())
    link0 = out["links"]["cobot0"]
    seq = {link["sysid"]: link["lost"] for link in out["controller"]["links"]}
    print(
        f"sitl over a pty: {bridge.to_tty} bytes to the tty, {bridge.from_tty} from it; cobot0 link {link0}"
    )
    assert bridge.to_tty > 0
    assert bridge.from_tty > 0
    assert link0["bad_crc"] == 0, link0
    assert seq[1] == 0, seq
