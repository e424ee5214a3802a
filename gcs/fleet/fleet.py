"""The GCS's picture of every system, updated message by message (pure: no I/O, no clock).

``Fleet.apply(msg, t_wall_s)`` takes one decoded message (incoming, or one the GCS itself sent:
those have ``srcSystem == gcs_sysid``) and updates the tracks; discrete changes are appended to
``events`` for whoever drains them (the rerun recorder, the console). Live and replay call the
same method with the same arguments, so they reach the same state. What plain telemetry says about
a Cobot is in ``track_updates.py``; here are the messages that raise events (heartbeat: mode,
arming; landed state; docking; texts; acks; the companion's configuration) and the GCS's own.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from typing import Any

from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink

from .alarms import AlarmMonitor
from .events import Event, Kind, Level, severity_level
from .goals import GoalWatch
from .ground_map import GroundMap, GroundPoint
from .mission_track import MSGIDS as MISSION_MSGIDS
from .mission_track import OUTGOING_MSGIDS as MISSION_OUTGOING_MSGIDS
from .mission_track import MissionTracks
from .names import command_name, config_name, landed_name, result_name
from .statustext import TextJoiner
from .track_updates import UPDATES
from .tracks import AckRecord, CobotTrack, CompanionTrack, GeoOrigin, LinkStats

_ON_GROUND = mavlink.MAV_LANDED_STATE_ON_GROUND

MAV_TYPE_GCS = mavlink.MAV_TYPE_GCS
MAV_TYPE_ONBOARD_CONTROLLER = mavlink.MAV_TYPE_ONBOARD_CONTROLLER
AUTOPILOT_COMPID = 1
_ARMED = mavlink.MAV_MODE_FLAG_SAFETY_ARMED
_FAILSAFE_MODES = ("AUTO.RTL", "AUTO.LAND", "AUTO.LOITER")
_MODE_COMMANDS = {
    mavlink.MAV_CMD_DO_SET_MODE,
    mavlink.MAV_CMD_NAV_TAKEOFF,
    mavlink.MAV_CMD_NAV_LAND,
    mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH,
    mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
    mavlink.MAV_CMD_DO_REPOSITION,  # with MAV_DO_REPOSITION_FLAGS_CHANGE_MODE: PX4 goes to AUTO.LOITER
}
# Vehicle time (the Cobot's own clock) within which a mode change counts as the GCS's command's
# doing, or as the companion's hand-back after a pair procedure: in a SITL faster than real time a
# wall-clock window would take in whole later phases of a flight.
_COMMANDED_WINDOW_S = 5.0
_PROCEDURES = (mavlink.SHAPESHIFTER_CONFIG_DOCKING, mavlink.SHAPESHIFTER_CONFIG_UNDOCKING)
# A vehicle time past this is not a clock (PX4 counts from boot; even Unix time stays below it):
# a corrupted frame. It is not taken, so that one frame cannot push the GCS's vehicle time past
# what a recording's timeline holds (rerun: 2^63 ns, 292 years).
MAX_VEHICLE_TIME_S = 4.0e9


class Fleet:
    """Every Cobot, the companion, the acks and the link statistics."""

    def __init__(self, gcs_sysid: int = 255, origin: GeoOrigin | None = None) -> None:
        self.gcs_sysid = gcs_sysid
        self.origin = origin
        self.cobots: dict[int, CobotTrack] = {}
        self.companion: CompanionTrack | None = None
        self.t_vehicle_s = 0.0
        self.bad_vehicle_times = 0  # messages whose vehicle time is past MAX_VEHICLE_TIME_S
        self.t_wall_s = math.nan
        self.acks: deque[AckRecord] = deque(maxlen=256)
        self.ack_count = 0
        self.links: dict[tuple[int, int], LinkStats] = {}
        self.events: list[Event] = []
        self.texts: deque[tuple[float, int, int, str]] = deque(maxlen=256)  # (wall, sysid, severity, text)
        self.roll_setpoint_P_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.messages_seen = 0
        self._texts = TextJoiner()
        self._mode_command_at: dict[int, float] = {}  # sysid -> its vehicle time at the last mode command
        self._pair_procedure_at: dict[int, float] = {}  # sysid -> its vehicle time at DOCKING/UNDOCKING
        self.goals = GoalWatch()  # where each Cobot was sent: "arrived" and progress events
        self.missions = MissionTracks(gcs_sysid)  # plans, progress, the mission protocol's inbox
        self.alarms = AlarmMonitor()  # the GCS's own alarms, checked by check_alarms
        self.ground = GroundMap()  # the companion's C_rr estimates along the track
        # Called with each new estimate (the operator's ``route``: gcs/planner/replan.py); what it
        # returns (a replan, a failure) becomes a MISSION event.
        self.ground_watch: Callable[[GroundPoint], str | None] | None = None
        self._next_alarm_check_wall = -math.inf
        self._handlers: dict[int, Callable[[Any, CobotTrack], None]] = {
            mavlink.MAVLINK_MSG_ID_HEARTBEAT: self._heartbeat,
            mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: self._extended_sys_state,
            mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: self._dock_status,
            mavlink.MAVLINK_MSG_ID_STATUSTEXT: self._statustext,
            mavlink.MAVLINK_MSG_ID_COMMAND_ACK: self._command_ack,
        }

    # -- entry point -------------------------------------------------------------------------

    def apply(self, msg: Any, t_wall_s: float) -> CobotTrack | None:
        """Update from one message; returns the Cobot it concerned (None for others)."""
        self.messages_seen += 1
        self.t_wall_s = t_wall_s
        sysid = msg._header.srcSystem
        compid = msg._header.srcComponent
        key = (sysid, compid)
        link = self.links.get(key)
        if link is None:
            link = self.links[key] = LinkStats()
        link.packet(msg._header.seq, t_wall_s)
        mid = msg._header.msgId
        if sysid == self.gcs_sysid:
            self._outgoing(msg, mid)
            return None
        if mid in MISSION_MSGIDS:  # from the vehicle, or from a companion answering in its name
            for note in self.missions.incoming(msg, mid, sysid, compid, t_wall_s):
                self._event(*note)
            return self.cobots.get(sysid)
        comp = self.companion
        if mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION:
            self._configuration(msg, sysid, compid)
            return None
        if compid != AUTOPILOT_COMPID or (comp is not None and key == (comp.sysid, comp.compid)):
            if mid == mavlink.MAVLINK_MSG_ID_HEARTBEAT and msg.type == MAV_TYPE_ONBOARD_CONTROLLER:
                self._companion(sysid, compid).last_heartbeat_wall_s = t_wall_s
            elif mid == mavlink.MAVLINK_MSG_ID_STATUSTEXT:
                self._statustext_event(sysid, msg, t_wall_s)
            elif mid == mavlink.MAVLINK_MSG_ID_COMMAND_ACK:
                self._record_ack(msg, sysid, compid, t_wall_s)
            elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE:
                lead = self.cobots.get(comp.imu_sysid) if comp is not None else None
                point = self.ground.add(msg, lead.offset_ned_m if lead is not None else (0.0, 0.0, 0.0))
                if point is not None and self.ground_watch is not None:
                    said = self.ground_watch(point)
                    if said:
                        self._event(sysid, Kind.MISSION, Level.WARN, said)
            elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND:
                target = self.cobots.get(msg.target_system)
                if target is not None:
                    s = msg.rotor_speed
                    target.rotor_cmd_rad_s = (s[0], s[1], s[2], s[3])
            return None
        if mid == mavlink.MAVLINK_MSG_ID_HEARTBEAT and msg.type == MAV_TYPE_ONBOARD_CONTROLLER:
            self._companion(sysid, compid).last_heartbeat_wall_s = t_wall_s
            return None
        track = self.cobots.get(sysid)
        if track is None:
            track = self.cobots[sysid] = CobotTrack(sysid)
        update = UPDATES.get(mid)
        if update is not None:
            t_s = update(msg, track, self.origin)
            if t_s is not None:
                self._vehicle_time(track, t_s)
        else:
            handler = self._handlers.get(mid)
            if handler is not None:
                handler(msg, track)
        if sysid in self.goals.active:
            for note in self.goals.update(track):
                self._event(*note)
        return track

    def check_alarms(self, t_wall_s: float, period_s: float = 0.5) -> None:
        """The GCS's own alarms (``alarms.py``), at most every ``period_s`` of wall time; their
        events join ``events``. The session's loop calls it (replay: every record)."""
        if t_wall_s < self._next_alarm_check_wall:
            return
        self._next_alarm_check_wall = t_wall_s + period_s
        self.events.extend(self.alarms.evaluate(self, t_wall_s))

    def drain_events(self) -> list[Event]:
        out, self.events = self.events, []
        return out

    def acks_since(self, index: int) -> list[AckRecord]:
        """Acks with ``index`` greater than or equal to the given one, oldest first."""
        return [a for a in self.acks if a.index >= index]

    def cobot(self, sysid: int) -> CobotTrack:
        """The track of ``sysid``; KeyError names the systems that are known."""
        try:
            return self.cobots[sysid]
        except KeyError:
            known = ", ".join(str(s) for s in sorted(self.cobots)) or "none yet"
            raise KeyError(f"no Cobot with sysid {sysid} (known: {known})") from None

    # -- helpers -----------------------------------------------------------------------------

    def _event(self, sysid: int, kind: Kind, level: Level, text: str) -> None:
        self.events.append(Event(self.t_vehicle_s, self.t_wall_s, sysid, kind, level, text))

    def _vehicle_time(self, track: CobotTrack, t_s: float) -> None:
        if not 0.0 <= t_s <= MAX_VEHICLE_TIME_S:  # not a clock: a corrupted frame, counted
            self.bad_vehicle_times += 1
            return
        track.t_vehicle_s = t_s
        self.t_vehicle_s = max(self.t_vehicle_s, t_s)

    def _companion(self, sysid: int, compid: int) -> CompanionTrack:
        comp = self.companion
        if comp is None or (comp.sysid, comp.compid) != (sysid, compid):
            comp = self.companion = CompanionTrack(sysid, compid)
            self._event(sysid, Kind.LINK, Level.INFO, f"companion found (sysid {sysid}, compid {compid})")
        return comp

    # -- outgoing (the GCS's own messages, recorded in the tlog too) -------------------------

    def _outgoing(self, msg: Any, mid: int) -> None:
        if mid == mavlink.MAVLINK_MSG_ID_COMMAND_LONG:
            self.goals.command(msg, mid, self.origin)
            if msg.command in _MODE_COMMANDS:
                self._mode_command(msg.target_system)
            if msg.confirmation == 0:
                p = [msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7]
                shown = ", ".join("nan" if math.isnan(x) else f"{x:g}" for x in p)
                self._event(
                    msg.target_system,
                    Kind.COMMAND,
                    Level.INFO,
                    f"sent {command_name(msg.command)}({shown}) to "
                    f"{msg.target_system}/{msg.target_component}",
                )
        elif mid == mavlink.MAVLINK_MSG_ID_COMMAND_INT:  # no confirmation counter: every send
            self.goals.command(msg, mid, self.origin)
            if msg.command in _MODE_COMMANDS:
                self._mode_command(msg.target_system)
            p = [msg.param1, msg.param2, msg.param3, msg.param4]
            shown = ", ".join("nan" if math.isnan(x) else f"{x:g}" for x in p)
            self._event(
                msg.target_system,
                Kind.COMMAND,
                Level.INFO,
                f"sent {command_name(msg.command)}({shown}, x={msg.x}, y={msg.y}, z={msg.z:g}, "
                f"frame {msg.frame}) to {msg.target_system}/{msg.target_component}",
            )
        elif mid in MISSION_OUTGOING_MSGIDS:
            for note in self.missions.outgoing(msg, mid):
                self._event(*note)
        elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT:
            self.roll_setpoint_P_rad_s = (msg.body_rate_x, msg.body_rate_y, msg.body_rate_z)

    # -- vehicle messages --------------------------------------------------------------------

    def _heartbeat(self, msg: Any, t: CobotTrack) -> None:
        first = t.heartbeats == 0
        t.heartbeats += 1
        t.last_heartbeat_wall_s = self.t_wall_s
        t.mav_type = msg.type
        t.autopilot = msg.autopilot
        if first:
            self._event(t.sysid, Kind.LINK, Level.INFO, f"Cobot {t.sysid} found (type {msg.type})")
        armed = bool(msg.base_mode & _ARMED)
        if armed != t.armed or first:
            if not first or armed:
                self._event(t.sysid, Kind.ARMED, Level.INFO, "armed" if armed else "disarmed")
            t.armed = armed
        if msg.custom_mode != t.custom_mode or first:
            old = t.mode
            t.custom_mode = msg.custom_mode
            t.mode = px4_modes.mode_name(msg.custom_mode)
            if not first:
                commanded = (
                    t.t_vehicle_s - self._mode_command_at.get(t.sysid, -math.inf) < _COMMANDED_WINDOW_S
                )
                if t.mode in _FAILSAFE_MODES and not commanded and self._handed_back(t):
                    self._event(t.sysid, Kind.MODE, Level.INFO, f"mode {old} -> {t.mode} (by the companion)")
                elif t.mode in _FAILSAFE_MODES and not commanded:
                    self._event(t.sysid, Kind.FAILSAFE, Level.WARN, f"mode {old} -> {t.mode} (not commanded)")
                else:
                    self._event(t.sysid, Kind.MODE, Level.INFO, f"mode {old} -> {t.mode}")
        if msg.system_status != t.system_status:
            if msg.system_status >= mavlink.MAV_STATE_CRITICAL and not first:
                self._event(t.sysid, Kind.FAILSAFE, Level.ERROR, f"system status {msg.system_status}")
            t.system_status = msg.system_status

    def _handed_back(self, t: CobotTrack) -> bool:
        """A switch to AUTO.LOITER that the companion made: it hands the top Cobot back in Hold at
        the end of an undocking or an aborted docking (while DOCKING/UNDOCKING, or the HEARTBEAT
        that shows it up to _COMMANDED_WINDOW_S of the Cobot's vehicle time after)."""
        c = self.companion
        if c is None or t.mode != "AUTO.LOITER" or t.sysid not in (c.top_sysid, c.base_sysid):
            return False
        return t.t_vehicle_s - self._pair_procedure_at.get(t.sysid, -math.inf) < _COMMANDED_WINDOW_S

    def _mode_command(self, sysid: int) -> None:
        """The GCS sent ``sysid`` a command that changes its mode (0: every Cobot)."""
        for s in self.cobots if sysid == 0 else (sysid,):
            track = self.cobots.get(s)
            self._mode_command_at[s] = track.t_vehicle_s if track is not None else 0.0

    def _extended_sys_state(self, msg: Any, t: CobotTrack) -> None:
        if msg.landed_state != t.landed_state:
            if t.landed_state != mavlink.MAV_LANDED_STATE_UNDEFINED or msg.landed_state != _ON_GROUND:
                self._event(t.sysid, Kind.LANDED, Level.INFO, landed_name(msg.landed_state).lower())
            t.landed_state = msg.landed_state

    def _dock_status(self, msg: Any, t: CobotTrack) -> None:
        self._vehicle_time(t, msg.time_usec * 1e-6)
        d = t.dock
        engaged = (msg.pem_state[0] == 1, msg.pem_state[1] == 1)
        docked = bool(msg.docked)
        if d.seen and (engaged != d.pem_engaged or docked != d.docked):
            pem = "/".join("engaged" if e else "released" for e in engaged)
            state = f"docked to {msg.partner_sysid}" if docked else "not docked"
            self._event(t.sysid, Kind.DOCK, Level.INFO, f"PEMs {pem}, {state}")
        d.seen = True
        d.pem_engaged = engaged
        d.contact = (bool(msg.contact[0]), bool(msg.contact[1]))
        d.holding_force_N = (float(msg.holding_force_n[0]), float(msg.holding_force_n[1]))
        d.partner_sysid = msg.partner_sysid
        d.docked = docked
        d.dock_pose = bool(msg.dock_pose)

    def _statustext(self, msg: Any, t: CobotTrack) -> None:
        text = self._statustext_event(t.sysid, msg, self.t_wall_s)
        if text is not None:
            t.texts.append((self.t_wall_s, msg.severity, text))

    def _statustext_event(self, sysid: int, msg: Any, t_wall_s: float) -> str | None:
        """Record a STATUSTEXT (chunks of a long one joined, ``statustext.TextJoiner``); returns
        the text once complete."""
        text = self._texts.add(sysid, msg)
        if text is None:
            return None
        self.texts.append((t_wall_s, sysid, msg.severity, text))
        kind = Kind.FAILSAFE if "failsafe" in text.lower() else Kind.TEXT
        level = severity_level(msg.severity)
        if kind is Kind.FAILSAFE and level in (Level.INFO, Level.DEBUG):
            level = Level.WARN
        self._event(sysid, kind, level, text)
        return text

    def _command_ack(self, msg: Any, t: CobotTrack) -> None:
        self._record_ack(msg, t.sysid, AUTOPILOT_COMPID, self.t_wall_s)

    def _record_ack(self, msg: Any, sysid: int, compid: int, t_wall_s: float) -> None:
        rec = AckRecord(
            self.ack_count,
            t_wall_s,
            sysid,
            compid,
            msg.command,
            msg.result,
            msg.progress,
            msg.result_param2,
            msg.target_system,
            msg.target_component,
        )
        self.ack_count += 1
        self.acks.append(rec)
        if compid == AUTOPILOT_COMPID and msg.target_system in (0, self.gcs_sysid):
            mode_command = msg.command in _MODE_COMMANDS
            self.goals.ack(sysid, msg.command, msg.result, mode_command, self.cobots.get(sysid))
        ok = msg.result in (mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_IN_PROGRESS)
        text = f"{command_name(msg.command)}: {result_name(msg.result)}"
        self._event(sysid, Kind.ACK if ok else Kind.REFUSAL, Level.INFO if ok else Level.WARN, text)

    # -- companion ---------------------------------------------------------------------------

    def _configuration(self, msg: Any, sysid: int, compid: int) -> None:
        comp = self._companion(sysid, compid)
        if msg.time_usec < 1e15:
            comp.t_vehicle_s = msg.time_usec * 1e-6
        if comp.seen_configuration:
            if msg.configuration != comp.configuration:
                self._event(
                    sysid,
                    Kind.CONFIG,
                    Level.INFO,
                    f"configuration {config_name(comp.configuration)} -> {config_name(msg.configuration)}",
                )
            if msg.safety_stop and not comp.safety_stop:
                self._event(
                    sysid, Kind.ALARM, Level.CRITICAL, "companion safety stop: the pair holds zero torque"
                )
            elif comp.safety_stop and not msg.safety_stop:
                self._event(sysid, Kind.ALARM, Level.INFO, "companion safety stop cleared")
            lost = comp.link_ok & ~msg.link_ok
            for i in range(8):
                if lost >> i & 1:
                    self._event(sysid, Kind.LINK, Level.WARN, f"companion lost its link to Cobot {i}")
        else:
            self._event(sysid, Kind.CONFIG, Level.INFO, f"configuration {config_name(msg.configuration)}")
        comp.seen_configuration = True
        comp.configuration = msg.configuration
        if msg.configuration in _PROCEDURES:
            for s in (msg.top_sysid, msg.base_sysid):
                if s in self.cobots:
                    self._pair_procedure_at[s] = self.cobots[s].t_vehicle_s
        comp.imu_sysid = msg.imu_sysid
        comp.base_sysid = msg.base_sysid
        comp.top_sysid = msg.top_sysid
        comp.link_ok = msg.link_ok
        comp.safety_stop = bool(msg.safety_stop)
        comp.rolled_distance_m = msg.rolled_distance
        comp.cobot_sysid = tuple(msg.cobot_sysid)
        comp.frames_withheld = tuple(msg.frames_withheld)
        comp.max_roll_rate_rad_s = msg.max_roll_rate if msg.max_roll_rate > 0.0 else math.nan
        for cobot, withheld in zip(comp.cobot_sysid, comp.frames_withheld, strict=True):
            stats = self.links.get((cobot, AUTOPILOT_COMPID)) if cobot else None
            if stats is not None:
                stats.withheld_report(withheld)
