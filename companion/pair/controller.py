"""The companion's logic for the pair: state machine, procedures, rolling control, safety.

No sockets and no clock: :class:`PairController` is handed decoded messages with the time they
arrived (``now_s``, companion clock) and an :class:`~companion.pair.core.Outbox` to send frames
through. The event loop (``companion.mainloop``) does the I/O.

The controller is put together from one part per idea, each in its own file on top of
:class:`~companion.pair.core.PairCore` (the shared state, reports, transitions, commands to the
Cobots): :class:`~companion.pair.rate_loop.RateLoop` (the rolling loop on each leading HIGHRES_IMU,
the motor commands, the safety stop), :class:`~companion.pair.driver.ProcedureDriver`
(docking and undocking carried out) and :class:`~companion.pair.gcs_requests.GcsRequests` (the
operator's commands and setpoints). This file adds the Cobots' messages in, the periodic work
and the counters.
"""

from __future__ import annotations

import math
from typing import Any

from mavlink_dialect.generated import shapeshifter as d

from .core import Outbox
from .driver import ProcedureDriver
from .gcs_requests import GcsRequests
from .rate_loop import RateLoop
from .state import PairConfig

__all__ = ["IMU_INTERVAL_US", "Outbox", "PairController"]

IMU_INTERVAL_US = 4000.0  # HIGHRES_IMU every 4 ms (250 Hz) on each Cobot link


class PairController(GcsRequests, ProcedureDriver, RateLoop):
    # ----------------------------------------------------------------- inputs from the Cobots
    def on_cobot_message(self, index: int, msg: Any, now_s: float) -> bool:
        """A decoded message from Cobot ``index``. Returns False for a TIMESYNC reply not ours."""
        view = self.views[index]
        t = msg.get_type()
        if t == "TIMESYNC":
            return self._on_timesync(index, msg, now_s)
        if t == "COMMAND_ACK":
            if msg.target_system in (0, self.s.own_sysid):
                self.commands.on_ack(msg.get_srcSystem(), msg.command, msg.result, now_s)
            return True
        if t == "HIGHRES_IMU":
            gyro = (msg.xgyro, msg.ygyro, msg.zgyro)
            if not all(math.isfinite(g) and abs(g) < 1e3 for g in gyro):
                self.counters["bad_imu"] += 1
                return True
            view.update(msg, now_s)
            if index == self.imu:
                self._on_leading_imu(msg.time_usec, gyro, now_s)
            return True
        if t == "HEARTBEAT" and msg.type not in (d.MAV_TYPE_GCS, d.MAV_TYPE_ONBOARD_CONTROLLER):
            last = view.last_heartbeat_s
            if last is None or now_s - last > 3.0:
                # First heard (or back after a gap): ask for the IMU the rolling loop runs on.
                self._command(
                    None,
                    index,
                    d.MAV_CMD_SET_MESSAGE_INTERVAL,
                    (float(d.MAVLINK_MSG_ID_HIGHRES_IMU), IMU_INTERVAL_US),
                    "HIGHRES_IMU at 250 Hz",
                )
        view.update(msg, now_s)
        return True

    def _on_timesync(self, index: int, msg: Any, now_s: float) -> bool:
        if msg.tc1 == 0:
            # Answer as PX4 does (tc1 = our time in ns), after everything before it was handled.
            self.out.to_cobot(index, self.enc.timesync(max(1, int(now_s * 1e9)), msg.ts1))
            self.counters["timesync_answered"] += 1
            return True
        sent = self._timesync_sent.get(index)
        if sent is not None and msg.ts1 == sent[0]:
            self.views[index].health.rtt_s = now_s - sent[1]
            self.views[index].health.rtt_max_s = max(self.views[index].health.rtt_max_s, now_s - sent[1])
            del self._timesync_sent[index]
            return True
        return False  # a reply to the GCS's request: the caller forwards it

    def note_rx(self, index: int, now_s: float, sysid: int, compid: int, seq: int) -> None:
        v = self.views[index]
        v.last_rx_s = now_s
        v.health.on_seq(sysid, compid, seq)

    # ----------------------------------------------------------------- periodic work
    def _found_docked(self, now_s: float) -> None:
        """Both Cobots report docked to each other (e.g. the companion restarted): adopt DOCKED."""
        a, b = self.views
        if not (
            a.docked
            and b.docked
            and a.link_ok(now_s, self.s.link_health_timeout_s)
            and b.link_ok(now_s, self.s.link_health_timeout_s)
        ):
            return
        if a.partner_sysid not in (0, b.sysid) or b.partner_sysid not in (0, a.sysid):
            return
        if a.dock_pose != b.dock_pose:
            self.base = 0 if a.dock_pose else 1
            self.top = 1 - self.base
        self.roll.reset()
        self._enter(PairConfig.DOCKED, now_s, "found docked (both Cobots report docked)")

    def tick(self, now_s: float) -> None:
        nx = self._next
        if self.config == PairConfig.SINGLE_FLIGHT:
            self._found_docked(now_s)
        if self.controlling():
            self._watchdog(now_s)
        elif self.safety_stop:
            self._watch_recovery(now_s)
        if any(self.motor_hold) and now_s >= nx["hold"]:
            nx["hold"] = now_s + self.s.hold_period_s
            self._hold_without_imu(now_s)
        for i, stream in enumerate(self.streams):
            if stream.due(now_s) and stream.setpoint is not None:
                v = self.views[i]
                self.out.to_cobot(
                    i, self.enc.position_target(stream.setpoint, int(now_s * 1000), v.sysid, v.compid)
                )
                stream.sent(now_s)
        if self.procedure is not None and now_s >= nx["procedure"]:
            nx["procedure"] = now_s + self.s.procedure_period_s
            self._run_procedure(now_s)
        self._flush_commands(now_s)
        if now_s >= nx["heartbeat"]:
            nx["heartbeat"] = now_s + self.s.heartbeat_period_s
            hb = self.enc.heartbeat(d.MAV_STATE_CRITICAL if self.safety_stop else d.MAV_STATE_ACTIVE)
            self.out.to_gcs(hb)
            for i in range(len(self.views)):
                self.out.to_cobot(i, hb)
        if now_s >= nx["configuration"]:
            nx["configuration"] = now_s + self.s.configuration_period_s
            self.send_configuration(now_s)
        if now_s >= nx["timesync"]:
            nx["timesync"] = now_s + self.s.timesync_period_s
            for i in range(len(self.views)):
                ts1 = int(now_s * 1e9) + i + 1
                self._timesync_sent[i] = (ts1, now_s)
                self.out.to_cobot(i, self.enc.timesync(0, ts1))

    def counters_dict(self) -> dict[str, object]:
        return {
            **self.counters,
            "configuration": self.config.name,
            "rolled_distance_m": self.roll.distance_m,
            "gyro_bias_P_rad_s": list(self.bias.bias_P_rad_s),
            "command_timeouts": self.commands.timeouts,
            "links": [
                {
                    "sysid": v.sysid,
                    "received": v.health.received,
                    "lost": v.health.lost,
                    "rtt_s": v.health.rtt_s,
                }
                for v in self.views
            ],
        }
