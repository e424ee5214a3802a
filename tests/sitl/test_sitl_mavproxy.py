"""Acceptance by MAVProxy (from PyPI, in a venv of its own): as a GCS on the SITL's GCS port it sees
both Cobots, fetches their parameters, and arms the one it selects; its own .tlog, read back with
pymavlink, shows both vehicles and the ack."""

from __future__ import annotations

import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from mavlink_dialect.loader import mavlink_connection
from sitl_models.sitl_process import SitlError, SitlProcess, free_udp_port, mavproxy_executable

pytestmark = [pytest.mark.sitl, pytest.mark.slow]


@pytest.fixture(scope="module")
def mavproxy() -> Path:
    try:
        return mavproxy_executable()
    except SitlError as exc:  # no package index reachable: say so instead of failing
        pytest.skip(f"MAVProxy could not be installed into its venv: {exc}")


class Console:
    """MAVProxy with its console on pipes: lines in, commands out."""

    def __init__(self, exe: Path, port: int, state_dir: Path) -> None:
        self.proc = subprocess.Popen(
            [
                str(exe),
                f"--master=udpin:127.0.0.1:{port}",
                "--default-modules=arm,mode,param,cmdlong",
                f"--state-basedir={state_dir}",
            ],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.append(line.rstrip())

    def say(self, command: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def wait_for(self, text: str, timeout_s: float = 30.0) -> str:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            for line in list(self.lines):
                if text in line:
                    return line
            time.sleep(0.05)
        raise AssertionError(f"MAVProxy never printed {text!r}; last lines: {self.lines[-15:]}")

    def stop(self) -> None:
        if self.proc.poll() is None:
            try:
                self.say("exit")
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=5)


def test_mavproxy_sees_both_vehicles_and_commands_one(mavproxy: Path, tmp_path: Path) -> None:
    gcs_port = free_udp_port()
    with SitlProcess(cobots=2, speed=1.0, gcs_remote_port=gcs_port) as sitl:
        console = Console(mavproxy, gcs_port, tmp_path)
        try:
            console.wait_for("Detected vehicle 1:1")
            console.wait_for("Detected vehicle 2:1")
            console.say("vehicle 2")
            console.wait_for("Set vehicle 2")
            console.say("arm throttle")
            console.wait_for("ARMED", timeout_s=20.0)
            console.say("disarm")
            console.wait_for("DISARMED", timeout_s=20.0)
            time.sleep(0.5)
        finally:
            console.stop()
        stopped = sitl.stop()
    # the SITL: only Cobot 2 got the commands
    v1, v2 = (v["vehicle"] for v in stopped["vehicles"])
    assert v2.get("command_400", 0) >= 2
    assert v1.get("command_400", 0) == 0
    assert v2.get("param_list", 0) + v1.get("param_list", 0) >= 1  # MAVProxy's param module fetched
    # MAVProxy's own telemetry log, read back with pymavlink
    tlog = tmp_path / "mav.tlog"
    assert tlog.exists()
    log = mavlink_connection(str(tlog))
    sysids: set[int] = set()
    acks = []
    armed_seen = False
    while True:
        m = log.recv_match(blocking=False)
        if m is None:
            break
        t = m.get_type()
        if t == "HEARTBEAT" and m.autopilot == 12:
            sysids.add(m.get_srcSystem())
            if m.get_srcSystem() == 2 and m.base_mode & 128:
                armed_seen = True
        elif t == "COMMAND_ACK" and m.command == 400:
            acks.append((m.get_srcSystem(), m.result))
    assert sysids == {1, 2}
    assert (2, 0) in acks
    assert armed_seen
