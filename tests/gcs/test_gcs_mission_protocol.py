"""The GCS's mission protocol client over real UDP against a PX4-like mission peer.

The peer is a thread with its own socket that runs the vehicle's side as PX4's
MavlinkMissionManager does: MISSION_COUNT -> MISSION_REQUEST_INT per item -> MISSION_ACK,
MISSION_REQUEST_LIST -> MISSION_COUNT -> items, MISSION_CLEAR_ALL -> MISSION_ACK,
MISSION_SET_CURRENT -> MISSION_CURRENT; knobs drop messages (the client's retries), refuse
(MISSION_ACK DENIED with a STATUSTEXT), ask for an item that does not exist, or stay silent.
The recording is read back for the plan and the progress in the 3D view.
"""

from __future__ import annotations

import io
import itertools
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder, open_gcs
from gcs.operator.console import Console, cobot_lines
from gcs.operator.mission_file import parse_mission, run_mission
from gcs.plan.items import FENCE, MISSION, RALLY, MissionItem, from_wire
from gcs.plan.plan_file import load_plan
from gcs.recording.replay import replay_tlog
from gcs.session import mission_protocol as protocol
from gcs.session.result import NO_ACK
from gcs.session.session import GcsSession
from gcs.viz.readback import read_recording
from gcs.viz.status_views import cobot_panel
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

CFG = load_airframe("titan")
pytestmark = pytest.mark.slow  # a companion process / protocol time-outs: tens of seconds
EXAMPLE = Path(__file__).resolve().parents[2] / "gcs" / "missions" / "home_base_square.plan"
FAST = {"timeout_s": 0.2, "retries": 3}


