"""The rolling loop: one pass per HIGHRES_IMU of the leading Cobot, and the rolling safety stop.

gyro (the leading Cobot's FRD) -> P (``top_to_pair_rate`` / ``base_to_pair_rate``) minus the gyro
bias learnt at rest -> PI (``roll_control``; the setpoint from ``roll_supervisor``, a procedure's
rate, or zero while holding) -> allocation -> four speeds per Cobot in SHAPESHIFTER_MOTOR_COMMAND
(PX4 motor order, rad/s), stamped with that IMU sample's vehicle time, so in lockstep simulation
the loop runs on vehicle time. The motor commands to both Cobots go out first; only then does
anything else (a decimated copy for the GCS, the GCS's copy of the IMU frame) happen.

Safety (``safety.rolling_fault``): while the loop runs, a quiet Cobot link or a stale leading IMU
commands zero speeds with ZERO_TORQUE to both and falls back to DOCKED (``safety_stop``).
"""

from __future__ import annotations

from companion.control.allocation import ZERO_SPEEDS, PairAllocation
from companion.control.gyro_bias import RestBias
from companion.control.roll_control import RollInputError, roll_step
from companion.control.safety import rolling_fault
from companion.settings import MOTOR_MSG_LEGACY, CompanionSettings
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.config.geometry import base_to_pair_rate, top_to_pair_rate
from sitl_models.config.params import SimConfig

from .core import Outbox, PairCore, Speeds4, Vec3
from .state import PairConfig


