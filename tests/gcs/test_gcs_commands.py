"""Operator commands over real UDP against a PX4-like peer (and a companion-like one).

The peer is a thread with its own socket that speaks as PX4's commander does to a GCS: COMMAND_ACK
for every COMMAND_LONG it answers, a STATUSTEXT before a refusal, OFFBOARD only after a setpoint
stream, and configurable silence (to exercise the retries) or IN_PROGRESS acks. A second identity on
the same socket (sysid 191, compid 191, MAV_TYPE_ONBOARD_CONTROLLER) answers the companion's
dialect commands, as the real companion's pair_controller does. Everything crosses the loopback.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.operator.mission_file import parse_mission, run_mission
from gcs.session.session import LOCAL, NO_ACK, GcsSession
from gcs.viz.readback import read_recording
from mavlink_dialect import loader, px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from sitl_models.vehicle.geodesy import GeoOrigin, geo_to_ned, ned_to_geo

CFG = load_airframe("titan")
COMP = 191


class Peer(threading.Thread):
    """Cobot 1 (PX4-like) and the companion (191/191) on one UDP socket, talking to the GCS."""

    def __init__(self, gcs_port: int) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.gcs = ("127.0.0.1", gcs_port)
        self.vehicle: Any = new_codec(1, 1)
        self.comp: Any = new_codec(COMP, COMP)
        self.dec: Any = new_codec()
        self.running = True
        self.t0 = time.monotonic()
        self.armed = False
        self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
        self.alt_target = 0.0
        self.alt = 0.0
        self.config = mavlink.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT
        self.received: list[tuple[float, Any]] = []  # (monotonic, msg)
        self.silent: dict[int, int] = {}  # command -> how many to ignore
        self.in_progress: set[int] = set()
        self.dock_refusals = 1  # the first dock request is refused (base not landed)
        self.roll_latched = False  # refuse every roll setpoint (as after a safety stop)
        self.last_refusal_s = -1e9
        self.lock = threading.Lock()

    def t(self) -> float:
        return time.monotonic() - self.t0

    def send(self, codec: Any, msg: Any) -> None:
        self.sock.sendto(msg.pack(codec), self.gcs)

    def of(self, mtype: str) -> list[tuple[float, Any]]:
        with self.lock:
            return [(t, m) for t, m in self.received if m.get_type() == mtype]

    def run(self) -> None:
        next_fast = next_slow = 0.0
        while self.running:
            now = time.monotonic()
            if now >= next_fast:
                next_fast = now + 0.02
                self._telemetry()
            if now >= next_slow:
                next_slow = now + 0.1
                self._slow()
            try:
                data, _ = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for m in self.dec.parse_buffer(data) or []:
                with self.lock:
                    self.received.append((time.monotonic(), m))
                self._handle(m)

    def _telemetry(self) -> None:
        v, ms = self.vehicle, int(self.t() * 1000)
        self.alt += max(-0.04, min(0.04, self.alt_target - self.alt))  # 2 m/s at 50 Hz
        self.send(v, v.attitude_quaternion_encode(ms, 1, 0, 0, 0, 0, 0, 0, [0, 0, 0, 0]))
        self.send(v, v.local_position_ned_encode(ms, 1.0, 2.0, -self.alt, 0, 0, 0))
        self.send(
            v,
            v.global_position_int_encode(
                ms, -145000000 + 1, -400000000, int(self.alt * 1000) + 500, int(self.alt * 1000), 0, 0, 0, 0
            ),
        )

    def _slow(self) -> None:
        v, c = self.vehicle, self.comp
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (
            mavlink.MAV_MODE_FLAG_SAFETY_ARMED if self.armed else 0
        )
        self.send(
            v, v.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, base, self.mode, 4)
        )
        landed = mavlink.MAV_LANDED_STATE_IN_AIR if self.alt > 0.2 else mavlink.MAV_LANDED_STATE_ON_GROUND
        self.send(v, v.extended_sys_state_encode(0, landed))
        self.send(
            c, c.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 4)
        )
        self.send(
            c, c.shapeshifter_configuration_encode(int(self.t() * 1e6), self.config, 1, 2, 1, 3, 0, 0.0)
        )

    def _ack(self, codec: Any, m: Any, result: int, text: str = "") -> None:
        raw = text.encode()
        chunks = [raw[i : i + 50] for i in range(0, len(raw), 50)]  # MAVLink 2 chunking, as the companion
        for k, chunk in enumerate(chunks):
            self.send(
                codec,
                codec.statustext_encode(mavlink.MAV_SEVERITY_WARNING, chunk, 7 if len(chunks) > 1 else 0, k),
            )
        self.send(
            codec, codec.command_ack_encode(m.command, result, 0, 0, m.get_srcSystem(), m.get_srcComponent())
        )

    def _handle(self, m: Any) -> None:
        if m.get_type() == "SHAPESHIFTER_ROLL_SETPOINT":
            self._roll_setpoint(m)
            return
        if m.get_type() not in ("COMMAND_LONG", "COMMAND_INT"):
            return
        if self.silent.get(m.command, 0) > 0:
            self.silent[m.command] -= 1
            return
        if m.target_system == 1:
            self._vehicle_command(m)
        elif m.target_system == COMP and m.target_component == COMP:
            self._companion_command(m)

    def _vehicle_command(self, m: Any) -> None:
        v, cmd = self.vehicle, m.command
        ok, deny = mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_DENIED
        if cmd in self.in_progress:
            self.in_progress.discard(cmd)
            self.send(v, v.command_ack_encode(cmd, mavlink.MAV_RESULT_IN_PROGRESS, 50, 0, 255, 190))
            threading.Timer(0.8, lambda: self._ack(v, m, ok)).start()
        elif cmd == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            self.armed = m.param1 == 1.0
            self._ack(v, m, ok)
        elif cmd == mavlink.MAV_CMD_NAV_TAKEOFF:
            if not self.armed:
                self._ack(v, m, deny, "Takeoff denied! Please arm first")
                return
            self.alt_target = 2.5 if math.isnan(m.param7) else m.param7 - 0.5  # home is at 0.5 m AMSL
            self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_TAKEOFF)
            self._ack(v, m, ok)
        elif cmd == mavlink.MAV_CMD_DO_SET_MODE:
            main, sub = int(m.param2), int(m.param3)
            if main == px4_modes.MAIN_OFFBOARD:
                recent = [
                    t for t, _ in self.of("SET_POSITION_TARGET_LOCAL_NED") if t > time.monotonic() - 0.5
                ]
                if len(recent) < 2:
                    self._ack(
                        v,
                        m,
                        mavlink.MAV_RESULT_TEMPORARILY_REJECTED,
                        "Switching to Offboard failed: no signal",
                    )
                    return
            self.mode = px4_modes.custom_mode(main, sub)
            self._ack(v, m, ok)
        elif cmd == mavlink.MAV_CMD_DO_REPOSITION and m.get_type() == "COMMAND_INT":
            if not self.armed or self.alt < 0.2:
                self._ack(v, m, mavlink.MAV_RESULT_TEMPORARILY_REJECTED, "Reposition denied: not flying")
                return
            self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
            self._ack(v, m, ok)
        elif cmd == mavlink.MAV_CMD_NAV_LAND:
            self.alt_target = 0.0
            self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LAND)
            self._ack(v, m, ok)
        else:
            self._ack(v, m, mavlink.MAV_RESULT_UNSUPPORTED)

    def _roll_setpoint(self, m: Any) -> None:
        """As the companion judges a setpoint stream: each one, refusals reported once a second."""
        why = ""
        if abs(m.body_rate_y) > 4.0:
            why = f"roll setpoint refused: {abs(m.body_rate_y):.2f} rad/s above the 4.00 limit"
        elif self.roll_latched:
            why = "roll setpoint refused: the roll stopped (safety stop); to roll again send ROLLING"
        if why and self.t() - self.last_refusal_s >= 1.0:
            self.last_refusal_s = self.t()
            self.send(self.comp, self.comp.statustext_encode(mavlink.MAV_SEVERITY_WARNING, why.encode()[:50]))

    def _companion_command(self, m: Any) -> None:
        c = self.comp
        if m.command == loader.CMD_SET_CONFIGURATION:
            wanted = int(m.param1)
            if wanted == mavlink.SHAPESHIFTER_CONFIG_DOCKED and self.config == 0:
                if self.dock_refusals > 0:
                    self.dock_refusals -= 1
                    self._ack(
                        c,
                        m,
                        mavlink.MAV_RESULT_TEMPORARILY_REJECTED,
                        "dock refused: base Cobot 2 must be landed and disarmed, land it first",
                    )
                    return
                self.config = mavlink.SHAPESHIFTER_CONFIG_DOCKED
            else:
                self.config = wanted
            self._ack(c, m, mavlink.MAV_RESULT_ACCEPTED)
        elif m.command == loader.CMD_ROLL_DISTANCE:
            self._ack(c, m, mavlink.MAV_RESULT_ACCEPTED)
        else:
            self._ack(c, m, mavlink.MAV_RESULT_UNSUPPORTED)


@pytest.fixture
def gcs(tmp_path: Path) -> Iterator[tuple[GcsSession, Peer]]:
    session = open_gcs(
        CFG,
        GcsOptions(connect="udpin:127.0.0.1:0", save_rrd=tmp_path / "cmd.rrd", tlog=tmp_path / "cmd.tlog"),
    )
    peer = Peer(session.link.local_address[1])
    peer.start()
    try:
        assert session.wait_until(
            lambda f: 1 in f.cobots and f.companion is not None and f.companion.seen_configuration,
            5.0,
            wall_timeout_s=10,
        )
        yield session, peer
    finally:
        peer.running = False
        peer.join(2)
        session.close()
        peer.sock.close()


def test_arm_is_acked_once(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    res = session.command("arm", 1)
    assert res.accepted, res
    assert res.result == mavlink.MAV_RESULT_ACCEPTED, res
    assert res.attempts == 1, res
    sent = peer.of("COMMAND_LONG")
    assert [m.command for _, m in sent] == [mavlink.MAV_CMD_COMPONENT_ARM_DISARM]
    assert (sent[0][1].target_system, sent[0][1].target_component, sent[0][1].param1) == (1, 1, 1.0)
    assert session.wait_until(lambda f: f.cobot(1).armed, 3.0)


def test_refusal_carries_the_statustext(gcs: tuple[GcsSession, Peer]) -> None:
    session, _ = gcs
    res = session.command("takeoff", 1)
    assert not res.accepted
    assert res.result == mavlink.MAV_RESULT_DENIED
    assert "Please arm first" in res.reason
    assert "DENIED" in str(res)


def test_retries_follow_mavsdk(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    peer.silent[mavlink.MAV_CMD_COMPONENT_ARM_DISARM] = 2
    res = session.command("arm", 1)
    assert res.accepted
    assert res.attempts == 3
    confirmations = [m.confirmation for _, m in peer.of("COMMAND_LONG")]
    assert confirmations == [0, 1, 2]  # the gaps between them: bench/gcs_command_timing.py


def test_no_ack_after_four_attempts(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    peer.silent[mavlink.MAV_CMD_NAV_LAND] = 99
    res = session.command("land", 1)
    assert not res.accepted
    assert res.result == NO_ACK
    assert res.attempts == 4
    assert len(peer.of("COMMAND_LONG")) == 4


def test_in_progress_extends_the_wait(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    peer.in_progress.add(mavlink.MAV_CMD_COMPONENT_ARM_DISARM)
    res = session.command("arm", 1)
    assert res.accepted
    assert res.attempts == 1  # the final ack came 0.8 s later, beyond one 0.5 s timeout: no retry


def test_takeoff_altitude_is_amsl_from_home(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    assert session.command("arm", 1).accepted
    assert session.command("takeoff", 1, alt_m=3.0).accepted
    p7 = peer.of("COMMAND_LONG")[-1][1].param7
    assert p7 == pytest.approx(3.5, abs=0.01)  # home 0.5 m AMSL (alt - relative_alt) + 3 m
    assert session.wait_until(lambda f: f.cobot(1).relative_alt_m > 2.9, 10.0)


def test_goto_is_one_reposition_in_global_coordinates(gcs: tuple[GcsSession, Peer]) -> None:
    """QGroundControl's "go to": MAV_CMD_DO_REPOSITION (COMMAND_INT, MAV_FRAME_GLOBAL) that PX4
    flies in Hold on its own clock; nothing streams. The world NED point goes to lat/lon/alt by
    the SITL's own projection about the world origin, and comes back by its inverse."""
    session, peer = gcs
    res = session.command("goto", 1, 10.0, -4.0, -3.0)
    assert not res.accepted  # on the ground: the vehicle's refusal with its reason
    assert res.result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
    assert "not flying" in res.reason
    assert session.command("arm", 1).accepted
    assert session.command("takeoff", 1, alt_m=3.0).accepted
    assert session.wait_until(lambda f: f.cobot(1).relative_alt_m > 2.9, 10.0)
    peer.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
    assert session.wait_until(lambda f: f.cobot(1).mode == "AUTO.LOITER", 3.0)
    n_long = len(peer.of("COMMAND_LONG"))
    res = session.command("goto", 1, 10.0, -4.0, -3.0, yaw_deg=90.0)
    assert res.accepted, res
    assert res.attempts == 1
    m = peer.of("COMMAND_INT")[-1][1]
    assert len(peer.of("COMMAND_INT")) == 2
    assert (m.target_system, m.target_component, m.command) == (1, 1, mavlink.MAV_CMD_DO_REPOSITION)
    assert m.frame == mavlink.MAV_FRAME_GLOBAL
    assert m.param1 == -1.0  # default speed
    assert m.param2 == mavlink.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE  # always asks for Hold
    assert m.param4 == pytest.approx(math.pi / 2)
    origin = GeoOrigin.of(CFG.world)
    lat, lon, alt = ned_to_geo(origin, 10.0, -4.0, -3.0)
    assert (m.x, m.y) == (round(lat * 1e7), round(lon * 1e7))
    assert m.z == pytest.approx(alt, abs=1e-3)
    back = geo_to_ned(origin, m.x * 1e-7, m.y * 1e-7, m.z)
    assert back == pytest.approx((10.0, -4.0, -3.0), abs=0.01)  # 1e-7 deg is 4.5 mm on Titan
    assert len(peer.of("COMMAND_LONG")) == n_long  # no DO_SET_MODE: the reposition switches itself
    assert peer.of("SET_POSITION_TARGET_LOCAL_NED") == []
    assert session.streams() == []
    res = session.command("goto", 1, 0.0, 0.0, -3.0)  # the view already says AUTO.LOITER: sent anyway
    assert res.accepted, res
    assert len(peer.of("COMMAND_INT")) == 3
    assert peer.of("COMMAND_INT")[-1][1].param2 == mavlink.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE
    assert session.command("goto", 1, 0.0, 0.0, -3.0, speed_m_s=0.86).accepted  # a planned speed
    assert peer.of("COMMAND_INT")[-1][1].param1 == pytest.approx(0.86)
    for bad in (0.0, -2.0, math.nan):
        refused = session.command("goto", 1, 0.0, 0.0, -3.0, speed_m_s=bad)
        assert not refused.accepted
        assert "speed must be > 0" in refused.reason
    assert len(peer.of("COMMAND_INT")) == 4  # nothing sent for a refused speed