class MissionPeer(threading.Thread):
    """Cobot 1's mission manager (PX4-like) on its own UDP socket."""

    def __init__(self, gcs_port: int) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.gcs = ("127.0.0.1", gcs_port)
        self.v: Any = new_codec(1, 1)
        self.dec: Any = new_codec()
        self.running = True
        self.stored: dict[int, list[MissionItem]] = {MISSION: [], FENCE: [], RALLY: []}
        self.incoming: dict[int, tuple[int, dict[int, MissionItem]]] = {}
        self.current = 0
        self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
        self.drop: dict[str, int] = {}  # message type -> how many of them to ignore
        self.deny_count = False
        self.ask_beyond = False
        self.silent = False
        self.mute = False  # nothing at all goes out (a dead link): the vehicle's clock stands
        self.clock_scale = 1.0  # vehicle seconds per wall second (a lockstep SITL: 10)
        self.t_vehicle_s = 0.0
        self.arrivals: list[tuple[str, float]] = []  # (type, the vehicle time it arrived)
        self.received: list[Any] = []
        self.lock = threading.Lock()

    def send(self, msg: Any) -> None:
        self.sock.sendto(msg.pack(self.v), self.gcs)

    def of(self, mtype: str) -> list[Any]:
        with self.lock:
            return [m for m in self.received if m.get_type() == mtype]

    def run(self) -> None:
        next_slow = next_pos = 0.0
        last = time.monotonic()
        while self.running:
            now = time.monotonic()
            self.t_vehicle_s += (now - last) * self.clock_scale
            last = now
            if now >= next_pos and not self.mute:  # the vehicle's clock, 50 Hz of wall time
                next_pos = now + 0.02
                t_ms = int(self.t_vehicle_s * 1e3)
                self.send(self.v.local_position_ned_encode(t_ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
            if now >= next_slow and not self.mute:
                next_slow = now + 0.1
                self.send(self.v.heartbeat_encode(2, 12, 129, self.mode, 4))
                total = len(self.stored[MISSION])
                self.send(self.v.mission_current_encode(self.current, total, 3 if total else 1, 0))
            try:
                data, _ = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for m in self.dec.parse_buffer(data) or []:
                with self.lock:
                    self.received.append(m)
                    self.arrivals.append((m.get_type(), self.t_vehicle_s))
                left = self.drop.get(m.get_type(), 0)
                if left > 0:
                    self.drop[m.get_type()] = left - 1
                    continue
                if not self.silent:
                    self._handle(m)

    def _handle(self, m: Any) -> None:
        t = m.get_type()
        if getattr(m, "target_system", 1) != 1:
            return
        if t == "MISSION_COUNT":
            if self.deny_count:
                self.send(self.v.statustext_encode(4, b"Mission rejected: vehicle is docked"))
                self.send(self.v.mission_ack_encode(255, 190, mavlink.MAV_MISSION_DENIED, m.mission_type))
                return
            if m.count == 0:
                self.stored[m.mission_type] = []
                self.send(self.v.mission_ack_encode(255, 190, mavlink.MAV_MISSION_ACCEPTED, m.mission_type))
                return
            self.incoming[m.mission_type] = (m.count, {})
            first = m.count + 3 if self.ask_beyond else 0
            self.send(self.v.mission_request_int_encode(255, 190, first, m.mission_type))
        elif t == "MISSION_ITEM_INT":
            count, got = self.incoming.get(m.mission_type, (0, {}))
            if m.seq >= count:
                return
            got[m.seq] = from_wire(
                m.command, m.frame, (m.param1, m.param2, m.param3, m.param4), m.x, m.y, m.z, m.autocontinue
            )
            if len(got) == count:
                self.stored[m.mission_type] = [got[i] for i in range(count)]
                del self.incoming[m.mission_type]
                self.send(self.v.mission_ack_encode(255, 190, mavlink.MAV_MISSION_ACCEPTED, m.mission_type))
            else:
                self.send(self.v.mission_request_int_encode(255, 190, m.seq + 1, m.mission_type))
        elif t == "MISSION_REQUEST_LIST":
            self.send(self.v.mission_count_encode(255, 190, len(self.stored[m.mission_type]), m.mission_type))
        elif t == "MISSION_REQUEST_INT":
            items = self.stored[m.mission_type]
            if m.seq < len(items):
                it = items[m.seq]
                x, y = it.wire_xy()
                self.send(
                    self.v.mission_item_int_encode(
                        255,
                        190,
                        m.seq,
                        it.frame,
                        it.command,
                        0,
                        int(it.autocontinue),
                        it.param1,
                        it.param2,
                        it.param3,
                        it.param4,
                        x,
                        y,
                        it.z,
                        m.mission_type,
                    )
                )
        elif t == "MISSION_CLEAR_ALL":
            self.stored[m.mission_type] = []
            self.send(self.v.mission_ack_encode(255, 190, mavlink.MAV_MISSION_ACCEPTED, m.mission_type))
        elif t == "MISSION_SET_CURRENT":
            if m.seq < len(self.stored[MISSION]):
                self.current = m.seq
                self.send(self.v.mission_current_encode(self.current, len(self.stored[MISSION]), 3, 0))
        elif t == "COMMAND_LONG" and m.command == mavlink.MAV_CMD_DO_SET_MODE:
            self.mode = px4_modes.custom_mode(int(m.param2), int(m.param3))
            self.send(self.v.command_ack_encode(m.command, mavlink.MAV_RESULT_ACCEPTED, 0, 0, 255, 190))
            if int(m.param3) == px4_modes.SUB_AUTO_MISSION:  # "fly" it: every item reached at once
                for seq in range(len(self.stored[MISSION])):
                    self.current = seq
                    self.send(self.v.mission_current_encode(seq, len(self.stored[MISSION]), 3, 0))
                    self.send(self.v.mission_item_reached_encode(seq))


@pytest.fixture
def gcs(tmp_path: Path) -> Iterator[tuple[GcsSession, MissionPeer]]:
    session = open_gcs(
        CFG, GcsOptions(connect="udpin:127.0.0.1:0", save_rrd=tmp_path / "m.rrd", tlog=tmp_path / "m.tlog")
    )
    peer = MissionPeer(session.link.local_address[1])
    peer.start()
    try:
        assert session.wait_for_cobots((1,), timeout_s=10.0)
        yield session, peer
    finally:
        peer.running = False
        peer.join(timeout=2.0)
        peer.sock.close()
        session.close()


def test_a_plan_goes_up_and_comes_back_equal(gcs: tuple[GcsSession, MissionPeer], tmp_path: Path) -> None:
    session, peer = gcs
    plan = load_plan(EXAMPLE)
    res = session.command("plan", "upload", str(EXAMPLE), "1")
    assert res.accepted, res
    assert "7 mission items, 5 fence items, 1 rally item" in res.reason
    assert [it.command for it in peer.stored[MISSION]] == [it.command for it in plan.mission]
    assert all(a.same_as(b) for a, b in zip(peer.stored[MISSION], plan.mission, strict=True))
    out = tmp_path / "back.plan"
    res = session.command("plan", "download", "1", str(out))
    assert res.accepted, res
    back = load_plan(out)
    assert all(a.same_as(b) for a, b in zip(back.mission, plan.mission, strict=True))
    assert len(back.mission) == len(plan.mission)
    assert len(back.polygons) == 1
    assert back.circles[0].radius_m == pytest.approx(1.0)
    assert len(back.rally) == 1
    with session.locked():
        progress = session.fleet.missions.progress(1)
        assert len(progress.plans[MISSION]) == 7
        assert progress.plan_version >= 2  # uploaded, then downloaded


def test_lost_messages_are_sent_again(gcs: tuple[GcsSession, MissionPeer]) -> None:
    session, peer = gcs
    items = load_plan(EXAMPLE).mission
    peer.drop = {"MISSION_COUNT": 1, "MISSION_ITEM_INT": 2}
    protocol.upload(session, 1, items, MISSION, **FAST)
    assert len(peer.of("MISSION_COUNT")) == 2  # the first was lost: sent again after the timeout
    assert len(peer.stored[MISSION]) == 7
    peer.drop = {"MISSION_REQUEST_INT": 1, "MISSION_REQUEST_LIST": 1}
    got = protocol.download(session, 1, MISSION, **FAST)
    assert all(a.same_as(b) for a, b in zip(got, items, strict=True))


def test_a_refusal_names_the_result_and_the_reason(gcs: tuple[GcsSession, MissionPeer]) -> None:
    session, peer = gcs
    peer.deny_count = True
    with pytest.raises(protocol.MissionRefusedError) as err:
        protocol.upload(session, 1, load_plan(EXAMPLE).mission, MISSION, **FAST)
    assert err.value.result == mavlink.MAV_MISSION_DENIED
    assert "MAV_MISSION_DENIED (Mission rejected: vehicle is docked)" in str(err.value)
    res = session.command("plan", "upload", str(EXAMPLE), "1")
    assert not res.accepted
    assert res.result == mavlink.MAV_RESULT_DENIED
    assert "vehicle is docked" in res.reason


@pytest.mark.parametrize("mute", [False, True], ids=["silent", "dead link"])
def test_a_silent_vehicle_times_out_and_is_told_the_upload_is_cancelled(
    gcs: tuple[GcsSession, MissionPeer], mute: bool
) -> None:
    """No answer to the mission messages; muted, nothing at all is heard (the vehicle's clock
    stands: the wall's seconds count after vehicle_wait.STALL_S). Either way the upload ends
    after its 4 sends and the vehicle is told it is cancelled."""
    session, peer = gcs
    peer.silent = True
    peer.mute = mute
    with pytest.raises(protocol.MissionTimeoutError, match=r"no MISSION_REQUEST_INT 0 after 4 sends"):
        protocol.upload(session, 1, load_plan(EXAMPLE).mission, MISSION, **FAST)
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline and not peer.of("MISSION_ACK"):
        time.sleep(0.01)
    assert peer.of("MISSION_ACK")[-1].type == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert len(peer.of("MISSION_COUNT")) == 4
    if not mute:  # the console's download the same way (QGC's 1.5 s x 6)
        res = session.command("plan", "download", "1")
        assert res.result == NO_ACK


def test_resends_wait_the_vehicles_seconds(gcs: tuple[GcsSession, MissionPeer]) -> None:
    """A vehicle whose clock runs ten times faster than the wall (a lockstep SITL): a silent
    vehicle's MISSION_COUNT comes again after 2 s of its own time (the wall's 2 s would be 20)."""
    session, peer = gcs
    peer.clock_scale = 10.0
    peer.silent = True
    with pytest.raises(protocol.MissionTimeoutError, match=r"after 4 sends \(2 s of vehicle time each\)"):
        protocol.upload(session, 1, load_plan(EXAMPLE).mission, MISSION, timeout_s=2.0, retries=3)
    with peer.lock:
        sent_t = [t for kind, t in peer.arrivals if kind == "MISSION_COUNT"]
    gaps = [b - a for a, b in itertools.pairwise(sent_t)]
    print("MISSION_COUNT resent after (vehicle s)", [round(g, 2) for g in gaps])
    assert len(gaps) == 3
    assert all(1.7 <= g <= 8.0 for g in gaps), gaps  # 2 s, less one 0.2 s clock step, plus lag


def test_a_request_for_an_item_that_does_not_exist_ends_the_upload(
    gcs: tuple[GcsSession, MissionPeer],
) -> None:
    session, peer = gcs
    peer.ask_beyond = True
    with pytest.raises(protocol.MissionProtocolError, match=r"item 10 asked, the plan has 7"):
        protocol.upload(session, 1, load_plan(EXAMPLE).mission, MISSION, **FAST)


def test_commands_and_their_local_refusals(gcs: tuple[GcsSession, MissionPeer], tmp_path: Path) -> None:
    session, _peer = gcs
    bad = tmp_path / "bad.plan"
    bad.write_text('{"fileType": "Plan", "version": 1, "mission": {"version": 2, "items": [{"type": "X"}]}}')
    res = session.command("plan", "upload", str(bad), "1")
    assert not res.accepted
    assert "item 1: type must be SimpleItem or ComplexItem" in res.reason
    assert "no Cobot 7 heard" in session.command("plan", "download", "7").reason
    assert "none of upload, download, clear, show" in session.command("plan", "fly").reason
    shown = session.command("plan", "show", str(EXAMPLE))
    assert shown.accepted
    assert "7 mission items" in shown.reason
    assert "0 NAV_TAKEOFF 3 m; 1 DO_CHANGE_SPEED; 2 NAV_WAYPOINT 3 m" in shown.reason
    assert "none of start, pause, current" in session.command("mission", "go").reason
    assert session.command("plan", "upload", str(EXAMPLE)).accepted
    res = session.command("mission", "current", "3")
    assert res.accepted, res
    assert _peer.current == 3
    assert "usage: mission current SEQ" in session.command("mission", "current", "x").reason
    lost = session.command("mission", "current", "9")  # beyond the plan: PX4 answers nothing
    assert lost.result == NO_ACK
    assert session.command("plan", "clear").accepted  # the one Cobot heard


def test_a_mission_file_uploads_a_plan_and_flies_it(
    gcs: tuple[GcsSession, MissionPeer], tmp_path: Path
) -> None:
    session, peer = gcs
    (tmp_path / "square.plan").write_text(EXAMPLE.read_text())
    mission = parse_mission(
        """
[mission]
name = "square"
timeout_s = 20

[[step]]
plan = "square.plan"
args = [1]
until = "mission_done(1)"
""",
        str(tmp_path / "square.toml"),
    )
    result = run_mission(session, mission)
    assert result.ok, [s.line() for s in result.steps]
    assert peer.mode == px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION)
    with session.locked():
        assert session.fleet.missions.progress(1).reached == list(range(7))
    assert "  mission: 7 items, complete; fence: 5 items" in cobot_lines(session, 1)
    with session.locked():
        panel = cobot_panel(
            session.fleet.cobots[1], session.fleet.alarms, None, 0.0, session.fleet.missions.get(1).line()
        )
    assert "mission: 7 items, complete; fence: 5 items" in panel
    with session.locked():
        session.fleet.missions.progress(1).state = mavlink.MISSION_STATE_COMPLETE
    assert session.command("plan", "upload", str(EXAMPLE), "1").accepted
    with session.locked():  # a new plan: nothing of it reached or completed yet
        again = session.fleet.missions.get(1)
        assert again.reached == []
        assert again.state != mavlink.MISSION_STATE_COMPLETE
    session.close()
    rec = read_recording(tmp_path / "m.rrd")
    strips = rec.series("/world/plan/1", "LineStrips3D:strips")
    path = strips.values[-1][0]
    assert len(path) == 6  # takeoff, 4 waypoints, land: DO_CHANGE_SPEED has no position
    assert path[1][0] == pytest.approx(6.0, abs=0.01)  # the first waypoint: 6 m north
    assert path[1][1] == pytest.approx(0.0, abs=0.01)
    assert path[1][2] == pytest.approx(-3.0, abs=0.01)  # 3 m above home
    labels = rec.series("/world/plan/1/items", "Points3D:labels").values[-1]
    assert labels[0] == "0 NAV_TAKEOFF"
    fence = rec.series("/world/plan/1/fence", "LineStrips3D:strips").values[-1]
    assert len(fence) == 2  # the polygon and the circle
    texts = rec.event_texts()
    assert any("mission uploaded: 7 items" in t for t in texts)
    assert any("mission item 6 (NAV_LAND) reached" in t for t in texts)
    seqs = rec.series("/cobot/1/mission/current_seq", "Scalars:scalars").array()
    assert seqs.max() == 6
    recorder = new_recorder(CFG, GcsOptions(save_rrd=tmp_path / "replay.rrd"))
    replay_tlog(tmp_path / "m.tlog", recorder)  # the plan is in the traffic: a replay draws it too
    recorder.close()
    again = read_recording(tmp_path / "replay.rrd")
    assert again.series("/world/plan/1", "LineStrips3D:strips").values[-1] == strips.values[-1]
    assert again.series("/world/plan/1/items", "Points3D:labels").values[-1] == labels
    assert any("mission item 6 (NAV_LAND) reached" in t for t in again.event_texts())


def test_the_console_runs_plan_and_mission_commands(gcs: tuple[GcsSession, MissionPeer]) -> None:
    session, peer = gcs
    out = io.StringIO()
    console = Console(session, stdin=io.StringIO(), stdout=out)
    console.show_events = False
    console.onecmd(f"plan upload {EXAMPLE} 1")
    console.onecmd("mission start 1")
    console.onecmd("mission nowhere.toml")
    text = out.getvalue()
    assert "plan upload -> 1/1: ACCEPTED (7 mission items, 5 fence items, 1 rally item)" in text
    assert "mission start -> 1/1: ACCEPTED" in text
    assert "mission: nowhere.toml:" in text  # not start/pause: a mission file, as before
    assert peer.mode == px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_MISSION)
    assert console.completenames("pl") == ["plan"]
    assert console.complete_plan("up", "plan up", 0, 0) == ["upload"]


