"""Progress and "arrived" events for goto, takeoff and land (``gcs/fleet/goals.py``), and the
companion's hand-back to AUTO.LOITER after undocking told apart from a failsafe. The fleet is fed
the frames both ways as the live GCS and a replay feed it (the GCS's own commands included)."""

from __future__ import annotations

import math
from typing import Any

from gcs.fleet.events import Event, Kind
from gcs.fleet.fleet import Fleet
from gcs.synthetic import TITAN_ORIGIN
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

GCS, COBOT, COMP = new_codec(255, 190), new_codec(1, 1), new_codec(191, 191)
LOITER = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
TAKEOFF = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_TAKEOFF)
OFFBOARD = px4_modes.custom_mode(px4_modes.MAIN_OFFBOARD, 0)


class Feed:
    def __init__(self) -> None:
        self.fleet = Fleet(255, TITAN_ORIGIN)
        self.events: list[Event] = []
        self.t_s = 0.0
        self.heartbeat(LOITER)

    def __call__(self, codec: Any, msg: Any) -> None:
        frame = msg.pack(codec)
        decoded = new_codec().parse_buffer(frame)
        assert decoded
        for m in decoded:
            self.fleet.apply(m, 1000.0 + self.t_s)
        self.events += self.fleet.drain_events()

    def heartbeat(self, mode: int, sysid_codec: Any = COBOT) -> None:
        armed = mavlink.MAV_MODE_FLAG_SAFETY_ARMED | mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        self(sysid_codec, sysid_codec.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4,
                                                       armed, mode, 4))  # fmt: skip

    def position(self, n: float, e: float, d: float, v: float = 0.0) -> None:
        self(COBOT, COBOT.local_position_ned_encode(round(self.t_s * 1000), n, e, d, v, 0.0, 0.0))

    def landed(self, state: int) -> None:
        self(COBOT, COBOT.extended_sys_state_encode(0, state))

    def ack(self, command: int, result: int = mavlink.MAV_RESULT_ACCEPTED) -> None:
        self(COBOT, COBOT.command_ack_encode(command, result, 0, 0, 255, 190))

    def progress(self) -> list[str]:
        return [e.text for e in self.events if e.kind is Kind.PROGRESS]


def _goto(feed: Feed, n: float, e: float, d: float) -> None:
    lat, lon, alt = TITAN_ORIGIN.to_geo(n, e, d)
    x, y = round(lat * 1e7), round(lon * 1e7)
    cmd = mavlink.MAV_CMD_DO_REPOSITION
    frame = mavlink.MAV_FRAME_GLOBAL
    feed(GCS, GCS.command_int_encode(1, 1, frame, cmd, 0, 0, -1, 1, 0, math.nan, x, y, alt))


def test_goto_reports_progress_then_arrival() -> None:
    feed = Feed()
    feed.position(0.0, 0.0, -3.0)
    _goto(feed, 6.0, 0.0, -3.0)
    feed.ack(mavlink.MAV_CMD_DO_REPOSITION)
    for k in range(121):  # 12 s at 10 Hz: 0.5 m/s for 12 s covers the 6 m
        feed.t_s = 0.1 * k
        n = min(6.0, 0.05 * k)
        feed.position(n, 0.0, -3.0, 0.5 if n < 6.0 else 0.0)
    texts = feed.progress()
    assert texts[0].startswith("goto: 3.5 m to go")  # 5 s in: 2.5 m flown
    assert texts[1].startswith("goto: 1.0 m to go")
    assert texts[-1].startswith("goto: arrived at N 6.0 E 0.0 D -3.0 m (0.00 m off) after 12.0 s")
    assert len(texts) == 3
    assert not feed.fleet.goals.active


def test_takeoff_to_an_altitude_and_to_mis_takeoff_alt() -> None:
    feed = Feed()
    feed.position(0.0, 0.0, 0.0)
    home_amsl = TITAN_ORIGIN.alt_m
    feed(GCS, GCS.command_long_encode(1, 1, mavlink.MAV_CMD_NAV_TAKEOFF, 0, *[math.nan] * 6, home_amsl + 3.0))
    feed.ack(mavlink.MAV_CMD_NAV_TAKEOFF)
    for k in range(40):
        feed.t_s = 0.1 * k
        feed.position(0.0, 0.0, -min(3.0, 0.1 * k))
    assert feed.progress()[-1].startswith("takeoff: reached 2.7 m")  # within 0.3 m

    again = Feed()  # no altitude: done when PX4 leaves AUTO.TAKEOFF in the air
    again(GCS, GCS.command_long_encode(1, 1, mavlink.MAV_CMD_NAV_TAKEOFF, 0, *[math.nan] * 7))
    again.ack(mavlink.MAV_CMD_NAV_TAKEOFF)
    again.heartbeat(TAKEOFF)
    again.landed(mavlink.MAV_LANDED_STATE_TAKEOFF)
    again.position(0.0, 0.0, -2.0)
    assert again.progress() == []
    again.landed(mavlink.MAV_LANDED_STATE_IN_AIR)
    again.heartbeat(LOITER)
    assert again.progress()[-1].startswith("takeoff: reached 2.0 m")