class RateLoop(PairCore):
    def __init__(self, cfg: SimConfig, settings: CompanionSettings, outbox: Outbox) -> None:
        super().__init__(cfg, settings, outbox)
        self.alloc = PairAllocation.from_config(cfg)
        self.bias = RestBias()
        # Inertia about the contact line (rolling without slip): J_y + m l^2, for the feedforward.
        self.j_contact_kg_m2 = (
            cfg.pair_inertia_kg_m2()[1] + cfg.pair_mass_kg() * cfg.pair.cylinder_radius_m**2
        )
        self.last_imu_us: int | None = None  # the leading IMU's last sample (vehicle time)
        self.motor_seq = [0, 0]  # SHAPESHIFTER_MOTOR_COMMAND.seq per Cobot
        self._motor_raw = [b"", b""]  # the last motor command frame sent to each Cobot
        hz = settings.motor_echo_hz
        self._echo_period_s = 1.0 / hz if hz > 0.0 else 0.0
        self._echo_next_s = [-1e9, -1e9]  # companion clock: when each Cobot's next copy is due
        self._recovery_reported = False  # "links back" said for the current safety stop

    def _pair_rate(self, gyro_B: Vec3) -> Vec3:
        return top_to_pair_rate(gyro_B) if self.imu == self.top else base_to_pair_rate(gyro_B)

    def holding(self) -> bool:
        """DOCKED with both Cobots armed: the rate loop holds omega = 0 (a brake, e.g. on a slope)."""
        return self.config == PairConfig.DOCKED and all(v.armed for v in self.views)

    def controlling(self) -> bool:
        return not self.safety_stop and (
            self.config == PairConfig.ROLLING
            or (self.config == PairConfig.UNDOCKING and self.rate_procedure is not None)
            or self.holding()
        )

    def _on_leading_imu(self, time_us: int, gyro_B: Vec3, now_s: float) -> None:
        raw = self._pair_rate(gyro_B)
        dt = 0.0 if self.last_imu_us is None else max(0.0, (time_us - self.last_imu_us) * 1e-6)
        self.last_imu_us = time_us
        at_rest = (
            self.config == PairConfig.DOCKED
            and not self.safety_stop
            and not self.holding()
            and now_s - self.entered_s >= 0.3
            and max(abs(x) for x in raw) < 0.05
        )
        if at_rest:
            self.bias.rest_sample(raw, dt)
        else:
            self.bias.interrupt()
        omega = self.bias.correct(raw)
        self.omega_P = omega
        if self.config in (PairConfig.DOCKED, PairConfig.ROLLING, PairConfig.UNDOCKING) and dt < 0.5:
            self.roll.integrate(omega[1], dt)
        if not any(self.motor_hold):
            return
        if self.controlling() and not all(v.armed for v in self.views):
            # Both Cobots' rotors are needed for a pure torque (f_cmd = 0): with one side still
            # disarmed the other would lift the pair. Hold zero until both are armed.
            self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, time_us, zero_torque=False, now_s=now_s)
            return
        if self.controlling():
            ff: Vec3 = (0.0, 0.0, 0.0)
            if self.config == PairConfig.ROLLING:
                omega_des = self.roll.update(now_s, omega[1])
                ff = (0.0, self.j_contact_kg_m2 * self.roll.alpha_cmd_y_rad_s2, 0.0)
                if self.roll.timed_out:  # an event: the setpoint stream went quiet mid-roll
                    self.roll.timed_out = False
                    self.roll_latched = self.roll.last_result
            elif self.config == PairConfig.UNDOCKING:
                assert self.rate_procedure is not None
                omega_des = self.rate_procedure
            else:
                omega_des = (0.0, 0.0, 0.0)
            try:
                self.pi, out = roll_step(self.s.gains, self.alloc, self.pi, omega_des, omega, dt, ff)
            except RollInputError:
                self.counters["bad_imu"] += 1
                return
            self.counters["imu_steps"] += 1
            speeds = {self.top: out.rotors.n_top_px4_rad_s, self.base: out.rotors.n_base_px4_rad_s}
            self._send_motors(speeds, time_us, zero_torque=False, now_s=now_s)
            if self.config == PairConfig.ROLLING and self.roll.at_rest(now_s, omega[1]):
                rolled = self.roll.distance_m - self.roll.start_distance_m
                why = f"{self.roll.last_result or 'roll stopped'}; rolled {rolled:.2f} m"
                self.roll.idle()
                self._enter(PairConfig.DOCKED, now_s, why)
        else:
            held = {i: self.direct_speeds.get(i, ZERO_SPEEDS) for i in (0, 1)}
            if self.safety_stop:
                held = {0: ZERO_SPEEDS, 1: ZERO_SPEEDS}
            self._send_motors(held, time_us, zero_torque=self.safety_stop, now_s=now_s)

    def _send_motors(self, speeds: dict[int, Speeds4], time_us: int, zero_torque: bool, now_s: float) -> None:
        for i in (self.top, self.base):
            v = self.views[i]
            if not self.motor_hold[i] or not (v.armed or zero_torque):
                continue
            self.motor_seq[i] += 1
            n = speeds[i]
            if self.s.motor_message == MOTOR_MSG_LEGACY:
                n_max = self.cfg.cobot.max_rotor_speed_rad_s(self.cfg.world)
                raw = self.enc.actuator_control_target(v.sysid, v.compid, time_us, [x / n_max for x in n])
            else:
                raw = self.enc.motor_command(v.sysid, v.compid, time_us, self.motor_seq[i], n, zero_torque)
            self.out.to_cobot(i, raw)
            self._motor_raw[i] = raw
            self.counters["motor_commands"] += 1
        # Both motor commands are out: what follows is off the loop's critical path.
        if self._echo_period_s > 0.0:
            self._echo_motors(speeds, time_us, zero_torque, now_s)

    def _echo_motors(self, speeds: dict[int, Speeds4], time_us: int, zero_torque: bool, now_s: float) -> None:
        """A copy of each Cobot's motor command to the GCS, at most every ``_echo_period_s``.

        The GCS sees the commanded speeds beside the measured ones (ACTUATOR_OUTPUT_STATUS). The
        copy is the frame the Cobot got (same seq, speeds, time_usec, flags); with the legacy
        motor message it is the SHAPESHIFTER_MOTOR_COMMAND that would have been sent (rad/s).
        """
        for i in (self.top, self.base):
            v = self.views[i]
            if not self.motor_hold[i] or not (v.armed or zero_torque) or now_s < self._echo_next_s[i]:
                continue
            nxt = self._echo_next_s[i] + self._echo_period_s
            self._echo_next_s[i] = nxt if nxt > now_s else now_s + self._echo_period_s
            raw = self._motor_raw[i]
            if self.s.motor_message == MOTOR_MSG_LEGACY:
                raw = self.enc.motor_command(
                    v.sysid, v.compid, time_us, self.motor_seq[i], speeds[i], zero_torque
                )
            self.out.to_gcs(raw)
            self.counters["motor_echoes"] += 1

    def _hold_without_imu(self, now_s: float) -> None:
        """The leading IMU clocks the motor commands; without it, hold zero speeds ourselves."""
        lead = self.views[self.imu]
        if lead.last_imu_s is None or now_s - lead.last_imu_s > self.s.watchdog.imu_timeout_s:
            t_us = (self.last_imu_us or 0) + int((now_s - (lead.last_imu_s or now_s)) * 1e6)
            self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, t_us, zero_torque=True, now_s=now_s)

    def _fault(self, now_s: float) -> str | None:
        lead = self.views[self.imu]
        return rolling_fault(
            self.s.watchdog,
            now_s,
            [v.last_rx_s for v in self.views],
            [v.sysid for v in self.views],
            lead.last_imu_s,
            lead.sysid,
        )

    def _watch_recovery(self, now_s: float) -> None:
        """In a safety stop: say once when the links and the leading IMU are back (it stays stopped)."""
        if self._recovery_reported or self._fault(now_s) is not None:
            return
        self._recovery_reported = True
        self.report(
            "safety stop: links and leading IMU back; the pair stays stopped (zero torque) until "
            "the operator asks to roll (SET_CONFIGURATION ROLLING, ROLL_DISTANCE) or undock",
            d.MAV_SEVERITY_NOTICE,
        )

    def _watchdog(self, now_s: float) -> None:
        why = self._fault(now_s)
        if why is None:
            return
        self.safety_stop = True
        self.safety_reason = why
        self.roll_latched = why
        self._recovery_reported = False
        self.counters["safety_stops"] += 1
        self.motor_hold = [True, True]
        t_us = self.last_imu_us or 0
        self._send_motors({0: ZERO_SPEEDS, 1: ZERO_SPEEDS}, t_us, zero_torque=True, now_s=now_s)
        self.report(why + ": zero torque to both", d.MAV_SEVERITY_CRITICAL)
        self.roll.idle()
        self._enter(PairConfig.DOCKED, now_s, why)
