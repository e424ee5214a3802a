"""The PX4-like MAVLink face of one simulated Cobot: messages in, rotor commands and telemetry out.

A ``Vehicle`` is handed its world, its index and its links (``UdpMavLink``, opened by the caller).
Per vehicle tick the loop calls ``control(dt)`` before the physics steps and ``sample()`` and
``publish()`` after them; ``handle(msg, link)`` is called for every message as it arrives. Commands
are in ``mavlink/commands.py``, parameters in ``mavlink/param_protocol.py``.

The per-tick work runs compiled on the Cobot's flight-core row (``fc.layout``): ``world.sense``
fills the sensed columns, ``fc.jit_tick.vehicle_tick`` runs the commander's tick, the cascade (or
the direct motor commands) and writes the rotor command into the world. When the commander has
something discrete to do that tick (``fc.jit_commander``), the vehicle runs ``Commander.update`` in
Python instead and finishes the tick compiled. ``SimLoop`` ticks all vehicles in one call
(``fleet.Fleet``); ``control`` ticks this one alone.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from companion.airframe.params import Airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc import layout as L  # noqa: N812
from sitl_models.vehicle.fc.cascade import ControlOutput, ControlState
from sitl_models.vehicle.fc.dock_brake import DockBrakeState, dock_brake_start, dock_brake_step
from sitl_models.vehicle.fc.jit_cascade import reset_state
from sitl_models.vehicle.fc.jit_tick import finish, vehicle_tick
from sitl_models.vehicle.fc.quat import rotate_inv
from sitl_models.vehicle.fc.rows import (
    new_rows,
    pack_gains,
    pack_params,
    read_output,
    read_state,
    write_setpoint,
)
from sitl_models.vehicle.mavlink.jit_telemetry import HOT, Telemetry
from sitl_models.vehicle.mavlink.link import UdpMavLink
from sitl_models.vehicle.mavlink.mission_link import MissionLink
from sitl_models.vehicle.mavlink.motor_direct import MotorDirect
from sitl_models.vehicle.mavlink.streams import StreamTable
from sitl_models.vehicle.mavlink.telemetry import API_RATES_HZ, BUILDERS, GCS_RATES_HZ, Snapshot
from sitl_models.vehicle.mission.geofence import Geofence
from sitl_models.vehicle.mission.navigator import Navigator
from sitl_models.vehicle.mission.store import FENCE, PlanStore
from sitl_models.vehicle.px4_modes import FlightMode
from sitl_models.world_api import CobotState, DockStatus, WorldLike

from . import energy_range
from .commander import Commander, Sensed
from .geodesy import GeoOrigin
from .mavlink import inbound
from .vehicle_params import build_dock_brake, build_gains, make_store

log = logging.getLogger("shapeshifter.sitl.vehicle")

Arr = NDArray[np.float64]
_STATUSTEXT = mavlink.MAVLINK_MSG_ID_STATUSTEXT
_ENERGY = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS
_HOME = mavlink.MAVLINK_MSG_ID_HOME_POSITION
GEOFENCE_PERIOD_S = 0.05
_COMM_ERRORS = ("bad_crc", "signature_rejected", "bad_prefix", "bad_length", "malformed", "truncated")

_TARGETED = {
    "COMMAND_LONG",
    "COMMAND_INT",
    "PARAM_REQUEST_LIST",
    "PARAM_REQUEST_READ",
    "PARAM_SET",
    "SET_POSITION_TARGET_LOCAL_NED",
    "SET_POSITION_TARGET_GLOBAL_INT",
    "SET_ATTITUDE_TARGET",
    "SET_ACTUATOR_CONTROL_TARGET",
    "SHAPESHIFTER_MOTOR_COMMAND",
    "SET_MODE",
}


class Vehicle:
    def __init__(
        self,
        world: WorldLike,
        index: int,
        cfg: Airframe,
        api: UdpMavLink,
        gcs: UdpMavLink | None,
        reversed_spin: bool,
        tick_s: float = 0.004,
        sysid_of: Callable[[int], int] | None = None,
        on_timesync_reply: Callable[[UdpMavLink, int], None] | None = None,
        extra_params: dict[str, float] | None = None,
    ) -> None:
        self.world = world
        self.index = index
        self.cfg = cfg
        self.sysid = index + 1 if sysid_of is None else sysid_of(index)
        self.compid = 1
        self._sysid_of = sysid_of or (lambda i: i + 1)
        self.api = api
        self.gcs = gcs
        self.links = [lk for lk in (api, gcs) if lk is not None]
        self.tick_s = tick_s
        self.reversed_spin = reversed_spin
        self._V, self._K = new_rows(1)  # this Cobot's rows (``attach`` moves them into a fleet's)
        self.row, self.krow = self._V[0], self._K[0]
        self._idx = np.array([index], dtype=np.int64)
        self.params = make_store(cfg, self.sysid)
        for name, value in (extra_params or {}).items():
            self.params.set(name, value, force=True)
        self.hover_N = cfg.cobot.mass_kg * cfg.world.gravity_m_s2
        self.max_thrust_N = cfg.cobot.max_thrust_total_N
        self.geo = GeoOrigin.of(cfg.world)
        self.cells = cfg.cobot.battery.cells_in_series
        self._gains_version = -1
        self.dock_brake: DockBrakeState | None = None  # braking the docked pair (motor timeout)
        self.refresh_gains()
        self.sample()
        self.commander = Commander(
            self.params, self.hover_N, cfg.world.gravity_m_s2, home_ned_m=self.sensed.p_ned_m, row=self.row
        )
        energy_range.warm_up(cfg)
        self.motors = MotorDirect(cfg.cobot.max_rotor_speed_rad_s(cfg.world), row=self.row)
        self.streams = {id(api): StreamTable(API_RATES_HZ, BUILDERS, tick_s, HOT)}
        if gcs is not None:
            self.streams[id(gcs)] = StreamTable(GCS_RATES_HZ, BUILDERS, tick_s, HOT)
        self._tables = [(lk, self.streams[id(lk)]) for lk in self.links]
        self._LJ = np.zeros(len(self.links), dtype=np.int64)  # each link's row of this Cobot's V: 0
        self.attach_links(Telemetry(len(self.links)))
        self.counters: Counter[str] = Counter()
        self.on_timesync_reply = on_timesync_reply
        self._said: dict[str, float] = {}
        self.plans = PlanStore()
        self.mission = MissionLink(self.plans)
        self.navigator = Navigator(self.plans, self.geo)
        self.commander.navigator = self.navigator
        self.geofence = Geofence()
        self._fence_version = -1
        self._fence_next_t = 0.0
        self.fence_breach: str | None = None  # the breach being acted on (cleared back inside)

    def attach(self, V: Arr, K: Arr, j: int) -> None:
        """Move this Cobot's rows to row ``j`` of a fleet's arrays (values kept)."""
        V[j], K[j] = self.row, self.krow
        self._V, self._K = V[j : j + 1], K[j : j + 1]
        self.row, self.krow = V[j], K[j]
        self.commander.row = self.row
        self.motors.row = self.row

    def attach_links(self, tel: Telemetry) -> None:
        """Keep this vehicle's links' hot-telemetry arrays in ``tel`` (views into a fleet's)."""
        for (_, table), iv, nx in zip(self._tables, tel.IV, tel.NX, strict=True):
            table.attach(iv, nx)
        tel.attach(self.links)
        self._tel = tel

    def refresh_gains(self) -> None:
        """Repack the gains and parameters into the K row after a parameter changed."""
        if self.params.version == self._gains_version:
            return
        self.gains = build_gains(self.params, self.cfg, self.reversed_spin)
        self.brake_gains = build_dock_brake(self.params, self.cfg)
        pack_gains(self.krow, self.gains)
        pack_params(self.krow, self.params, self.cfg)
        k, geo = self.krow, self.geo
        k[L.K_INDEX], k[L.K_SYSID], k[L.K_COMPID] = self.index, self.sysid, self.compid
        k[L.K_LAT0], k[L.K_LON0] = geo.lat_deg, geo.lon_deg
        k[L.K_ALT0], k[L.K_RADIUS] = geo.alt_m, geo.radius_m
        k[L.K_MAX_THRUST] = self.max_thrust_N
        self._gains_version = self.params.version

    # ---- sensing -------------------------------------------------------------------------
    def sample(self) -> None:
        """Read the world once for this tick (the IMU and estimate draw seeded noise per call, so
        the number of reads per tick must not depend on what arrives on the links)."""
        self.world.sense(self._V, self._idx)

    @property
    def sensed(self) -> Sensed:
        r = self.row.tolist()
        return Sensed(
            t_s=r[L.S_T],
            p_ned_m=(r[L.S_P], r[L.S_P + 1], r[L.S_P + 2]),
            v_ned_m_s=(r[L.S_V], r[L.S_V + 1], r[L.S_V + 2]),
            q_ned_frd=(r[L.S_Q], r[L.S_Q + 1], r[L.S_Q + 2], r[L.S_Q + 3]),
            on_ground=r[L.S_ON_GROUND] != 0.0,
            docked=r[L.S_DOCKED] != 0.0,
            dock_pose=r[L.S_DOCK_POSE] != 0.0,
            battery_fraction=r[L.S_BATTERY],
        )

    @property
    def ctrl(self) -> ControlState:
        """The cascade's state (read from the row)."""
        return read_state(self.row)

    @property
    def ctrl_out(self) -> ControlOutput:
        """The cascade's output of the last tick (read from the row)."""
        return read_output(self.row)

    # ---- operator messages ---------------------------------------------------------------
    def statustext(
        self, severity: int, text: str, key: str | None = None, min_interval_s: float = 0.0
    ) -> None:
        """STATUSTEXT on every link (PX4 chunks long texts into 50-byte pieces with an id)."""
        t = self.world.t_s
        k = key or text
        if min_interval_s > 0.0 and t - self._said.get(k, -math.inf) < min_interval_s:
            self.counters["statustext_suppressed"] += 1
            return
        self._said[k] = t
        log.info("sysid %d: %s", self.sysid, text)
        data = text.encode("utf-8", errors="replace")
        chunks = [data[i : i + 50] for i in range(0, len(data), 50)] or [b""]
        text_id = 0
        if len(chunks) > 1:
            self.counters["statustext_id"] = (self.counters["statustext_id"] % 65535) + 1
            text_id = self.counters["statustext_id"]
        for seq, chunk in enumerate(chunks):
            for lk in self.links:
                lk.send_values(_STATUSTEXT, (severity, chunk, text_id, seq))

    def _flush_commander(self) -> None:
        for sev, text in self.commander.outbox:
            self.statustext(sev, text)
        self.commander.outbox.clear()

    def ack(self, link: UdpMavLink, src: Any, command: int, result: int, reason: str = "") -> None:
        if reason:
            sev = (
                mavlink.MAV_SEVERITY_CRITICAL
                if result != mavlink.MAV_RESULT_ACCEPTED
                else mavlink.MAV_SEVERITY_INFO
            )
            self.statustext(sev, reason)
        self.counters[f"ack_{result}"] += 1
        link.send(
            mavlink.MAVLink_command_ack_message(
                command, result, 0, 0, src.get_srcSystem(), src.get_srcComponent()
            )
        )

    # ---- incoming ------------------------------------------------------------------------
    def _drop(self, kind: str, msg: Any) -> None:
        self.counters[kind] += 1
        n = self.counters[kind]
        if n <= 3 or n % 1000 == 0:
            log.warning("sysid %d: dropped %s (%s, #%d)", self.sysid, msg.get_type(), kind, n)

    def _for_me(self, msg: Any) -> bool:
        ts = getattr(msg, "target_system", 0)
        tc = getattr(msg, "target_component", 0)
        if ts not in (0, self.sysid):
            self._drop("wrong_target_system", msg)
            return False
        if tc not in (0, self.compid) and msg.get_type() != "SET_MODE":
            self._drop("wrong_target_component", msg)
            return False
        return True

    def handle(self, msg: Any, link: UdpMavLink) -> None:
        """React to one incoming message (never raises: a failure is counted and logged)."""
        t = msg.get_type()
        try:
            if t in _TARGETED and not self._for_me(msg):
                return
            inbound.dispatch(self, t, msg, link)
        except Exception:
            self.counters["handler_error"] += 1
            log.exception("sysid %d: error handling %s", self.sysid, t)

    def reclaim_rotors(self, why: str) -> None:
        """End direct motor control: the flight controller flies again (an accepted mode change,
        commanded or the commander's own, or disarming). Its integrators start afresh."""
        self.dock_brake = None
        self.row[L.M_BRAKE] = 0.0
        if not self.motors.active:
            return
        self.motors.release()
        reset_state(self.row)
        self.counters["motors_released"] += 1
        log.info("sysid %d: direct motor control released (%s)", self.sysid, why)

    # ---- the tick ------------------------------------------------------------------------
    def control(self, dt_s: float) -> None:
        """Commander and controller for this tick; sets the rotor speed command in the world."""
        self.refresh_gains()
        bad = vehicle_tick(self._V, self._K, self.world.S, dt_s)
        self.after_tick(dt_s, bad)

    def after_tick(self, dt_s: float, bad: int) -> None:
        """What the compiled tick left to Python: this Cobot's tick if it needed the commander, the
        operator messages, the count of non-finite rotor commands."""
        if self.row[L.T_PYTHON] != 0.0:
            bad += self.python_tick(dt_s)
        elif self.commander.outbox:
            self._flush_commander()
        if bad:
            self.world.nan_commands += bad
        if self.row[L.S_T] >= self._fence_next_t:
            self._geofence_tick()

    def _geofence_tick(self) -> None:
        """The geofence at GEOFENCE_PERIOD_S of vehicle time (PX4's navigator loop, 20 Hz) while
        armed and in the air; GF_ACTION once per breach, again only after being back inside."""
        c = self.commander
        self._fence_next_t = float(self.row[L.S_T]) + GEOFENCE_PERIOD_S
        if not c.armed or c.landed:
            self.fence_breach = None
            return
        s = self.sensed
        why = self.fence_violation(s.p_ned_m)
        if why is None or self.fence_breach is not None:
            self.fence_breach = why
            return
        self.fence_breach = why
        self.counters["geofence_breaches"] += 1
        action = self.params.get_int("GF_ACTION")
        if action == 0:
            return
        mode_before = c.mode
        c.geofence_breach(s, action, why)
        if c.mode is not mode_before or not c.armed:
            self.reclaim_rotors("geofence")
        self._flush_commander()

    def fence_violation(self, p_ned_m: tuple[float, float, float]) -> str | None:
        """Why ``p_ned_m`` is outside the geofence (the uploaded fence, GF_MAX_*), or None."""
        if self.plans.version[FENCE] != self._fence_version:
            self._fence_version = self.plans.version[FENCE]
            self.geofence = Geofence.of(self.plans.items[FENCE], self.geo)
        hor, ver = self.params.get("GF_MAX_HOR_DIST"), self.params.get("GF_MAX_VER_DIST")
        if self.geofence.empty and hor <= 0.0 and ver <= 0.0:
            return None
        return self.geofence.check(p_ned_m, self.commander.home_ned_m, hor, ver)

    def python_tick(self, dt_s: float) -> int:
        """The tick with ``Commander.update`` in Python (its events), then the compiled rest."""
        c = self.commander
        mode_before, armed_before = c.mode, c.armed
        sensed = self.sensed
        sp = c.update(sensed, dt_s)
        if not c.armed:
            self.reclaim_rotors("disarmed")
        elif c.mode is not mode_before and self.dock_brake is None:
            # The commander's own mode change (a failsafe); it does not end the dock brake: the
            # flight controller cannot fly a docked vehicle. A commanded one does (commands.py).
            self.reclaim_rotors("mode change")
        msg = self.motors.tick(float(self.row[L.S_T]), self.params.get("SIM_MOTOR_TO"))
        if msg is not None:
            if sensed.docked and c.armed and self.params.get_int("SIM_DOCK_BRK") == 1:
                self.dock_brake = dock_brake_start(self._gyro_y_rad_s())
                self.counters["dock_brakes"] += 1
                msg += "; docked: braking the roll with own rotors"
            self.statustext(mavlink.MAV_SEVERITY_CRITICAL, msg)
        self._dock_brake_tick(sensed, c.armed, dt_s)
        write_setpoint(self.row, sp)
        bad = int(finish(self.row, self.krow, self.world.S, self.index, dt_s, armed_before != c.armed))
        self._flush_commander()
        return bad

    def _gyro_y_rad_s(self) -> float:
        """The filtered gyro about body y (the cascade's low-pass, one tick old), else the raw."""
        lp = self.ctrl.gyro_lp_rad_s
        return float(lp[1]) if lp is not None else float(self.row[L.S_GYRO + 1])

    def _dock_brake_tick(self, sensed: Sensed, armed: bool, dt_s: float) -> None:
        """While docked with the direct commands timed out: the brake's speeds as the direct ones
        (``fc/dock_brake.py``); the row's M_BRAKE keeps this tick in Python until it ends."""
        m = self.motors
        if self.dock_brake is not None and not (m.active and m.stopped and sensed.docked and armed):
            self.dock_brake = None  # a command accepted, the rotors handed back, undocked or disarmed
        if self.dock_brake is not None:
            up_B = rotate_inv(sensed.q_ned_frd, (0.0, 0.0, -1.0))
            self.dock_brake, out = dock_brake_step(
                self.brake_gains, self.dock_brake, self._gyro_y_rad_s(), up_B, dt_s
            )
            m.speeds_rad_s = out.rotor_speed_rad_s
        self.row[L.M_BRAKE] = 0.0 if self.dock_brake is None else 1.0

    # ---- telemetry -----------------------------------------------------------------------
    def system_status(self) -> int:
        c = self.commander
        if c.terminated or c.battery_level >= 3:
            return int(mavlink.MAV_STATE_EMERGENCY)
        if c.failsafe or c.battery_level == 2:
            return int(mavlink.MAV_STATE_CRITICAL)
        return int(mavlink.MAV_STATE_ACTIVE if c.armed else mavlink.MAV_STATE_STANDBY)

    @property
    def mode(self) -> FlightMode:
        return self.commander.mode

    @property
    def armed(self) -> bool:
        return self.commander.armed

    @property
    def home_ned_m(self) -> tuple[float, float, float]:
        return self.commander.home_ned_m

    def landed_state(self) -> int:
        return self.commander.landed_state()

    def cobot_state(self) -> CobotState:
        return self.world.cobot_state(self.index)

    def dock_status(self) -> DockStatus:
        return self.world.dock_status(self.index)

    def partner_sysid(self, dock: DockStatus) -> int:
        return self._sysid_of(dock.partner_index) if dock.partner_index >= 0 else 0

    def comm_errors(self) -> tuple[int, int]:
        """(SYS_STATUS drop_rate_comm in 1/100 %, errors_comm) from the links' counters."""
        rx = sum(lk.counters["rx_messages"] for lk in self.links)
        bad = sum(lk.counters[k] for lk in self.links for k in _COMM_ERRORS)
        drop = int(10000 * bad / (rx + bad)) if rx + bad else 0
        return min(drop, 10000), bad

    def energy_ranges(self, state: CobotState) -> tuple[float, float]:
        """(range rolling, range flying) for SHAPESHIFTER_ENERGY_STATUS (7 us: when it is due)."""
        w = self.world
        dock = self.dock_status()
        mate = w.cobot_state(dock.partner_index) if dock.docked and dock.partner_index >= 0 else None
        return energy_range.ranges_m(self.cfg, w, state, mate)

    def max_thrust(self) -> float:
        return self.max_thrust_N

    def publish(self) -> None:
        """Send the streams due now on each link, all of a link in one datagram: the hot ones
        packed compiled (``jit_telemetry``), the others from ``BUILDERS`` (``Fleet.publish`` does
        the same for every vehicle of a loop)."""
        t = self.world.t_s
        tel = self._tel
        tel.pack(self.links, self._V, self._K, self.world.S, self._LJ, t)
        tel.queue(self.links)
        self.publish_cold(t)
        for lk in self.links:
            lk.flush()

    def cold_due_at(self) -> float:
        """The vehicle time from which a stream that is not hot may be due (or HOME on change)."""
        if self.commander.home_changed or self.navigator.changed:
            return -math.inf
        return min(self.mission.due_at(), *(table.soonest for _, table in self._tables))

    def publish_cold(self, t: float) -> None:
        """Queue the streams due now that ``jit_telemetry`` does not pack, after the hot ones, and
        the mission manager's (its retries, time-outs and progress messages)."""
        self.mission.tick(self, *self.mission_progress(), tuple(self.navigator.take_jump_changes()))
        due = [table.due_cold(t) for _, table in self._tables]
        if self.commander.home_changed:
            self.commander.home_changed = False
            for ids in due:
                if _HOME not in ids:
                    ids.append(_HOME)
        snap: Snapshot | None = None
        built: dict[int, tuple[Any, ...]] = {}
        for (lk, _), ids in zip(self._tables, due, strict=True):
            for mid in ids:
                vals = built.get(mid)
                if vals is None:
                    if snap is None:
                        snap = Snapshot(self, self.row.tolist(), with_ranges=any(_ENERGY in d for d in due))
                    vals = built[mid] = BUILDERS[mid](snap)
                lk.queue_values(mid, vals)

    def mission_progress(self) -> tuple[int, int, int]:
        """(MISSION_CURRENT seq, the last item reached or -1, MISSION_STATE) as PX4 reports them."""
        nav, mode = self.navigator, self.commander.mode
        state = nav.state(mode is FlightMode.MISSION, mode is FlightMode.HOLD)
        nav.changed = False
        return self.plans.current_seq, nav.reached, state

    def send_message_now(self, link: UdpMavLink, msg_id: int) -> bool:
        """One message on request (MAV_CMD_REQUEST_MESSAGE); False if it cannot be built."""
        if msg_id not in BUILDERS:
            return False
        link.send_values(msg_id, BUILDERS[msg_id](Snapshot(self, self.row.tolist(), with_ranges=True)))
        return True