def test_a_goto_taken_over_by_another_mode_ends_early() -> None:
    feed = Feed()
    feed.position(0.0, 0.0, -3.0)
    _goto(feed, 6.0, 0.0, -3.0)
    feed.ack(mavlink.MAV_CMD_DO_REPOSITION)
    feed.heartbeat(LOITER)
    feed.t_s = 1.0
    feed.position(2.0, 0.0, -3.0, 0.5)
    feed.heartbeat(OFFBOARD)  # the companion takes the top over for docking
    assert feed.progress() == ["goto: ended in OFFBOARD before it got there (4.0 m to go, |v| 0.5 m/s)"]
    assert not feed.fleet.goals.active


def test_land_ends_on_the_ground_and_a_refused_goto_has_no_goal() -> None:
    feed = Feed()
    feed.landed(mavlink.MAV_LANDED_STATE_IN_AIR)
    feed.position(1.0, 1.0, -2.0)
    feed(GCS, GCS.command_long_encode(1, 1, mavlink.MAV_CMD_NAV_LAND, 0, 0, 0, 0, *[math.nan] * 4))
    feed.ack(mavlink.MAV_CMD_NAV_LAND)
    feed.landed(mavlink.MAV_LANDED_STATE_ON_GROUND)
    assert feed.progress()[-1].startswith("land: on the ground")

    _goto(feed, 6.0, 0.0, -3.0)
    feed.ack(mavlink.MAV_CMD_DO_REPOSITION, mavlink.MAV_RESULT_DENIED)
    feed.position(6.0, 0.0, -3.0)
    assert not feed.fleet.goals.active
    assert not any("arrived" in t for t in feed.progress())


def _configuration(feed: Feed, config: int) -> None:
    msg = COMP.shapeshifter_configuration_encode(1_000_000, config, 1, 2, 1, 3, 0, 0.0, (1, 2), (0, 0), 4.0)
    feed(COMP, msg)


def test_the_companions_hand_back_after_undocking_is_not_a_failsafe() -> None:
    feed = Feed()
    feed(COMP, COMP.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID,
                                     0, 0, 4))  # fmt: skip
    feed.heartbeat(OFFBOARD)
    _configuration(feed, mavlink.SHAPESHIFTER_CONFIG_UNDOCKING)
    feed.t_s = 0.4
    _configuration(feed, mavlink.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT)
    feed.t_s = 1.3
    feed.heartbeat(LOITER)  # the top, handed back in Hold by the companion
    assert not [e for e in feed.events if e.kind is Kind.FAILSAFE]
    modes = [e.text for e in feed.events if e.kind is Kind.MODE]
    assert modes[-1] == "mode OFFBOARD -> AUTO.LOITER (by the companion)"

    feed.heartbeat(OFFBOARD)
    feed.t_s = 20.0  # long after, on the Cobot's clock: nobody asked for Hold
    feed.position(0.0, 0.0, -3.0)
    feed.heartbeat(LOITER)
    failsafes = [e.text for e in feed.events if e.kind is Kind.FAILSAFE]
    assert failsafes == ["mode OFFBOARD -> AUTO.LOITER (not commanded)"]


def test_mode_windows_are_on_the_cobots_clock_not_the_wall() -> None:
    """A SITL in lockstep flies many seconds of vehicle time in one of wall time: the operator's
    Hold sent before a whole undocking does not make the companion's hand-back at its end
    "commanded" (a plain mode change), and the hand-back is told by the Cobot's clock too."""
    feed = Feed()
    feed(COMP, COMP.heartbeat_encode(mavlink.MAV_TYPE_ONBOARD_CONTROLLER, mavlink.MAV_AUTOPILOT_INVALID,
                                     0, 0, 4))  # fmt: skip

    def at(t_vehicle_s: float) -> None:  # the Cobot's clock; the wall stays within one second
        feed(COBOT, COBOT.local_position_ned_encode(round(t_vehicle_s * 1000), 0.0, 0.0, -3.0, 0, 0, 0))
        feed.t_s += 0.02

    at(1.0)
    feed(GCS, GCS.command_long_encode(1, 1, mavlink.MAV_CMD_DO_SET_MODE, 0, 1, 4, 3, 0, 0, 0, 0))  # Hold
    feed.heartbeat(LOITER)
    at(2.0)
    feed.heartbeat(OFFBOARD)  # the companion takes the top over
    for t in (3.0, 10.0, 20.0, 29.6):
        at(t)
        _configuration(feed, mavlink.SHAPESHIFTER_CONFIG_UNDOCKING)
    at(30.0)
    _configuration(feed, mavlink.SHAPESHIFTER_CONFIG_SINGLE_FLIGHT)
    feed.heartbeat(LOITER)
    assert feed.t_s < 1.0
    modes = [e.text for e in feed.events if e.kind is Kind.MODE]
    assert modes[-1] == "mode OFFBOARD -> AUTO.LOITER (by the companion)", modes
    assert not [e for e in feed.events if e.kind is Kind.FAILSAFE]
