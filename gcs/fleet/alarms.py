"""Alarms the GCS raises itself, from what it sees over time: a link gone quiet, a battery below
its reserve, a link losing packets. Pure: ``AlarmMonitor.evaluate(fleet, t_wall_s)`` returns the
events of alarms that were raised or cleared since the last call (each once, never repeated while
it stands), and ``active`` says which stand now (the status panel shows them).

Thresholds are PX4's and QGroundControl's where they have one: the battery's low and critical
levels are PX4's ``BAT_LOW_THR`` (15 %) and ``BAT_CRIT_THR`` (7 %); a link is lost after 3 s
without a HEARTBEAT of wall time (QGroundControl: 3.5 s; PX4's own GCS-loss failsafe waits
``COM_DL_LOSS_T`` = 10 s). Packet loss is the lost share of what a system sent over the last
``loss_window_s`` (sequence gaps, ``tracks.LinkStats``), raised above 5 % and cleared below 2 %.
The companion's safety stop is raised from its message by ``fleet.py`` (not on a timer).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .events import Event, Kind, Level

if TYPE_CHECKING:
    from .fleet import Fleet

AUTOPILOT_COMPID = 1


@dataclass(frozen=True, slots=True)
class AlarmLimits:
    link_lost_s: float = 3.0
    battery_low_pct: float = 15.0
    battery_critical_pct: float = 7.0
    battery_clear_margin_pct: float = 1.0  # hysteresis: cleared this far above the level
    loss_window_s: float = 10.0
    loss_raise_pct: float = 5.0
    loss_clear_pct: float = 2.0
    loss_min_packets: int = 20  # no loss alarm on fewer lost packets in the window
    # A link's loss is judged once a router (the companion) reported what it withholds, or after
    # this long without a report (a direct link): before its first report (2 Hz) the TIMESYNC it
    # answers itself look like lost packets.
    loss_settle_s: float = 2.0


@dataclass(slots=True)
class _LossWindow:
    samples: deque[tuple[float, int, int]] = field(default_factory=deque)  # (wall, received, lost)

    def share_pct(self, t_wall_s: float, received: int, lost: int, window_s: float) -> tuple[float, int]:
        """Lost share (%) and lost count over the last ``window_s``, from cumulative counters."""
        s = self.samples
        s.append((t_wall_s, received, lost))
        while len(s) > 2 and s[1][0] <= t_wall_s - window_s:
            s.popleft()
        _, r0, l0 = s[0]
        d_recv, d_lost = received - r0, lost - l0
        total = d_recv + d_lost
        return (100.0 * d_lost / total if total > 0 else 0.0), d_lost


class AlarmMonitor:
    """Raises and clears the GCS's own alarms; ``active[(sysid, name)]`` is the standing text."""

    def __init__(self, limits: AlarmLimits | None = None) -> None:
        self.limits = limits or AlarmLimits()
        self.active: dict[tuple[int, str], str] = {}
        self._since: dict[tuple[int, str], float] = {}
        self._loss: dict[int, _LossWindow] = {}
        self._t = (0.0, 0.0)  # (vehicle, wall) time of the evaluation running

    def evaluate(self, fleet: Fleet, t_wall_s: float) -> list[Event]:
        out: list[Event] = []
        lim = self.limits
        self._t = (fleet.t_vehicle_s, t_wall_s)
        for sysid, t in fleet.cobots.items():
            who = f"Cobot {sysid}"
            if t.heartbeats:
                age = t_wall_s - t.last_heartbeat_wall_s
                lost_text = f"{who}: link lost, no heartbeat for {age:.1f} s"
                self._set(out, sysid, "link", age > lim.link_lost_s, Level.CRITICAL, lost_text,
                          f"{who}: link back after {{lasted:.1f}} s")  # fmt: skip
            if not math.isnan(t.battery_remaining_pct):
                self._battery(out, sysid, who, t.battery_remaining_pct)
            stats = fleet.links.get((sysid, AUTOPILOT_COMPID))
            if stats is not None and (stats.reported or t_wall_s - stats.first_wall_s >= lim.loss_settle_s):
                window = self._loss.setdefault(sysid, _LossWindow())
                share, lost = window.share_pct(t_wall_s, stats.received, stats.lost, lim.loss_window_s)
                standing = (sysid, "loss") in self.active and share >= lim.loss_clear_pct
                on = standing or (share > lim.loss_raise_pct and lost >= lim.loss_min_packets)
                text = f"{who}: losing {share:.1f} % of its packets ({lost} in {lim.loss_window_s:.0f} s)"
                self._set(out, sysid, "loss", on, Level.WARN, text,
                          f"{who}: packet loss back below {lim.loss_clear_pct:.0f} %")  # fmt: skip
        comp = fleet.companion
        if comp is not None and not math.isnan(comp.last_heartbeat_wall_s):
            age = t_wall_s - comp.last_heartbeat_wall_s
            self._set(out, comp.sysid, "link", age > lim.link_lost_s, Level.CRITICAL,
                      f"companion: link lost, no heartbeat for {age:.1f} s",
                      "companion: link back after {lasted:.1f} s")  # fmt: skip
        return out

    def _battery(self, out: list[Event], sysid: int, who: str, pct: float) -> None:
        lim = self.limits
        margin = lim.battery_clear_margin_pct
        crit_level, low_level = lim.battery_critical_pct, lim.battery_low_pct
        critical = pct < crit_level or (
            (sysid, "battery_critical") in self.active and pct < crit_level + margin
        )
        low = pct < low_level or ((sysid, "battery_low") in self.active and pct < low_level + margin)
        self._set(out, sysid, "battery_critical", critical, Level.CRITICAL,
                  f"{who}: battery critical, {pct:.0f} % (PX4 BAT_CRIT_THR {crit_level:.0f} %)",
                  f"{who}: battery back above {crit_level:.0f} %")  # fmt: skip
        self._set(out, sysid, "battery_low", low and not critical, Level.WARN,
                  f"{who}: battery below its reserve, {pct:.0f} % (PX4 BAT_LOW_THR {low_level:.0f} %)",
                  f"{who}: battery back above its reserve ({low_level:.0f} %)")  # fmt: skip

    def _set(
        self, out: list[Event], sysid: int, name: str, on: bool, level: Level, text: str, cleared: str
    ) -> None:
        """Raise (once), update the standing text, or clear (``cleared`` may use ``{lasted}``, s)."""
        key = (sysid, name)
        t_vehicle_s, t_wall_s = self._t
        if on:
            if key not in self.active:
                self._since[key] = t_wall_s
                out.append(Event(t_vehicle_s, t_wall_s, sysid, Kind.ALARM, level, text))
            self.active[key] = text  # the standing text follows the value (age, %)
        elif key in self.active:
            del self.active[key]
            lasted = t_wall_s - self._since.pop(key)
            out.append(
                Event(t_vehicle_s, t_wall_s, sysid, Kind.ALARM, Level.INFO, cleared.format(lasted=lasted))
            )

    def standing(self, sysid: int) -> list[str]:
        """The alarms that stand for ``sysid`` now, most severe first (link, battery, loss)."""
        order = ("link", "battery_critical", "battery_low", "loss")
        return [self.active[(sysid, n)] for n in order if (sysid, n) in self.active]
