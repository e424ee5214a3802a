"""The real companion process between the GCS and two scripted Cobots: a mission for a docked
Cobot is refused with the reason; in single flight the same upload goes through to that Cobot.

``shapeshifter companion`` runs as a subprocess on free ports (wall clock); each Cobot is a thread
with its own socket that reports docked (or not) to its partner at 10 Hz and runs the vehicle's
side of a mission upload (MISSION_REQUEST_INT per item, MISSION_ACK); the GCS is a real headless
``GcsSession`` running the operator commands ``plan upload`` and ``mission start``.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.session.session import GcsSession
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec
from sitl_models.sitl_process import free_udp_port

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "gcs" / "missions" / "home_base_square.plan"
CFG = load_airframe("titan")
pytestmark = pytest.mark.slow  # a companion process / protocol time-outs: tens of seconds


class Cobot(threading.Thread):
    """A Cobot behind the companion: status at 10 Hz, the vehicle's side of an upload."""

    def __init__(self, sysid: int, companion_port: int) -> None:
        super().__init__(daemon=True)
        self.sysid = sysid
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.dest = ("127.0.0.1", companion_port)
        self.v: Any = new_codec(sysid, 1)
        self.dec: Any = new_codec()
        self.docked = True
        self.config = -1  # the companion's configuration, as it tells the Cobots
        self.running = True
        self.got: list[str] = []
        self.items: dict[int, int] = {}  # mission type -> items held

    def send(self, msg: Any) -> None:
        self.sock.sendto(msg.pack(self.v), self.dest)

    def run(self) -> None:
        t0 = time.monotonic()
        next_status = 0.0
        while self.running:
            now = time.monotonic()
            t_us = int((now - t0) * 1e6) + 1_000_000
            if now >= next_status:
                next_status = now + 0.1
                mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
                self.send(self.v.heartbeat_encode(2, 12, 129, mode, 4))
                self.send(self.v.sys_status_encode(0, 0, 0, 0, 11000, 0, 80, 0, 0, 0, 0, 0, 0))
                self.send(self.v.extended_sys_state_encode(0, d.MAV_LANDED_STATE_ON_GROUND))
                partner = 3 - self.sysid
                self.send(
                    self.v.shapeshifter_dock_status_encode(
                        t_us, [1, 1], [1, 1], [90.0, 90.0], partner if self.docked else 0,
                        1 if self.docked else 0, 1 if self.sysid == 2 else 0,
                    )
                )  # fmt: skip
                self.send(self.v.highres_imu_encode(t_us, 0, 0, -1.352, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0))
            try:
                data, _ = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for m in self.dec.parse_buffer(data) or []:
                self.got.append(m.get_type())
                self._mission(m)

    def _mission(self, m: Any) -> None:
        t = m.get_type()
        if t == "SHAPESHIFTER_CONFIGURATION":  # the companion's, to both Cobots
            self.config = m.configuration
        if t == "MISSION_COUNT" and m.target_system == self.sysid:
            self.items[m.mission_type] = m.count
            self.send(self.v.mission_request_int_encode(255, 190, 0, m.mission_type))
        elif t == "MISSION_ITEM_INT" and m.target_system == self.sysid:
            if m.seq + 1 < self.items.get(m.mission_type, 0):
                self.send(self.v.mission_request_int_encode(255, 190, m.seq + 1, m.mission_type))
            else:
                self.send(self.v.mission_ack_encode(255, 190, d.MAV_MISSION_ACCEPTED, m.mission_type))
        elif t == "MISSION_CLEAR_ALL" and m.target_system == self.sysid:
            self.send(self.v.mission_ack_encode(255, 190, d.MAV_MISSION_ACCEPTED, m.mission_type))
        elif t == "COMMAND_LONG" and m.target_system == self.sysid:
            self.send(self.v.command_ack_encode(m.command, d.MAV_RESULT_ACCEPTED, 0, 0, 255, 190))
            wants = m.command == d.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES or (
                m.command == d.MAV_CMD_REQUEST_MESSAGE and int(m.param1) == d.MAVLINK_MSG_ID_AUTOPILOT_VERSION
            )
            if wants:  # MAVSDK asks before it uses the mission protocol
                caps = (
                    d.MAV_PROTOCOL_CAPABILITY_MISSION_INT | d.MAV_PROTOCOL_CAPABILITY_MAVLINK2
                    | d.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE | d.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
                    | d.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                )  # fmt: skip
                self.send(
                    self.v.autopilot_version_encode(
                        caps, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, self.sysid
                    )
                )


Rig = tuple[GcsSession, list[Cobot], subprocess.Popen[bytes]]


@contextlib.contextmanager
def _companion(
    tmp_path: Path, gcs_port: int, docked: bool
) -> Iterator[tuple[list[Cobot], subprocess.Popen[bytes]]]:
    """The companion process sending to ``gcs_port``, with two scripted Cobots behind it."""
    p0, p1 = free_udp_port(), free_udp_port()
    err = tmp_path / "companion.err"
    with open(err, "wb") as log:
        proc = subprocess.Popen(
            [sys.executable, "-m", "shapeshifter.cli", "companion", "--cobot0", f"udpin:127.0.0.1:{p0}",
             "--cobot1", f"udpin:127.0.0.1:{p1}", "--gcs", f"udpout:127.0.0.1:{gcs_port}",
             "--stats", str(tmp_path / "stats.json")],
            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True,
        )  # fmt: skip
    cobots: list[Cobot] = []
    try:
        end = time.monotonic() + 60.0
        while b"shapeshifter companion: sysid" not in err.read_bytes():
            assert proc.poll() is None, err.read_text()
            assert time.monotonic() < end, err.read_text()
            time.sleep(0.05)
        cobots = [Cobot(1, p0), Cobot(2, p1)]
        for c in cobots:
            c.docked = docked
            c.start()
        yield cobots, proc
    finally:
        for c in cobots:
            c.running = False
            c.join(timeout=2.0)
            c.sock.close()
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


