"""Status at a glance: a panel per Cobot and one for the pair (markdown ``TextDocument``s, the
current values as QGroundControl's toolbar shows them), and the state lanes of the timeline
(``StateChange``: each Cobot's mode, armed and landed state, the pair's configuration and safety
stop, the mission's phase), so one can see when each changed.

States are logged when a message changes them, at that message's vehicle time (so a replay of
the tlog logs the same lanes); the panels are rendered on the recorder's health ticks and logged
only when their text changed. The last warning of each system comes from the events the recorder
logs (``note_event``).
"""

from __future__ import annotations

import math

import rerun as rr

from gcs.fleet.alarms import AlarmMonitor
from gcs.fleet.events import Event, Level
from gcs.fleet.fleet import Fleet
from gcs.fleet.names import config_name, landed_name
from gcs.fleet.tracks import CobotTrack, CompanionTrack

from . import entities as ent
from .scene import at

_GREEN, _BLUE, _AMBER, _RED, _GREY, _PURPLE = (
    0x2E7D32FF,
    0x1565C0FF,
    0xEF8F00FF,
    0xC62828FF,
    0x9E9E9EFF,
    0x6A1B9AFF,
)
# Lane colours of the known values (others get rerun's palette).
_LANES: dict[str, dict[str, int]] = {
    "armed": {"ARMED": _RED, "disarmed": _GREY},
    "landed": {"ON_GROUND": _GREY, "IN_AIR": _BLUE, "TAKEOFF": _AMBER, "LANDING": _AMBER, "UNDEFINED": _GREY},
    "mode": {
        "AUTO.LOITER": _GREEN,
        "AUTO.TAKEOFF": _AMBER,
        "AUTO.LAND": _AMBER,
        "AUTO.RTL": _RED,
        "OFFBOARD": _BLUE,
        "POSCTL": _PURPLE,
    },
    "configuration": {
        "SINGLE_FLIGHT": _GREY,
        "DOCKING": _AMBER,
        "DOCKED": _GREEN,
        "ROLLING": _BLUE,
        "UNDOCKING": _AMBER,
    },
    "safety_stop": {"SAFETY STOP": _RED},
}
_WARNING_LEVELS = (Level.WARN, Level.ERROR, Level.CRITICAL)


def lane_colour(lane: str, value: str, default: int = 0x616161FF) -> int:
    """The colour (0xRRGGBBAA) a lane draws ``value`` in; ``default`` for values it has none for."""
    return _LANES.get(lane, {}).get(value, default)


class StatusViews:
    """The panels and lanes of one recording."""

    def __init__(self, rec: rr.RecordingStream) -> None:
        self.rec = rec
        self._doc: dict[str, str] = {}
        self._state: dict[str, str] = {}
        self.last_warning: dict[int, str] = {}  # sysid (0: the GCS) -> "t s: text"

    def log_static(self, sysids: list[int]) -> None:
        """The lanes' colours for the Cobots ``sysids`` (new ones get theirs when they appear)."""
        for s in sysids:
            self.log_cobot_static(s)
        for name in ("configuration", "safety_stop"):
            self._lane_config(ent.state("pair", name), name)

    def log_cobot_static(self, sysid: int) -> None:
        for name in ("mode", "armed", "landed"):
            self._lane_config(ent.state(f"cobot/{sysid}", name), name)

    def _lane_config(self, path: str, lane: str) -> None:
        values = list(_LANES[lane])
        colours = [_LANES[lane][v] for v in values]
        self.rec.log(path, rr.StateConfiguration(values=values, colors=colours), static=True)

    # -- state lanes (on messages) ---------------------------------------------------------

    def cobot_states(self, t: CobotTrack, t_wall_s: float) -> str:
        """Log the Cobot's mode and arming lanes; returns its new mode if it changed, else ""."""
        owner = f"cobot/{t.sysid}"
        changed = self._lane(ent.state(owner, "mode"), t.mode, t.t_vehicle_s, t_wall_s)
        self._lane(ent.state(owner, "armed"), "ARMED" if t.armed else "disarmed", t.t_vehicle_s, t_wall_s)
        return t.mode if changed else ""

    def landed_state(self, t: CobotTrack, t_wall_s: float) -> None:
        self._lane(
            ent.state(f"cobot/{t.sysid}", "landed"), landed_name(t.landed_state), t.t_vehicle_s, t_wall_s
        )

    def pair_states(self, comp: CompanionTrack, t_vehicle_s: float, t_wall_s: float) -> str:
        """Log the pair's lanes; returns its new configuration's name if it changed, else ""."""
        name = config_name(comp.configuration)
        changed = self._lane(ent.state("pair", "configuration"), name, t_vehicle_s, t_wall_s)
        self._lane(
            ent.state("pair", "safety_stop"), "SAFETY STOP" if comp.safety_stop else "", t_vehicle_s, t_wall_s
        )
        return name if changed else ""

    def phase(self, name: str, lane: str, t_vehicle_s: float, t_wall_s: float) -> bool:
        """The mission's phase or step (``lane``; live only: the demo's phases and a mission file's
        steps are not in the tlog); "" ends it. True if it changed."""
        return self._lane(ent.state("mission", lane), name, t_vehicle_s, t_wall_s)

    def _lane(self, path: str, value: str, t_vehicle_s: float, t_wall_s: float) -> bool:
        prev = self._state.get(path)
        self._state[path] = value
        if prev == value or (prev is None and not value):  # unchanged, or nothing to end yet
            return False
        at(self.rec, t_vehicle_s, t_wall_s)
        self.rec.log(path, rr.StateChange(state=value))  # "" resets: a gap in the lane
        return True

    # -- panels (on health ticks) ----------------------------------------------------------

    def note_event(self, ev: Event) -> None:
        if ev.level in _WARNING_LEVELS:
            self.last_warning[ev.sysid] = f"{ev.t_vehicle_s:.1f} s: {ev.text}"

    def refresh(self, fleet: Fleet, alarms: AlarmMonitor, t_wall_s: float) -> None:
        docs = {ent.status(f"cobot/{s}"): cobot_panel(t, alarms, self.last_warning.get(s), t_wall_s,
                                                      fleet.missions.get(s).line())
                for s, t in sorted(fleet.cobots.items())}  # fmt: skip
        comp = fleet.companion
        if comp is not None:
            docs[ent.status("pair")] = pair_panel(
                comp, fleet, alarms, self.last_warning.get(comp.sysid), t_wall_s
            )
        for path, text in docs.items():
            if self._doc.get(path) == text:
                continue
            self._doc[path] = text
            at(self.rec, fleet.t_vehicle_s, t_wall_s)
            self.rec.log(path, rr.TextDocument(text, media_type=rr.MediaType.MARKDOWN))


