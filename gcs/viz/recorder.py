"""Every MAVLink message into the rerun recording: the sink of a recording ``GcsSession``, and
what ``shapeshifter replay`` drives, by one code path (``gcs.session.sink.feed``).

``record(msg, track, t_wall_s)`` appends the rows of a message the fleet has applied to column
buffers (no rerun call on the hot path; ``handle`` applies it to the fleet first, for replay);
``tick(t_wall_s)`` flushes the buffers as ``batching.py`` says and samples link health;
events (mode changes, acks, refusals, failsafes) go to the ``events`` TextLog at once. Replay
drives it with the tlog's timestamps, so both produce the same series. Here: which message
feeds which series; each Cobot's buffers and static entities are in ``cobot_views.py``, the
scene's shapes in ``scene.py``, events and link health in ``event_log.py``, the analytic energy
estimate in ``gcs/fleet/energy_estimate.py``.
"""

from __future__ import annotations

import math
import sys
from collections import deque
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import rerun as rr

from companion.airframe import Airframe
from gcs.fleet.energy_estimate import EnergyEstimator
from gcs.fleet.events import Event
from gcs.fleet.fleet import Fleet
from gcs.fleet.mission_track import MSGIDS as MISSION_MSGIDS
from gcs.fleet.tracks import CobotTrack
from gcs.link.decode import DecodeCounters
from gcs.session.sink import feed
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import CMD_ROLL_DISTANCE
from mavlink_dialect.pair_frames import base_to_pair_rate, top_to_pair_rate

from . import entities as ent
from . import geometry, plan_view, scene, series_style
from .batching import LIVE, Batching, CompactError, compact_rrd
from .cobot_views import COBOT_COLOURS, CobotViz, log_cobot_static
from .columns import ColumnBatcher
from .event_log import log_events, log_health
from .status_views import StatusViews, lane_colour
from .viewer import ViewerError, rerun_executable

_PHASE_COLOUR = 0x6A1B9AFF
_DOCKED = (mavlink.SHAPESHIFTER_CONFIG_DOCKED, mavlink.SHAPESHIFTER_CONFIG_ROLLING)  # a pair exists