def test_an_upload_interrupted_half_way_is_cancelled(
    gcs: tuple[GcsSession, MissionPeer], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C in the console raises KeyboardInterrupt in the command: the vehicle is told
    OPERATION_CANCELLED at once instead of waiting out its own time-out, and keeps its plan."""
    session, peer = gcs
    protocol.upload(session, 1, load_plan(EXAMPLE).mission[:2], MISSION, **FAST)
    real_wait = protocol._Exchange.wait
    calls = 0

    def wait(self: Any, *args: Any) -> Any:
        nonlocal calls
        calls += 1
        if calls == 3:  # two items sent, the third asked: the operator presses Ctrl-C
            raise KeyboardInterrupt
        return real_wait(self, *args)

    monkeypatch.setattr(protocol._Exchange, "wait", wait)
    with pytest.raises(KeyboardInterrupt):
        protocol.upload(session, 1, load_plan(EXAMPLE).mission, MISSION, **FAST)
    deadline = time.monotonic() + 2.0
    while time.monotonic() < deadline and not peer.of("MISSION_ACK"):
        time.sleep(0.01)
    assert peer.of("MISSION_ACK")[-1].type == mavlink.MAV_MISSION_OPERATION_CANCELLED
    assert len(peer.stored[MISSION]) == 2  # the plan before stays whole