def _age(t_wall_s: float, last_wall_s: float) -> float:
    return t_wall_s - last_wall_s if not math.isnan(last_wall_s) else math.inf


def _link_line(age_s: float, lost_s: float) -> str:
    if math.isinf(age_s):
        return "link: **no heartbeat yet**"
    if age_s > lost_s:
        return f"link: **LOST**, no heartbeat for {age_s:.1f} s"
    return f"link: OK, heartbeat {age_s:.1f} s ago"


def cobot_panel(
    t: CobotTrack, alarms: AlarmMonitor, last_warning: str | None, t_wall_s: float, mission: str = ""
) -> str:
    """One Cobot's panel (markdown, a line per fact; the standing alarms in bold); ``mission``:
    its plan's progress (``MissionProgress.line``), when it has one."""
    armed = "**ARMED**" if t.armed else "disarmed"
    pct, volts = t.battery_remaining_pct, t.battery_voltage_V
    battery = "battery: n/a" if math.isnan(pct) else f"battery: {pct:.0f} %"
    if not math.isnan(volts):
        battery += f", {volts:.2f} V"
    dock = t.dock
    docking = ""
    if dock.seen:
        docking = "docked" if dock.docked else ("PEMs engaged" if any(dock.pem_engaged) else "undocked")
        docking = f"  \ndock: {docking}" + (f" to Cobot {dock.partner_sysid}" if dock.partner_sysid else "")
    alt = "" if math.isnan(t.altitude_m) else f", alt {t.altitude_m:.1f} m"
    lines = [
        f"### Cobot {t.sysid}: {t.mode}",
        f"{armed}, {landed_name(t.landed_state).lower().replace('_', ' ')}{alt}  ",
        f"{battery}  ",
        f"{_link_line(_age(t_wall_s, t.last_heartbeat_wall_s), alarms.limits.link_lost_s)}{docking}",
    ]
    if mission:
        lines[-1] += f"  \n{mission}"
    for text in alarms.standing(t.sysid):
        lines.append(f"\n**ALARM** {text}")
    lines.append(f"\nlast warning: {last_warning}" if last_warning else "\nlast warning: none")
    return "\n".join(lines)


def pair_panel(
    comp: CompanionTrack, fleet: Fleet, alarms: AlarmMonitor, last_warning: str | None, t_wall_s: float
) -> str:
    """The pair's panel: the companion's configuration, roles, roll, links, safety stop."""
    roles = f"base {comp.base_sysid or '-'}, top {comp.top_sysid or '-'}, IMU {comp.imu_sysid or '-'}"
    links = ", ".join(
        f"link {i + 1} {'OK' if comp.link_ok >> i & 1 else '**LOST**'}" for i in range(len(fleet.cobots) or 2)
    )
    stop = "**SAFETY STOP**: the pair holds zero torque" if comp.safety_stop else "safety stop: no"
    lines = [
        f"### Pair: {config_name(comp.configuration)}",
        f"{roles}  ",
        f"rolled {comp.rolled_distance_m:.2f} m since docking  ",
        f"{stop}  ",
        f"companion {_link_line(_age(t_wall_s, comp.last_heartbeat_wall_s), alarms.limits.link_lost_s)}  ",
        f"companion's links: {links}",
    ]
    for text in alarms.standing(comp.sysid):
        lines.append(f"\n**ALARM** {text}")
    lines.append(f"\nlast warning: {last_warning}" if last_warning else "\nlast warning: none")
    return "\n".join(lines)