def test_velocity_streams_before_offboard_and_land_stops_it(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    session.command("arm", 1)
    res = session.command("velocity", 1, 1.0, -0.5, 0.0, yaw_rate_deg_s=10.0)
    assert res.accepted, res
    sp = peer.of("SET_POSITION_TARGET_LOCAL_NED")
    mode_cmd = [t for t, m in peer.of("COMMAND_LONG") if m.command == mavlink.MAV_CMD_DO_SET_MODE]
    assert len([t for t, _ in sp if t < mode_cmd[0]]) >= 3  # pre-streamed
    m = sp[-1][1]
    assert (m.vx, m.vy, m.vz) == pytest.approx((1.0, -0.5, 0.0))
    assert m.yaw_rate == pytest.approx(math.radians(10.0))
    assert m.type_mask & 0b111 == 0b111  # velocity, not position
    assert m.type_mask & 0b111000 == 0
    assert session.wait_until(lambda f: f.cobot(1).mode == "OFFBOARD", 3.0)
    n_a = len(peer.of("SET_POSITION_TARGET_LOCAL_NED"))
    deadline = time.monotonic() + 10.0  # the stream goes on (its 20 Hz: bench/gcs_command_timing.py)
    while len(peer.of("SET_POSITION_TARGET_LOCAL_NED")) < n_a + 10:
        assert time.monotonic() < deadline, "the setpoint stream stopped"
        time.sleep(0.02)
    assert session.command("land", 1).accepted
    assert "offboard:1" not in session.streams()
    time.sleep(0.1)
    n_land = len(peer.of("SET_POSITION_TARGET_LOCAL_NED"))
    time.sleep(0.4)
    assert len(peer.of("SET_POSITION_TARGET_LOCAL_NED")) == n_land  # stopped


def test_a_command_that_needs_a_mode_always_asks_for_it(gcs: tuple[GcsSession, Peer]) -> None:
    """The GCS's view of the mode comes from a 1 Hz HEARTBEAT: right after the companion hands a
    Cobot back (Hold) it may still say OFFBOARD. A command that needs OFFBOARD asks for it anyway."""
    session, peer = gcs
    offboard = px4_modes.custom_mode(px4_modes.MAIN_OFFBOARD, 0)
    peer.mode = offboard
    assert session.wait_until(lambda f: f.cobot(1).mode == "OFFBOARD", 3.0)
    assert session.command("velocity", 1, 0.5, 0.0, 0.0).accepted
    modes = [m for _, m in peer.of("COMMAND_LONG") if m.command == mavlink.MAV_CMD_DO_SET_MODE]
    assert [int(m.param2) for m in modes] == [px4_modes.MAIN_OFFBOARD]
    # A second setpoint while the stream runs: asked again, without waiting for a pre-stream.
    res = session.command("velocity", 1, 0.0, 0.5, 0.0)
    assert res.accepted, res
    modes = [(t, m) for t, m in peer.of("COMMAND_LONG") if m.command == mavlink.MAV_CMD_DO_SET_MODE]
    assert [int(m.param2) for _, m in modes] == [px4_modes.MAIN_OFFBOARD] * 2
    before = [m for t, m in peer.of("SET_POSITION_TARGET_LOCAL_NED") if t < modes[1][0]]
    assert sum(m.vy == pytest.approx(0.5) for m in before) < 3  # no pre-stream (3 setpoints) first
    deadline = time.monotonic() + 1.0
    while peer.of("SET_POSITION_TARGET_LOCAL_NED")[-1][1].vy != pytest.approx(0.5):
        assert time.monotonic() < deadline, "the stream did not take the new setpoint"
        time.sleep(0.02)


def test_offboard_without_stream_is_refused_by_px4_rules(gcs: tuple[GcsSession, Peer]) -> None:
    session, _ = gcs
    res = session.command("mode", 1, "OFFBOARD")
    assert not res.accepted
    assert res.result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
    assert "no signal" in res.reason


def test_dock_refused_then_roll_and_stop(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    res = session.command("dock", base=2, top=1)
    assert not res.accepted
    assert "land it first" in res.reason
    assert res.target == f"{COMP}/{COMP}"
    assert session.command("dock").accepted
    assert session.wait_until(lambda f: f.companion is not None and f.companion.configuration == 2, 3.0)
    assert session.command("roll", "rate", 0.8).accepted
    time.sleep(0.6)
    sps = [m for _, m in peer.of("SHAPESHIFTER_ROLL_SETPOINT")]
    assert len(sps) >= 5
    assert all(
        (m.target_system, m.target_component, m.body_rate_y) == (COMP, COMP, pytest.approx(0.8)) for m in sps
    )
    assert session.command("stop").accepted
    time.sleep(1.8)
    after = [m.body_rate_y for _, m in peer.of("SHAPESHIFTER_ROLL_SETPOINT")][len(sps) :]
    assert after
    assert set(after[-3:]) == {0.0}
    assert "roll" not in session.streams()
    res = session.command("roll", "distance", 10.0, rate_rad_s=1.2)
    assert res.accepted
    last = peer.of("COMMAND_LONG")[-1][1]
    assert (last.command, last.param1, last.param2) == (loader.CMD_ROLL_DISTANCE, 10.0, pytest.approx(1.2))


def test_a_setpoint_stream_the_companion_refuses_is_denied_and_stopped(gcs: tuple[GcsSession, Peer]) -> None:
    """The companion acks ROLLING but refuses every setpoint above its limit (a STATUSTEXT once a
    second): the command is DENIED with that reason and the stream stops; so does a stream it
    starts refusing later."""
    session, peer = gcs
    peer.config = mavlink.SHAPESHIFTER_CONFIG_DOCKED
    res = session.command("roll", "rate", 100, "force")  # beyond the local limit on purpose
    assert res.result == mavlink.MAV_RESULT_DENIED, res
    assert "roll setpoint refused: 100.00 rad/s above the 4.00" in res.reason  # 50 characters
    assert "setpoint stream stopped; asked DOCKED again: ACCEPTED" in res.reason
    assert peer.config == mavlink.SHAPESHIFTER_CONFIG_DOCKED  # what it was before the command
    assert "roll" not in session.streams()
    assert session.command("roll", "rate", 1.0).accepted
    assert "roll" in session.streams()
    peer.roll_latched = True
    assert session.wait_until(lambda _f: "roll" not in session.streams(), 3.0)
    assert "the roll stopped" in (session.stream_refusal("roll") or "")


def test_local_refusals_send_nothing(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    before = len(peer.of("COMMAND_LONG")), len(peer.of("COMMAND_INT"))
    for res in (
        session.command("fly-away", 1),
        session.command("goto", 1, 1.0),
        session.command("goto", 1, "x", 0, 0),
        session.command("goto", 1, 1.0, math.inf, -3.0),
        session.command("goto", 7, 1.0, 0.0, -3.0),
        session.command("velocity", 1, math.nan, 0, 0),
        session.command("mode", 1, "SPORT"),
        session.command("roll", "sideways", 1.0),
        session.command("takeoff"),
    ):
        assert not res.accepted, res
        assert res.result == LOCAL, res
        assert res.reason, res
    assert (len(peer.of("COMMAND_LONG")), len(peer.of("COMMAND_INT"))) == before


def test_refusals_and_acks_are_in_the_recording(gcs: tuple[GcsSession, Peer], tmp_path: Path) -> None:
    session, _ = gcs
    session.command("takeoff", 1)
    session.command("arm", 1)
    session.close()
    texts = read_recording(tmp_path / "cmd.rrd").event_texts()
    assert any("refusal: NAV_TAKEOFF: DENIED" in t for t in texts)
    assert any("Please arm first" in t for t in texts)
    assert any("ack: COMPONENT_ARM_DISARM: ACCEPTED" in t for t in texts)


MISSION = """
[mission]
name = "hop"
timeout_s = 20

[[step]]
command = "arm"
args = [1]
until = "armed(1)"

[[step]]
command = "takeoff"
args = [1]
kwargs = { alt_m = 2.0 }
until = "alt(1) > 1.8 and in_air(1)"

[[step]]
command = "dock"
kwargs = { base = 2, top = 1 }
retry_s = 0.3
until = "config() == 'DOCKED'"

[[step]]
until = "elapsed() > 0.5"

[[step]]
command = "land"
args = [1]
until = "landed(1)"
"""


def test_mission_runs_to_the_end(gcs: tuple[GcsSession, Peer]) -> None:
    session, peer = gcs
    lines: list[str] = []
    result = run_mission(session, parse_mission(MISSION), on_step=lambda r: lines.append(r.line()))
    assert result.ok, lines
    assert [r.step.name for r in result.steps] == ["arm 1", "takeoff 1", "dock", "wait", "land 1"]
    dock = result.steps[2]
    assert dock.command is not None
    assert dock.command.accepted  # after one TEMPORARILY_REJECTED
    assert len([m for _, m in peer.of("COMMAND_LONG") if m.command == loader.CMD_SET_CONFIGURATION]) == 2
    assert result.steps[3].waited_s >= 0.5


def test_mission_stops_at_a_refused_step(gcs: tuple[GcsSession, Peer]) -> None:
    session, _ = gcs
    text = MISSION.replace('command = "arm"\nargs = [1]\nuntil = "armed(1)"', 'until = "elapsed() > 0.1"')
    result = run_mission(session, parse_mission(text))
    assert not result.ok
    assert len(result.steps) == 2
    assert "Please arm first" in result.steps[1].line()
