"""Status at a glance and the GCS's own alarms, fed real dialect frames (no sockets): the lost
packets of a routed link (sequence gaps less what the companion withheld), the alarms raised and
cleared once each, the status panels, the state lanes and the events by level in the ``.rrd``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, geo_origin, new_recorder
from gcs.fleet.alarms import AlarmLimits, AlarmMonitor
from gcs.fleet.events import Kind, Level
from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import LinkStats
from gcs.session.sink import tick
from gcs.viz.readback import read_recording
from gcs.viz.status_views import cobot_panel
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

CFG = load_airframe("titan")
LOITER = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)


def _decode(frame: bytes) -> Any:
    return new_codec(255, 190).decode(bytearray(frame))


def _sent(codec: Any, msg: Any) -> Any:
    """Pack with the channel's sequence number and advance it (as ``MAVLink.send``)."""
    frame = msg.pack(codec)
    codec.seq = (codec.seq + 1) % 256
    return _decode(frame)


class Cobot:
    """A Cobot's frames with its own sequence (one MAVLink channel)."""

    def __init__(self, sysid: int) -> None:
        self.c: Any = new_codec(sysid, 1)

    def heartbeat(self, armed: bool = False, mode: int = LOITER) -> Any:
        flags = d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (d.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
        return _sent(self.c, self.c.heartbeat_encode(d.MAV_TYPE_QUADROTOR, 12, flags, mode, 4))

    def battery(self, pct: int) -> Any:
        m = self.c.sys_status_encode(0, 0, 0, 0, 15800, -1, pct, 0, 0, 0, 0, 0, 0)
        return _sent(self.c, m)

    def landed(self, state: int) -> Any:
        return _sent(self.c, self.c.extended_sys_state_encode(0, state))

    def skip(self, n: int) -> None:
        """``n`` frames that never arrive (their sequence numbers are used up)."""
        self.c.seq = (self.c.seq + n) % 256


class Companion:
    def __init__(self) -> None:
        self.c: Any = new_codec(191, 191)

    def configuration(self, withheld: tuple[int, int], config: int = 0, safety_stop: int = 0) -> Any:
        m = self.c.shapeshifter_configuration_encode(
            1_000_000, config, 1, 2, 1, 3, safety_stop, 0.0, [1, 2], list(withheld)
        )
        return _sent(self.c, m)


def test_lost_packets_are_the_gaps_less_what_the_router_withheld() -> None:
    """A router that answered 40 TIMESYNCs itself leaves 40 gaps that are not losses; 5 frames
    lost on the way are. Before the first report every gap counts (a direct link)."""
    fleet, cobot, comp = Fleet(255, geo_origin(CFG)), Cobot(1), Companion()
    fleet.apply(cobot.heartbeat(), 0.0)
    cobot.skip(3)
    fleet.apply(cobot.heartbeat(), 0.1)
    stats = fleet.links[(1, 1)]
    assert stats.lost == 3 == stats.gaps  # no router has spoken: a direct link
    fleet.apply(comp.configuration((1000, 0)), 0.2)  # the baseline: its counts since it started
    assert stats.lost == 0
    for k in range(40):  # 40 withheld (TIMESYNC answered by the companion) ...
        cobot.skip(1)
        fleet.apply(cobot.heartbeat(), 0.3 + 0.01 * k)
    cobot.skip(5)  # ... and 5 lost
    fleet.apply(cobot.heartbeat(), 0.8)
    assert stats.gaps == 3 + 45
    fleet.apply(comp.configuration((1040, 0)), 0.9)
    assert stats.lost == 5


def test_link_stats_without_a_router_count_every_gap_but_not_reordering() -> None:
    s = LinkStats()
    for seq in (250, 251, 254, 255, 3, 2):  # 2 gaps, then 3 across the wrap, then one late frame
        s.packet(seq, 0.0)
    assert s.lost == 2 + 3
    assert s.received == 6


def _fleet_with(cobot: Cobot, t_wall_s: float, pct: int) -> Fleet:
    fleet = Fleet(255, geo_origin(CFG))
    fleet.apply(cobot.heartbeat(armed=True), t_wall_s)
    fleet.apply(cobot.battery(pct), t_wall_s)
    return fleet


def test_alarms_are_raised_once_and_cleared() -> None:
    cobot = Cobot(1)
    fleet = _fleet_with(cobot, 0.0, 80)
    mon = AlarmMonitor(AlarmLimits(link_lost_s=3.0))
    assert mon.evaluate(fleet, 1.0) == []
    lost = mon.evaluate(fleet, 3.5)
    assert [(e.kind, e.level) for e in lost] == [(Kind.ALARM, Level.CRITICAL)]
    assert "link lost, no heartbeat for 3.5 s" in lost[0].text
    assert mon.evaluate(fleet, 4.0) == []  # standing: not raised again
    assert "4.0 s" in mon.standing(1)[0]  # the standing text follows the age
    fleet.apply(cobot.heartbeat(armed=True), 5.0)
    back = mon.evaluate(fleet, 5.1)
    assert [e.level for e in back] == [Level.INFO]
    assert "link back after 1.6 s" in back[0].text
    assert mon.standing(1) == []


@pytest.mark.parametrize(
    ("pcts", "expected"),
    [
        ((80, 14, 14, 15, 17), ["WARN: below its reserve, 14 %", "INFO: back above its reserve (15 %)"]),
        (
            (20, 6, 12, 40),
            [
                "CRITICAL: critical, 6 %",
                "INFO: back above 7 %",
                "WARN: below its reserve, 12 %",
                "INFO: back above its reserve (15 %)",
            ],
        ),
    ],
)
def test_battery_alarms_follow_px4s_low_and_critical_levels(
    pcts: tuple[int, ...], expected: list[str]
) -> None:
    cobot = Cobot(1)
    fleet = _fleet_with(cobot, 0.0, pcts[0])
    mon = AlarmMonitor()
    seen: list[str] = []
    for i, pct in enumerate(pcts):
        fleet.apply(cobot.battery(pct), 0.1 * i)
        fleet.apply(cobot.heartbeat(armed=True), 0.1 * i)
        for ev in mon.evaluate(fleet, 0.1 * i):
            seen.append(f"{ev.level.value}: {ev.text.split('battery ', 1)[1]}")
    assert [s.split(" (PX4")[0] for s in seen] == expected


def test_packet_loss_alarm_over_the_window() -> None:
    cobot = Cobot(1)
    fleet = Fleet(255, geo_origin(CFG))
    mon = AlarmMonitor(AlarmLimits(loss_window_s=2.0, loss_settle_s=0.5))
    raised = []
    for k in range(200):  # 100 Hz; a sixth lost during the second second
        t = 0.01 * k
        if 100 <= k < 200 and k % 5 == 0:
            cobot.skip(1)
        fleet.apply(cobot.heartbeat(), t)
        raised += mon.evaluate(fleet, t)
    assert [e.level for e in raised] == [Level.WARN]
    assert "losing" in raised[0].text


def test_no_loss_alarm_before_the_router_first_reports() -> None:
    """Through the companion the Cobot's sequence has a gap for every TIMESYNC it answered (250 a
    second in lockstep); until its first report (2 Hz) they cannot be told from losses, so the
    link is not judged before a report, or before 2 s without one (a direct link)."""
    cobot, comp = Cobot(1), Companion()
    fleet = Fleet(255, geo_origin(CFG))
    mon = AlarmMonitor()
    raised = []
    for k in range(50):  # 0.5 s at 100 Hz, a frame withheld after each one
        fleet.apply(cobot.heartbeat(), 0.01 * k)
        cobot.skip(1)
        raised += mon.evaluate(fleet, 0.01 * k)
    fleet.apply(comp.configuration((50, 0)), 0.5)
    for k in range(50, 300):
        fleet.apply(cobot.heartbeat(), 0.01 * k)
        cobot.skip(1)
        raised += mon.evaluate(fleet, 0.01 * k)
        if k % 50 == 0:
            fleet.apply(comp.configuration((k + 1, 0)), 0.01 * k)
    assert [e.text for e in raised if "losing" in e.text] == []
    direct, alone = Fleet(255, geo_origin(CFG)), Cobot(2)
    mon = AlarmMonitor()
    raised = []
    for k in range(300):  # no router: after 2 s every gap is a loss
        direct.apply(alone.heartbeat(), 0.01 * k)
        alone.skip(1)
        raised += mon.evaluate(direct, 0.01 * k)
    assert [e.level for e in raised if "losing" in e.text] == [Level.WARN]


def test_the_cobot_panel_says_what_qgc_shows() -> None:
    cobot = Cobot(1)
    fleet = _fleet_with(cobot, 10.0, 13)
    fleet.apply(cobot.landed(d.MAV_LANDED_STATE_IN_AIR), 10.0)
    mon = AlarmMonitor()
    mon.evaluate(fleet, 14.0)
    text = cobot_panel(fleet.cobots[1], mon, "12.0 s: takeoff: DENIED", 14.0)
    assert "### Cobot 1: AUTO.LOITER" in text
    assert "**ARMED**, in air" in text
    assert "battery: 13 %, 15.80 V" in text
    assert "link: **LOST**, no heartbeat for 4.0 s" in text
    assert "**ALARM** Cobot 1: link lost" in text
    assert "**ALARM** Cobot 1: battery below its reserve, 13 %" in text
    assert "last warning: 12.0 s: takeoff: DENIED" in text


def test_the_recording_has_panels_lanes_and_events_by_level(tmp_path: Path) -> None:
    """Through the recorder as the live GCS runs it: a Cobot arms, takes off, its battery falls
    below the reserve, its link goes quiet; the companion docks and stops for safety."""
    out = tmp_path / "status.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=out))
    cobot, comp = Cobot(1), Companion()
    t = 0.0
    for step in range(40):  # 10 s at 4 Hz
        t = 0.25 * step
        armed = step >= 8
        recorder.handle(cobot.heartbeat(armed=armed), t)
        recorder.handle(
            cobot.landed(d.MAV_LANDED_STATE_IN_AIR if step >= 12 else d.MAV_LANDED_STATE_ON_GROUND), t
        )
        recorder.handle(cobot.battery(50 if step < 20 else 12), t)
        recorder.handle(
            comp.configuration((0, 0), config=2 if step >= 16 else 0, safety_stop=int(step >= 30)), t
        )
        tick(recorder.fleet, recorder, t)
        if step in (4, 36):  # the demo's phases: begin one, end it
            recorder.log_phase("1 survey" if step == 4 else "", "phase", t)
    for k in range(1, 9):  # then 4 s of silence from the Cobot (the companion still talks)
        recorder.handle(comp.configuration((0, 0), config=2, safety_stop=1), t + 0.5 * k)
        tick(recorder.fleet, recorder, t + 0.5 * k)
    recorder.close()
    rec = read_recording(out)
    lanes = {
        e: [v[0] for v in rec.temporal[e]["StateChange:state"].values]
        for e in rec.temporal
        if e.startswith("/state/")
    }
    assert lanes["/state/cobot/1/armed"] == ["disarmed", "ARMED"]
    assert lanes["/state/cobot/1/mode"] == ["AUTO.LOITER"]
    assert lanes["/state/cobot/1/landed"] == ["ON_GROUND", "IN_AIR"]
    assert lanes["/state/pair/configuration"] == ["SINGLE_FLIGHT", "DOCKED"]
    assert lanes["/state/pair/safety_stop"] == ["SAFETY STOP"]
    assert lanes["/state/mission/phase"] == ["1 survey", ""]  # "" ends the lane's band
    assert "/state/cobot/1/mode" in rec.static  # the lanes' colours
    by_level: dict[str, list[str]] = {}
    for _t, level, text in rec.events():
        by_level.setdefault(level, []).append(text)
    assert any("battery below its reserve, 12 %" in x for x in by_level["WARN"])
    assert any("link lost" in x for x in by_level["CRITICAL"])
    assert any("safety stop" in x for x in by_level["CRITICAL"])
    assert not any(level == "INFO" for level, texts in by_level.items() for x in texts if "link lost" in x)
    docs = rec.temporal["/status/cobot/1"]["TextDocument:text"].values
    last = str(docs[-1][0])
    assert "link: **LOST**" in last
    assert "battery: 12 %" in last
    assert "**ARMED**, in air" in last
    pair = str(rec.temporal["/status/pair"]["TextDocument:text"].values[-1][0])
    assert "### Pair: DOCKED" in pair
    assert "**SAFETY STOP**" in pair
    assert len(docs) < 40  # logged when the text changed, not on every tick
    assert math.isfinite(rec.temporal["/status/cobot/1"]["TextDocument:text"].t_vehicle_s[-1])
