"""The PX4-like MAVLink face of one simulated Cobot: messages in, rotor commands and telemetry out.

A ``Vehicle`` is handed its world, its index and its links (``UdpMavLink``, opened by the caller).
Per vehicle tick the loop calls ``control(dt)`` (commander -> flight controller or direct motor
commands -> ``world.set_rotor_speed_cmd``) before the physics steps and ``publish()`` after them;
``handle(msg, link)`` is called for every message as it arrives. Commands are in ``commands.py``,
parameters in ``param_protocol.py``.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Callable
from typing import Any

from companion.airframe.params import Airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.vehicle.fc.cascade import ControlOutput, ControlState, Stop, control_step, gyro_lowpass
from sitl_models.vehicle.mavlink.link import UdpMavLink
from sitl_models.vehicle.mavlink.motor_direct import MotorDirect
from sitl_models.vehicle.mavlink.streams import StreamTable
from sitl_models.vehicle.mavlink.telemetry import API_RATES_HZ, BUILDERS, GCS_RATES_HZ, Snapshot
from sitl_models.world_api import WorldLike

from . import energy_range
from .commander import Commander, Sensed
from .geodesy import GeoOrigin
from .mavlink import inbound
from .vehicle_params import build_gains, make_store

log = logging.getLogger("shapeshifter.sitl.vehicle")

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
        self.params = make_store(cfg, self.sysid)
        for name, value in (extra_params or {}).items():
            self.params.set(name, value, force=True)
        self._gains_version = -1
        self.gains = build_gains(self.params, cfg, reversed_spin)
        self.hover_N = cfg.cobot.mass_kg * cfg.world.gravity_m_s2
        self.max_thrust_N = cfg.cobot.max_thrust_total_N
        self.geo = GeoOrigin.of(cfg.world)
        self.sample()
        self.commander = Commander(
            self.params, self.hover_N, cfg.world.gravity_m_s2, home_ned_m=self._est.p_ned_m
        )
        self.ctrl = ControlState()
        self.ctrl_out = ControlOutput((0.0, 0.0, 0.0, 0.0), 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None)
        energy_range.warm_up(cfg)
        self.motors = MotorDirect(cfg.cobot.max_rotor_speed_rad_s(cfg.world))
        self.streams = {id(api): StreamTable(API_RATES_HZ, BUILDERS, tick_s)}
        if gcs is not None:
            self.streams[id(gcs)] = StreamTable(GCS_RATES_HZ, BUILDERS, tick_s)
        self.counters: Counter[str] = Counter()
        self.on_timesync_reply = on_timesync_reply
        self._said: dict[str, float] = {}

    # ---- sensing -------------------------------------------------------------------------
    def sample(self) -> None:
        """Read the world once for this tick (the IMU and estimate draw seeded noise per call, so
        the number of reads per tick must not depend on what arrives on the links)."""
        w, i = self.world, self.index
        self._st = w.cobot_state(i)
        self._imu = w.imu(i)
        self._est = w.estimate(i)
        self._dock = w.dock_status(i)
        st, est = self._st, self._est
        self._sensed = Sensed(
            t_s=w.t_s,
            p_ned_m=est.p_ned_m,
            v_ned_m_s=est.v_ned_m_s,
            q_ned_frd=est.q_ned_frd,
            on_ground=st.on_ground,
            docked=st.docked,
            dock_pose=st.dock_pose,
            battery_fraction=st.battery.remaining_fraction,
        )

    @property
    def sensed(self) -> Sensed:
        return self._sensed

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
            msg = mavlink.MAVLink_statustext_message(severity, chunk, text_id, seq)
            for lk in self.links:
                lk.send(msg)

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
        if not self.motors.active:
            return
        self.motors.release()
        self.ctrl = ControlState(gyro_lp_rad_s=self.ctrl.gyro_lp_rad_s)
        self.counters["motors_released"] += 1
        log.info("sysid %d: direct motor control released (%s)", self.sysid, why)

    # ---- the tick ------------------------------------------------------------------------
    def control(self, dt_s: float) -> None:
        """Commander and controller for this tick; sets the rotor speed command in the world."""
        if self.params.version != self._gains_version:
            self.gains = build_gains(self.params, self.cfg, self.reversed_spin)
            self._gains_version = self.params.version
        s = self._sensed
        c = self.commander
        mode_before, armed_before = c.mode, c.armed
        sp = c.update(s, dt_s)
        if c.mode is not mode_before or not c.armed:
            self.reclaim_rotors("mode change" if c.armed else "disarmed")
        if armed_before != c.armed or (c.landed and not c.engaged):
            self.ctrl = ControlState(gyro_lp_rad_s=self.ctrl.gyro_lp_rad_s)
        msg = self.motors.tick(s.t_s, self.params.get("SIM_MOTOR_TO"))
        if msg is not None:
            self.statustext(mavlink.MAV_SEVERITY_CRITICAL, msg)
        imu = self._imu
        if self.motors.active and c.armed:
            n = self.motors.speeds_rad_s
            self.ctrl_out = ControlOutput(n, 0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None)
            # the cascade does not run, but the gyro filter must (rate telemetry, next hand-back)
            lp = gyro_lowpass(self.ctrl.gyro_lp_rad_s, imu.gyro_B_rad_s, dt_s, self.gains.gyro_cutoff_hz)
            self.ctrl = ControlState(gyro_lp_rad_s=lp)
        else:
            if not c.armed:
                sp = Stop()
            self.ctrl, self.ctrl_out = control_step(
                self.gains,
                self.ctrl,
                sp,
                s.p_ned_m,
                s.v_ned_m_s,
                s.q_ned_frd,
                imu.gyro_B_rad_s,
                dt_s,
                c.constraints,
                c.landed,
            )
        c.last_thrust_cmd_N = self.ctrl_out.thrust_sp_N
        self.world.set_rotor_speed_cmd(self.index, self.ctrl_out.rotor_speed_rad_s)
        self._flush_commander()

    def system_status(self) -> int:
        c = self.commander
        if c.terminated or c.battery_level >= 3:
            return int(mavlink.MAV_STATE_EMERGENCY)
        if c.failsafe or c.battery_level == 2:
            return int(mavlink.MAV_STATE_CRITICAL)
        return int(mavlink.MAV_STATE_ACTIVE if c.armed else mavlink.MAV_STATE_STANDBY)

    def snapshot(self, with_ranges: bool = False) -> Snapshot:
        """Everything the telemetry reads (``with_ranges``: also the energy ranges, 7 us each)."""
        w, c = self.world, self.commander
        dock = self._dock
        rr = rf = math.nan
        if with_ranges:
            mate = w.cobot_state(dock.partner_index) if dock.docked and dock.partner_index >= 0 else None
            rr, rf = energy_range.ranges_m(self.cfg, w, self._st, mate)
        partner = self._sysid_of(dock.partner_index) if dock.partner_index >= 0 else 0
        rx = sum(lk.counters["rx_messages"] for lk in self.links)
        bad = sum(
            lk.counters[k]
            for lk in self.links
            for k in ("bad_crc", "signature_rejected", "bad_prefix", "bad_length", "malformed", "truncated")
        )
        drop = int(10000 * bad / (rx + bad)) if rx + bad else 0
        return Snapshot(
            t_s=w.t_s,
            sysid=self.sysid,
            state=self._st,
            imu=self._imu,
            est=self._est,
            dock=dock,
            mode=c.mode,
            armed=c.armed,
            system_status=self.system_status(),
            landed_state=c.landed_state(),
            geo=self.geo,
            home_ned_m=c.home_ned_m,
            gyro_lp_B_rad_s=self.ctrl.gyro_lp_rad_s or (0.0, 0.0, 0.0),
            q_sp_ned_frd=self.ctrl_out.q_sp_ned_frd,
            rate_sp_B_rad_s=self.ctrl_out.rate_sp_B_rad_s,
            thrust_sp_frac=self.ctrl_out.thrust_sp_N / self.max_thrust_N,
            partner_sysid=partner,
            cells=self.cfg.cobot.battery.cells_in_series,
            drop_rate_comm=min(drop, 10000),
            errors_comm=bad,
            range_roll_m=rr,
            range_fly_m=rf,
        )

    def publish(self) -> None:
        """Send the streams due now on each link."""
        t = self.world.t_s
        due = {lk_id: table.due(t) for lk_id, table in self.streams.items()}
        if self.commander.home_changed:
            self.commander.home_changed = False
            for ids in due.values():
                if mavlink.MAVLINK_MSG_ID_HOME_POSITION not in ids:
                    ids.append(mavlink.MAVLINK_MSG_ID_HOME_POSITION)
        if not any(due.values()):
            return
        energy = mavlink.MAVLINK_MSG_ID_SHAPESHIFTER_ENERGY_STATUS
        snap = self.snapshot(with_ranges=any(energy in ids for ids in due.values()))
        built: dict[int, Any] = {}
        for lk in self.links:
            for mid in due[id(lk)]:
                m = built.get(mid)
                if m is None:
                    m = built[mid] = BUILDERS[mid](snap)
                lk.send(m)

    def send_message_now(self, link: UdpMavLink, msg_id: int) -> bool:
        """One message on request (MAV_CMD_REQUEST_MESSAGE); False if it cannot be built."""
        if msg_id not in BUILDERS:
            return False
        link.send(BUILDERS[msg_id](self.snapshot(with_ranges=True)))
        return True