@pytest.fixture
def rig(tmp_path: Path, request: pytest.FixtureRequest) -> Iterator[Rig]:
    gcs_port = free_udp_port()
    session = open_gcs(CFG, GcsOptions(connect=f"udpin:127.0.0.1:{gcs_port}"))
    try:
        with _companion(tmp_path, gcs_port, bool(request.param)) as (cobots, proc):
            assert session.wait_for_cobots((1, 2), timeout_s=20.0)
            yield session, cobots, proc
    finally:
        session.close()


def _config(session: GcsSession) -> str:
    with session.locked():
        c = session.fleet.companion
        return "" if c is None else d.enums["SHAPESHIFTER_CONFIG"][c.configuration].name


@pytest.mark.parametrize("rig", [True], indirect=True)
def test_a_docked_cobot_gets_no_mission(rig: Rig) -> None:
    session, cobots, _proc = rig
    assert session.wait_until(lambda f: _config(session).endswith("_DOCKED"), 10.0, wall_timeout_s=20.0)
    res = session.command("plan", "upload", str(EXAMPLE), "1")
    assert not res.accepted
    assert res.result == d.MAV_RESULT_DENIED
    assert "MAV_MISSION_DENIED" in res.reason
    assert "mission refused: the pair is DOCKED; undock first" in res.reason
    started = session.command("mission", "start", "2")
    assert not started.accepted
    assert started.result == d.MAV_RESULT_DENIED
    assert "the pair is DOCKED" in started.reason
    held = session.command("mission", "pause", "2")  # not a mission: passes to the Cobot
    assert held.accepted, held
    assert "MISSION_COUNT" not in cobots[0].got
    assert "COMMAND_LONG" in cobots[1].got


@pytest.mark.parametrize("rig", [False], indirect=True)
def test_in_single_flight_the_plan_goes_to_its_cobot(rig: Rig) -> None:
    session, cobots, _proc = rig
    assert session.wait_until(lambda f: _config(session).endswith("SINGLE_FLIGHT"), 10.0, wall_timeout_s=20.0)
    res = session.command("plan", "upload", str(EXAMPLE), "1")
    assert res.accepted, res
    assert "7 mission items, 5 fence items, 1 rally item" in res.reason
    assert cobots[0].items == {0: 7, 1: 5, 2: 1}
    assert "MISSION_COUNT" not in cobots[1].got
    assert session.command("mission", "start", "1").accepted


def test_mavsdk_gets_the_refusal_of_a_docked_cobot(tmp_path: Path) -> None:
    """MAVSDK as the GCS: its mission_raw upload to a docked Cobot ends with the companion's
    MISSION_ACK (DENIED), not with its own time-out, and the Cobot never sees it."""
    mavsdk = pytest.importorskip("mavsdk.asyncio", reason="mavsdk >= 4 (native binding)")
    from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync, MissionRawError
    from mavsdk.plugins.mission_raw import MissionItem as RawItem

    port = free_udp_port()

    async def upload() -> str:
        mav = mavsdk.Mavsdk(
            mavsdk.Configuration.create_with_component_type(mavsdk.ComponentType.GROUND_STATION)
        )
        await mav.add_any_connection(f"udpin://127.0.0.1:{port}")
        try:
            system = None
            for _ in range(400):
                for s in await mav.get_systems():
                    if await s.has_autopilot() and await s.get_system_id() == 1:
                        system = s
                if system is not None:
                    break
                await asyncio.sleep(0.05)
            assert system is not None, "MAVSDK never saw Cobot 1"
            lat, lon = int(-14.5 * 1e7), int(-40.0 * 1e7)
            frame, wp = d.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT, d.MAV_CMD_NAV_WAYPOINT
            item = RawItem(0, frame, wp, 1, 1, 0, 0.5, 0, math.nan, lat, lon, 3.0, d.MAV_MISSION_TYPE_MISSION)
            try:
                await MissionRawAsync(system).upload_mission([item])
            except MissionRawError as exc:
                return str(exc)
            return "accepted"
        finally:
            mav.destroy()

    with _companion(tmp_path, port, docked=True) as (cobots, _proc):
        end = time.monotonic() + 20.0  # the companion adopts DOCKED from the Cobots' reports
        while cobots[0].config != d.SHAPESHIFTER_CONFIG_DOCKED:
            assert time.monotonic() < end, "the companion never said DOCKED"
            time.sleep(0.02)
        outcome = asyncio.run(upload())
        assert outcome != "accepted"
        assert "TIMEOUT" not in outcome.upper(), outcome  # the refusal, not MAVSDK's own time-out
        assert "DENIED" in outcome.upper(), outcome
        assert "MISSION_COUNT" not in cobots[0].got