class TelemetryRecorder:
    """Fleet state plus rerun logging; construct with the recording stream it writes to."""

    def __init__(
        self,
        rec: rr.RecordingStream,
        cfg: Airframe,
        fleet: Fleet,
        *,
        terrain: geometry.HeightFn = geometry.flat_terrain,
        terrain_half_extent_m: float = 60.0,
        counters: DecodeCounters | None = None,
        batching: Batching = LIVE,
        save_path: Path | None = None,
        trail_period_s: float = 0.25,
        health_period_s: float = 0.5,
    ) -> None:
        self.rec = rec
        self.cfg = cfg
        self.fleet = fleet
        self.counters = counters
        self.batcher = ColumnBatcher(rec)
        self._terrain = terrain
        self._terrain_half_extent_m = terrain_half_extent_m
        self.batching = batching
        self.save_path = save_path  # the .rrd file sink, compacted by close() if batching says so
        self._trail_period_s = trail_period_s
        self._health_period_s = health_period_s
        self._last_flush_wall = -math.inf
        self._next_full_check_wall = -math.inf
        self._closed = False
        self._next_health_wall = -math.inf
        self._viz: dict[int, CobotViz] = {}
        self._pair_omega = self.batcher.scalars(ent.PAIR_OMEGA, 3)
        self._pair_sp = self.batcher.scalars(ent.PAIR_OMEGA_SETPOINT, 3)
        self._pair_rolled = self.batcher.scalars(ent.PAIR_ROLLED)
        self._pair_config = self.batcher.scalars(ent.PAIR_CONFIG)
        self._ground_crr = self.batcher.scalars(ent.GROUND_CRR)
        self._route_measured = self.batcher.scalars(ent.ROUTE_MEASURED_J)
        self._route_e0_J: dict[int, float] = {}  # energy used per Cobot when the route's first run began
        self._ground_sigma = self.batcher.scalars(ent.GROUND_CRR_SIGMA)
        # The drawn ground map: an estimate is drawn once 2 m from the last drawn one, the map
        # logged at most every 5 s of vehicle time (a long roll makes thousands of estimates).
        self._ground_drawn: list[tuple[float, float, float, float]] = []
        self._ground_next_s = -math.inf
        self._ground_dirty = False
        self._imu_seen: set[int] = set()
        self._plans_drawn: dict[int, tuple[int, int]] = {}  # sysid -> (plan_version, current_seq)
        self._cylinder_on: int = 0  # sysid the cylinder is drawn on, 0 when none
        # The cameras' target (``world/focus``): the pair's axis while docked, else the active
        # Cobot (the last one armed; the first heard before any arms), a row every 0.1 s.
        self._focus = self.batcher.pose(ent.FOCUS)
        self._focus_next_s = -math.inf
        self._focus_p: tuple[float, float, float] = (math.nan, math.nan, math.nan)
        self._active_sysid = 0
        self._armed: set[int] = set()
        # Mode, configuration and phase changes drawn where they happened (the last 400).
        self.marks: deque[scene.Mark] = deque(maxlen=400)
        self._styled_links: set[int] = set()
        self._pending_marks: dict[int, tuple[str, int]] = {}  # sysid -> a mode change to draw
        self.on_new_cobot: list[Callable[[int], None]] = []
        self.on_close: list[Callable[[], None]] = []  # before the last flush (layout.finish)
        self.events_logged = 0
        self._thrust_origins = geometry.rotor_origins_B(cfg)
        self.energy_estimate = EnergyEstimator(cfg, terrain)
        self.status = StatusViews(rec)
        self._handlers: dict[int, Callable[[Any, CobotTrack, float], None]] = {
            mavlink.MAVLINK_MSG_ID_ATTITUDE_QUATERNION: self._attitude,
            mavlink.MAVLINK_MSG_ID_ATTITUDE: self._attitude_rates,
            mavlink.MAVLINK_MSG_ID_LOCAL_POSITION_NED: self._position,
            mavlink.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: self._global_position,
            mavlink.MAVLINK_MSG_ID_ACTUATOR_OUTPUT_STATUS: self._motors_measured,
            mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS: self._energy,
            mavlink.MAVLINK_MSG_ID_BATTERY_STATUS: self._battery,
            mavlink.MAVLINK_MSG_ID_SYS_STATUS: self._sys_status,
            mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS: self._dock,
            mavlink.MAVLINK_MSG_ID_ATTITUDE_TARGET: self._attitude_target,
            mavlink.MAVLINK_MSG_ID_HIGHRES_IMU: self._imu,
            mavlink.MAVLINK_MSG_ID_HEARTBEAT: self._heartbeat,
            mavlink.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: self._extended_sys_state,
        }

    # -- set-up ------------------------------------------------------------------------------

    def log_static(self) -> None:
        """World frame, terrain and Home-base: once, at the start of a recording."""
        scene.log_world(self.rec, self._terrain, self._terrain_half_extent_m)
        # The cameras' target over the Home-base until a Cobot is heard: in the file's first chunks,
        # so a viewer opening the recording finds its tracking entity before anything else.
        scene.at(self.rec, 0.0, 0.0)
        home = (0.0, 0.0, -self._terrain(0.0, 0.0))
        self.rec.log(ent.FOCUS, rr.Transform3D(translation=home, quaternion=(0.0, 0.0, 0.0, 1.0)))
        self.status.log_static([])

    def _cobot_viz(self, sysid: int) -> CobotViz:
        viz = self._viz.get(sysid)
        if viz is not None:
            return viz
        colour = COBOT_COLOURS[len(self._viz) % len(COBOT_COLOURS)]
        viz = self._viz[sysid] = CobotViz(self.batcher, sysid, colour, self.cfg)
        log_cobot_static(self.rec, self.cfg, sysid, colour, self._thrust_origins)
        self.status.log_cobot_static(sysid)
        for cb in self.on_new_cobot:
            cb(sysid)
        return viz

    # -- the hot path ------------------------------------------------------------------------

    def handle(self, msg: Any, t_wall_s: float) -> None:
        """A message into the fleet and the recording, as a session does (``feed``): for replay
        and tools that record without a session."""
        feed(self.fleet, self, msg, t_wall_s)

    def record(self, msg: Any, track: CobotTrack | None, t_wall_s: float) -> None:
        """A message the fleet has applied: its rows (the sink side of ``GcsSession``)."""
        fleet = self.fleet
        mid = msg._header.msgId
        if mid in MISSION_MSGIDS or mid == mavlink.MAVLINK_MSG_ID_MISSION_ACK:
            self._missions(t_wall_s)
        if track is not None:
            handler = self._handlers.get(mid)
            if handler is not None:
                handler(msg, track, t_wall_s)
        elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_CONFIGURATION:
            self._configuration(msg, t_wall_s)
        elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_MOTOR_COMMAND:
            target = fleet.cobots.get(msg.target_system)
            if target is not None:
                self._cobot_viz(target.sysid).motors_cmd.add(
                    target.t_vehicle_s, t_wall_s, target.rotor_cmd_rad_s
                )
        elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_GROUND_ESTIMATE:
            self._ground(t_wall_s)
        elif mid == mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT:
            self._pair_sp.add(fleet.t_vehicle_s, t_wall_s, fleet.roll_setpoint_P_rad_s)
        elif (
            mid == mavlink.MAVLINK_MSG_ID_COMMAND_LONG
            and msg.command == CMD_ROLL_DISTANCE
            and msg.confirmation == 0
            and msg._header.srcSystem == fleet.gcs_sysid
        ):  # a distance roll: the companion holds sign(d) rate about y_P until the goal
            rate = (
                math.copysign(abs(msg.param2), msg.param1) if math.isfinite(msg.param1 + msg.param2) else 0.0
            )
            self._pair_sp.add(fleet.t_vehicle_s, t_wall_s, (0.0, rate, 0.0))

    def tick(self, t_wall_s: float) -> None:
        """Periodic work: flush the buffers, sample link health (live: the loop; replay: records).
        Every buffer leaves each ``batching.flush_interval_s``; one that holds ``max_rows`` rows
        leaves at the next tick (checked every 0.1 s)."""
        if t_wall_s >= self._next_health_wall:
            self._next_health_wall = t_wall_s + self._health_period_s
            self._log_health(t_wall_s)
            self.status.refresh(self.fleet, self.fleet.alarms, t_wall_s)
        if self._last_flush_wall == -math.inf:  # the first tick starts the interval
            self._last_flush_wall = self._next_full_check_wall = t_wall_s
        if t_wall_s - self._last_flush_wall >= self.batching.flush_interval_s:
            self._last_flush_wall = self._next_full_check_wall = t_wall_s
            self.flush()
        elif t_wall_s - self._next_full_check_wall >= 0.1:
            self._next_full_check_wall = t_wall_s
            self.batcher.flush(min_rows=self.batching.max_rows)

    def flush(self) -> None:
        self._log_ground_map(self.fleet.t_vehicle_s, self._last_flush_wall, force=True)
        self.batcher.flush()

    def log_route(
        self, segments: Sequence[tuple[tuple[float, float], tuple[float, float], str, float]]
    ) -> None:
        """The planned route (the console's ``route``, each replan) at the fleet's vehicle time."""
        scene.at(
            self.rec,
            self.fleet.t_vehicle_s,
            self.fleet.t_wall_s if math.isfinite(self.fleet.t_wall_s) else 0.0,
        )
        scene.log_route(self.rec, segments, self._terrain)

    def log_planned_energy(self, points: Sequence[tuple[float, float]], offset_J: float) -> None:
        """A run of the route begins now: its planned cumulative energy (``points``: (s after now,
        J), ``gcs.planner.replan.run_timelines``) on top of the runs before it (``offset_J``), at
        vehicle time from now. The first run also starts the measured series: both Cobots'
        energy drawn since then (``_energy``)."""
        t0 = self.fleet.t_vehicle_s
        wall0 = self.fleet.t_wall_s if math.isfinite(self.fleet.t_wall_s) else 0.0
        if not self._route_e0_J:
            self._route_e0_J = {
                s: c.energy_used_J for s, c in self.fleet.cobots.items() if math.isfinite(c.energy_used_J)
            }
        for dt, e in points:
            scene.at(self.rec, t0 + dt, wall0 + dt)
            self.rec.log(ent.ROUTE_PLANNED_J, rr.Scalars(offset_J + e))

    def _route_energy(self, t: CobotTrack, wall: float) -> None:
        e0 = self._route_e0_J
        if t.sysid not in e0:
            return
        used = [self.fleet.cobots[s].energy_used_J - e for s, e in e0.items() if s in self.fleet.cobots]
        if all(math.isfinite(u) for u in used):
            self._route_measured.add(t.t_vehicle_s, wall, sum(used))

    def _ground(self, wall: float) -> None:
        """A C_rr estimate (already in ``fleet.ground``): its series, and the map if it moved on."""
        p = self.fleet.ground.latest
        if p is None:
            return
        vt = p.t_vehicle_s if math.isfinite(p.t_vehicle_s) else self.fleet.t_vehicle_s
        self._ground_crr.add(vt, wall, p.crr)
        self._ground_sigma.add(vt, wall, p.crr_sigma)
        drawn = self._ground_drawn
        if not drawn or math.hypot(p.north_m - drawn[-1][0], p.east_m - drawn[-1][1]) >= 2.0:
            drawn.append((p.north_m, p.east_m, p.crr, p.crr_sigma))
            self._ground_dirty = True
        self._log_ground_map(vt, wall)

    def _log_ground_map(self, vt: float, wall: float, force: bool = False) -> None:
        if not self._ground_dirty or not (force or vt >= self._ground_next_s):
            return
        self._ground_dirty = False
        self._ground_next_s = vt + 5.0
        scene.at(self.rec, vt, wall if math.isfinite(wall) else 0.0)
        scene.log_ground_map(self.rec, self._ground_drawn, self._terrain)

    def close(self, timeout_s: float = 30.0) -> None:
        """End the recording: send what is buffered, flush and disconnect the sinks, then compact
        the ``.rrd`` if the batching asks for it (``batching.compact_rrd``). Idempotent."""
        if self._closed:
            return
        self._closed = True
        self.flush()
        for cb in self.on_close:
            cb()
        try:
            self.rec.flush(timeout_sec=timeout_s)
        finally:
            self.rec.disconnect()
        if self.batching.compact_on_close and self.save_path is not None and self.save_path.is_file():
            try:
                compact_rrd(self.save_path, rerun_executable())
            except (CompactError, ViewerError) as exc:
                print(f"gcs: {exc}; {self.save_path} is left as recorded", file=sys.stderr)

    def log_events(self, events: Sequence[Event]) -> None:
        """Events into the ``events`` TextLog: the fleet's, and the operator code's (a timeout, a
        local refusal: live only)."""
        self.events_logged += log_events(self.rec, events, [self.status.note_event])

    def log_phase(self, name: str, lane: str, t_wall_s: float) -> None:
        """The mission's phase (or step) on the timeline, live only; "" ends it."""
        if self.status.phase(name, lane, self.fleet.t_vehicle_s, t_wall_s) and name:
            self._mark(self._focus_p, name, _PHASE_COLOUR, t_wall_s)

    def _mark(self, p: tuple[float, float, float], label: str, colour: int, wall: float) -> None:
        """A change drawn at ``p`` (skipped while no position is known)."""
        if math.isnan(p[0]):
            return
        self.marks.append(((p[0], p[1], p[2] - 0.3), label, colour))
        scene.at(self.rec, self.fleet.t_vehicle_s, wall if math.isfinite(wall) else 0.0)
        scene.log_marks(self.rec, self.marks)

    def _cobot_mark(self, t: CobotTrack, wall: float) -> None:
        """A Cobot's pending mode change drawn where it is (at its first position if none yet)."""
        if t.sysid in self._pending_marks and not math.isnan(t.p_world_ned_m[0]):
            label, colour = self._pending_marks.pop(t.sysid)
            self._mark(t.p_world_ned_m, label, colour, wall)

    def _update_focus(self, t: CobotTrack, vt: float, wall: float) -> None:
        """The cameras' target after a position of ``t``: the mid-point of the docked pair (on
        the base Cobot's positions), else ``t`` if it is the active Cobot."""
        if self._pending_marks:
            self._cobot_mark(t, wall)
        cobots = self.fleet.cobots
        if t.armed and t.sysid not in self._armed:  # it just armed: follow it
            self._armed.add(t.sysid)
            self._active_sysid = t.sysid
        elif not t.armed:
            self._armed.discard(t.sysid)
        self._active_sysid = self._active_sysid or t.sysid
        comp = self.fleet.companion
        p = t.p_world_ned_m
        if comp is not None and comp.configuration in _DOCKED and comp.base_sysid in cobots:
            if t.sysid != comp.base_sysid:
                return
            top = cobots.get(comp.top_sysid)
            q = top.p_world_ned_m if top is not None else p
            if not math.isnan(q[0]):
                p = ((p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2)
        elif t.sysid != self._active_sysid:
            return
        if math.isnan(p[0]):
            return
        self._focus_p = p
        if vt >= self._focus_next_s:
            self._focus_next_s = vt + 0.1
            self._focus.add(vt, wall, (p[0], p[1], p[2], 0.0, 0.0, 0.0, 1.0))

    # -- per message -------------------------------------------------------------------------

    def _missions(self, wall: float) -> None:
        """Redraw a Cobot's plan when the fleet's picture of it changed; its current item."""
        origin = self.fleet.origin
        if origin is None:
            return
        for sysid, progress in self.fleet.missions.vehicles.items():
            drawn = self._plans_drawn.get(sysid, (0, -1))
            if drawn == (progress.plan_version, progress.current_seq):
                continue
            track = self.fleet.cobots.get(sysid)
            scene.at(self.rec, self.fleet.t_vehicle_s, wall)
            if drawn[0] != progress.plan_version:
                plan_view.log_plan(self.rec, sysid, progress, origin, track)
            plan_view.log_current(self.rec, sysid, progress, origin, track)
            self._plans_drawn[sysid] = (progress.plan_version, progress.current_seq)
            if progress.current_seq >= 0:
                seq = float(progress.current_seq)
                self._cobot_viz(sysid).mission_seq.add(self.fleet.t_vehicle_s, wall, seq)

    def _attitude(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        vt = t.t_vehicle_s
        p, q = t.p_world_ned_m, t.q_ned_frd
        if not math.isnan(p[0]):  # a pose row carries both; without a position there is none yet
            viz.pose.add(vt, wall, (p[0], p[1], p[2], q[1], q[2], q[3], q[0]))
        viz.rates.add(vt, wall, t.omega_B_rad_s)
        if t.sysid not in self._imu_seen:
            self._pair_rate(t, t.omega_B_rad_s, vt, wall)

    def _attitude_rates(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        viz.rates.add(t.t_vehicle_s, wall, t.omega_B_rad_s)
        if t.sysid not in self._imu_seen:
            self._pair_rate(t, t.omega_B_rad_s, t.t_vehicle_s, wall)

    def _pair_rate(self, t: CobotTrack, w: tuple[float, float, float], vt: float, wall: float) -> None:
        """The docked pair's body rate in P from the Cobot whose IMU leads the rolling controller:
        its HIGHRES_IMU gyro (what the companion's PI uses), or its ATTITUDE rates if it sends no
        IMU. The top Cobot's FRD frame is P turned 180 deg about x (mavlink_dialect.pair_frames)."""
        comp = self.fleet.companion
        if comp is None or comp.configuration not in _DOCKED or comp.imu_sysid != t.sysid:
            return
        omega_P = top_to_pair_rate(w) if t.sysid == comp.top_sysid else base_to_pair_rate(w)
        self._pair_omega.add(vt, wall, omega_P)

    def _attitude_target(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        viz.rates_sp.add(t.t_vehicle_s, wall, (msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate))

    def _imu(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        gyro = (msg.xgyro, msg.ygyro, msg.zgyro)
        viz.gyro.add(t.t_vehicle_s, wall, gyro)
        self._imu_seen.add(t.sysid)
        self._pair_rate(t, gyro, t.t_vehicle_s, wall)

    def _heartbeat(self, msg: Any, t: CobotTrack, wall: float) -> None:
        self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        mode = self.status.cobot_states(t, wall)
        if mode:
            self._pending_marks[t.sysid] = (f"{t.sysid}: {mode}", lane_colour("mode", mode))
            self._cobot_mark(t, wall)

    def _extended_sys_state(self, msg: Any, t: CobotTrack, wall: float) -> None:
        self.status.landed_state(t, wall)

    def _position(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        vt = t.t_vehicle_s
        p, q = t.p_world_ned_m, t.q_ned_frd
        viz.pose.add(vt, wall, (p[0], p[1], p[2], q[1], q[2], q[3], q[0]))
        viz.altitude.add(vt, wall, -p[2])
        viz.speed.add(vt, wall, t.speed_m_s)
        self._update_focus(t, vt, wall)
        est = self.energy_estimate.sample(self.fleet, t)
        if est is not None:
            viz.model_power.add(vt, wall, est.power_W)
            viz.model_J.add(vt, wall, est.energy_J)
        if vt >= viz.trail_next_s:
            viz.trail_next_s = vt + self._trail_period_s
            viz.trail.append(p)
            scene.at(self.rec, vt, wall)
            scene.log_trail(self.rec, t.sysid, viz.trail, viz.colour)

    def _global_position(self, msg: Any, t: CobotTrack, wall: float) -> None:
        if math.isnan(t.p_local_ned_m[0]) and not math.isnan(t.p_world_ned_m[0]):
            viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
            p, q = t.p_world_ned_m, t.q_ned_frd
            viz.pose.add(t.t_vehicle_s, wall, (p[0], p[1], p[2], q[1], q[2], q[3], q[0]))
            self._update_focus(t, t.t_vehicle_s, wall)

    def _motors_measured(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        speeds = t.rotor_speed_rad_s
        viz.motors_meas.add(t.t_vehicle_s, wall, speeds)
        viz.thrust.add(t.t_vehicle_s, wall, speeds)  # turned into thrust arrows per batch

    def _energy(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        viz.power.add(t.t_vehicle_s, wall, t.power_W)
        viz.measured_J.add(t.t_vehicle_s, wall, t.energy_used_J)
        self._route_energy(t, wall)

    def _battery(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        if not math.isnan(t.battery_energy_J):
            viz.battery_J.add(t.t_vehicle_s, wall, t.battery_energy_J)
        if not math.isnan(t.battery_remaining_pct):
            viz.battery_pct.add(t.t_vehicle_s, wall, t.battery_remaining_pct)

    def _sys_status(self, msg: Any, t: CobotTrack, wall: float) -> None:
        if not math.isnan(t.battery_voltage_V):
            viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
            viz.battery_V.add(t.t_vehicle_s, wall, t.battery_voltage_V)

    def _dock(self, msg: Any, t: CobotTrack, wall: float) -> None:
        viz = self._viz.get(t.sysid) or self._cobot_viz(t.sysid)
        d = t.dock
        key = (d.pem_engaged[0], d.pem_engaged[1], d.contact[0], d.contact[1])
        if key == viz.pem_key:
            return
        viz.pem_key = key
        scene.at(self.rec, t.t_vehicle_s, wall)
        scene.log_pems(self.rec, self.cfg, t.sysid, d)

    def _configuration(self, msg: Any, wall: float) -> None:
        comp = self.fleet.companion
        if comp is None:
            return
        vt = comp.t_vehicle_s or self.fleet.t_vehicle_s
        config = self.status.pair_states(comp, vt, wall)
        if config:
            self._mark(self._focus_p, f"pair: {config}", lane_colour("configuration", config), wall)
        self._pair_rolled.add(vt, wall, comp.rolled_distance_m)
        self._pair_config.add(vt, wall, float(comp.configuration))
        base = comp.base_sysid if comp.configuration in _DOCKED else 0
        rolling = comp.configuration == mavlink.SHAPESHIFTER_CONFIG_ROLLING
        if self._cylinder_on % 2 and not rolling:  # the roll ended: the setpoint is zero again
            self._pair_sp.add(vt, wall, (0.0, 0.0, 0.0))
        key = base * 2 + int(rolling)
        if key == self._cylinder_on:
            return
        scene.at(self.rec, vt, wall)
        if self._cylinder_on and self._cylinder_on // 2 != base:
            scene.clear_cylinder(self.rec, self._cylinder_on // 2)
        self._cylinder_on = key
        if base:
            scene.log_cylinder(self.rec, self.cfg, base, rolling)

    # -- events and link health --------------------------------------------------------------

    def _log_health(self, wall: float) -> None:
        comp = self.fleet.companion
        if comp is not None and comp.sysid not in self._styled_links:
            self._styled_links.add(comp.sysid)
            path = ent.link(comp.sysid, "heartbeat_age_s")
            names, colours, width = series_style.link_styles(comp.sysid, (90, 90, 90), "companion")[path]
            self.rec.log(path, rr.SeriesLines(names=names, colors=colours, widths=width), static=True)
        log_health(self.rec, self.fleet, self.counters, wall)
