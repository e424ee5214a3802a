"""End to end: the real SITL (``shapeshifter sitl --lockstep``) and the companion as subprocesses on
free ports, a pymavlink GCS in the test. Both Cobots take off, the base lands, they dock, the pair
rolls 10 m along +x on flat Titan at a commanded rate and stops, undocks (the top lifted off by
direct motor commands, then handed to its flight controller by DO_SET_MODE OFFBOARD: it stays
armed), both fly and land; and
killing the companion while rolling lets the vehicles' own motor timeout stop the rotors.

Tolerances (stated here, checked below): during the roll's cruise the measured body rate about
y_P (leading IMU as the GCS receives it, 250 Hz, noise 0.003 rad/s and a constant bias of a few
mrad/s that the companion learns at rest and removes) has a mean within 0.02 rad/s of the
command and 95% of its samples within 0.05 rad/s of it; the distance the pair's axis moved (truth, from both
Cobots' LOCAL_POSITION_NED) is within 5% of omega l t (t: the roll's duration less the ramps'
lost time, omega/a) and of the 10 m asked, and within 2% of the companion's own omega l dt.
"""

from __future__ import annotations

import math
import signal
import socket
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import mav_datagrams
import pytest
from chain import Chain, free_ports

from companion.airframe.loader import load_airframe
from companion.control.roll_supervisor import RollLimits
from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.command_retry import CommandRetry
from mavlink_dialect.generated import shapeshifter as d

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(400)]

CFG = load_airframe("titan")
L_M = CFG.pair.cylinder_radius_m
COMPANION = 191


class Mission:
    """SITL + companion subprocesses and a GCS connection through the companion."""

    def __init__(self, tmp: Path, sitl_gcs_port: int | None = None) -> None:
        p0, p1, pg = free_ports(3)
        self.tmp = tmp
        self.chain = Chain(tmp)
        self.stats = tmp / "companion_stats.json"
        self.gcs = loader.mavlink_connection(f"udpin:127.0.0.1:{pg}", source_system=255, source_component=190)
        self.gcs.port.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
        try:  # the companion first, up by its own word, then the SITL that sends to it
            self.companion = self.chain.companion((p0, p1), pg, args=["--stats", str(self.stats)])
            self.chain.sitl(api_remote_ports=[p0, p1], gcs_remote_port=sitl_gcs_port, args=["--seed", "3"])
        except BaseException:
            self.close()
            raise
        self.last: dict[tuple[int, str], Any] = {}
        self.texts: list[tuple[int, str]] = []
        self.imu_top: list[tuple[float, float]] = []  # (vehicle time s, omega_y in P)
        self.record_imu = False
        self.top_disarmed_undocking = 0  # heartbeats of Cobot 1 disarmed while UNDOCKING

    def pump(self, seconds: float = 0.05) -> None:
        end = time.monotonic() + seconds
        while True:
            for m in mav_datagrams.messages(self.gcs, end - time.monotonic()):
                self.on_message(m)
            if time.monotonic() >= end:
                return

    def on_message(self, m: Any) -> None:
        t, s = m.get_type(), m.get_srcSystem()
        self.last[(s, t)] = m
        if t == "STATUSTEXT":
            self.texts.append((s, str(m.text)))
        elif t == "HIGHRES_IMU" and s == 1 and self.record_imu:
            self.imu_top.append((m.time_usec * 1e-6, -m.ygyro))  # top FRD: y_top = -y_P
        elif t == "HEARTBEAT" and s == 1 and self.config() == PairConfig.UNDOCKING:
            self.top_disarmed_undocking += not m.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED

    def vehicle_time_s(self) -> float:
        m = self.last.get((1, "HIGHRES_IMU")) or self.last.get((1, "ATTITUDE"))
        if m is None:
            return 0.0
        return float(m.time_usec * 1e-6 if m.get_type() == "HIGHRES_IMU" else m.time_boot_ms * 1e-3)

    def wait(self, cond: Callable[[], bool], sim_s: float, what: str, wall_s: float = 120.0) -> None:
        t0, w0 = self.vehicle_time_s(), time.monotonic()
        while not cond():
            self.pump(0.02)
            if self.vehicle_time_s() - t0 > sim_s or time.monotonic() - w0 > wall_s:
                said = "\n".join(f"{s}: {x}" for s, x in self.texts[-25:])
                raise AssertionError(f"timed out waiting for {what}; last STATUSTEXTs:\n{said}")

    def command(self, sysid: int, compid: int, cmd: int, *params: float) -> None:
        p = [*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:7]
        self.gcs.mav.command_long_send(sysid, compid, cmd, 0, *p)

    def command_acked(self, cmd: int, *params: float, sim_s: float = 5.0) -> int:
        """A command to the companion, sent again (confirmation counted up) every second of
        vehicle time without its final ack, as a GCS runs MAVLink's command protocol
        (``mavlink_dialect.command_retry``): a datagram dropped under load costs a resend, not
        the test. Returns the result."""
        self.last.pop((COMPANION, "COMMAND_ACK"), None)
        retry = CommandRetry(timeout_s=1.0, retries=255)
        seen: Any = None

        def acked_or_resent() -> bool:
            nonlocal seen
            m = self.last.get((COMPANION, "COMMAND_ACK"))
            if m is not None and m is not seen and m.command == cmd:
                seen = m
                if retry.on_ack(int(m.result), self.vehicle_time_s()):
                    return True
            if retry.due(self.vehicle_time_s()):
                p = [*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:7]
                self.gcs.mav.command_long_send(COMPANION, COMPANION, cmd, retry.confirmation, *p)
            return False

        self.wait(acked_or_resent, sim_s, f"the ack of command {cmd}")
        assert retry.result is not None
        return retry.result

    def ack(self, sysid: int, cmd: int) -> int | None:
        m = self.last.get((sysid, "COMMAND_ACK"))
        return int(m.result) if m is not None and m.command == cmd else None

    def config(self) -> int | None:
        m = self.last.get((COMPANION, "SHAPESHIFTER_CONFIGURATION"))
        return None if m is None else int(m.configuration)

    def alt_m(self, sysid: int) -> float:
        m = self.last.get((sysid, "LOCAL_POSITION_NED"))
        return -m.z if m is not None else -math.inf

    def xy(self, sysid: int) -> tuple[float, float]:
        m = self.last[(sysid, "LOCAL_POSITION_NED")]
        return (m.x, m.y)

    def armed(self, sysid: int) -> bool:
        m = self.last.get((sysid, "HEARTBEAT"))
        return bool(m is not None and m.base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED)

    def takeoff(self, sysid: int) -> None:
        self.command(sysid, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        self.command(sysid, 1, d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, math.nan, math.nan, math.nan, math.nan)

    def close(self) -> None:
        self.chain.close()
        self.gcs.close()


@pytest.fixture
def mission(tmp_path: Path) -> Iterator[Mission]:
    m = Mission(tmp_path)
    try:
        yield m
    finally:
        m.close()


def _dock(m: Mission) -> tuple[float, float]:
    """Request docking (top 1 onto base 2) and wait for DOCKED; returns the pair axis' x, y."""
    result = m.command_acked(loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 2, 1, 1)
    assert result == d.MAV_RESULT_ACCEPTED, m.texts[-5:]
    m.wait(lambda: m.config() == PairConfig.DOCKED, 90, "DOCKED")
    m.pump(0.3)
    (x1, y1), (x2, y2) = m.xy(1), m.xy(2)
    return (0.5 * (x1 + x2), 0.5 * (y1 + y2))


def test_fly_dock_roll_10m_undock_fly_land(mission: Mission) -> None:
    m = mission
    m.wait(lambda: (1, "HEARTBEAT") in m.last and (2, "HEARTBEAT") in m.last and m.config() is not None,
           30, "both Cobots and the companion")  # fmt: skip
    # Both take off; the base (sysid 2) lands again.
    m.takeoff(1)
    m.takeoff(2)
    m.wait(lambda: m.alt_m(1) > 2.0 and m.alt_m(2) > 2.0, 30, "both airborne")
    m.command(2, 1, d.MAV_CMD_NAV_LAND)
    m.wait(lambda: not m.armed(2) and m.alt_m(2) < 0.3, 40, "base landed and disarmed")
    # Dock.
    x0, y0 = _dock(m)
    assert any("docking done" in t for s, t in m.texts if s == COMPANION)
    yaw_base = m.last[(2, "ATTITUDE")].yaw
    # Roll 10 m along +x_P at 1.5 rad/s.
    rate = 1.5
    m.record_imu = True
    assert m.command_acked(loader.CMD_ROLL_DISTANCE, 10.0, rate) == d.MAV_RESULT_ACCEPTED, m.texts[-5:]
    m.wait(lambda: m.config() == PairConfig.ROLLING, 5, "ROLLING")
    t_start = m.vehicle_time_s()
    m.wait(lambda: m.config() == PairConfig.DOCKED, 60, "roll done")
    t_end = m.vehicle_time_s()
    m.record_imu = False
    m.pump(0.3)
    (x1, y1), (x2, y2) = m.xy(1), m.xy(2)
    dx, dy = 0.5 * (x1 + x2) - x0, 0.5 * (y1 + y2) - y0
    rolled = math.hypot(dx, dy)
    # Along +x_P: the base's heading when docked (x_P = its x axis, it lies on its shell).
    assert dx * math.cos(yaw_base) + dy * math.sin(yaw_base) > 0.99 * rolled
    reported = m.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance
    # Commanded vs measured rate in the cruise (ramps and braking excluded).
    accel = RollLimits().accel_rad_s2
    cruise = [w for t, w in m.imu_top if t_start + rate / accel + 0.5 < t < t_end - 2.0]
    assert len(cruise) > 1000
    mean = sum(cruise) / len(cruise)
    rms = math.sqrt(sum((w - rate) ** 2 for w in cruise) / len(cruise))
    p95 = sorted(abs(w - rate) for w in cruise)[int(0.95 * len(cruise))]
    assert abs(mean - rate) < 0.02, (mean, rms, p95)
    assert p95 < 0.05, (mean, rms, p95)
    # Distance: truth vs omega l t, t from the first to the last IMU sample turning faster than
    # 0.05 rad/s less omega/a (the two ramps' lost time at full rate), and vs the 10 m asked.
    moving = [t for t, w in m.imu_top if abs(w) > 0.05]
    omega_l_t = rate * L_M * (moving[-1] - moving[0] - rate / accel)
    print(
        f"roll: mean {mean:.4f} rad/s rms {rms:.4f} p95 {p95:.4f} (cmd {rate}), truth {rolled:.3f} m, "
        f"omega l t {omega_l_t:.3f} m, companion {reported:.3f} m, {t_end - t_start:.1f} s"
    )
    assert rolled == pytest.approx(10.0, rel=0.05), (rolled, reported)
    assert rolled == pytest.approx(omega_l_t, rel=0.05), (rolled, omega_l_t)
    assert reported == pytest.approx(10.0, rel=0.01)
    assert rolled == pytest.approx(reported, rel=0.02)  # the companion's bias-corrected omega l dt
    # Undock and hand both back.
    m.command(COMPANION, COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.SINGLE_FLIGHT)
    m.wait(lambda: m.config() == PairConfig.UNDOCKING, 5, "UNDOCKING")
    m.wait(lambda: m.config() == PairConfig.SINGLE_FLIGHT, 60, "SINGLE_FLIGHT after undocking")
    assert any("undocking done" in t for s, t in m.texts if s == COMPANION), m.texts[-10:]
    assert m.alt_m(1) > 1.0
    # The top was handed from direct motor commands to its flight controller by a mode change,
    # not by disarming it (it stayed armed throughout).
    assert m.top_disarmed_undocking == 0
    # Both fly, then land.
    m.takeoff(2)
    m.wait(lambda: m.alt_m(2) > 2.0, 30, "base airborne again")
    m.command(1, 1, d.MAV_CMD_NAV_LAND)
    m.command(2, 1, d.MAV_CMD_NAV_LAND)
    m.wait(lambda: not m.armed(1) and not m.armed(2), 60, "both landed and disarmed")
    assert m.alt_m(1) < 0.3
    assert m.alt_m(2) < 0.3


def test_killing_the_companion_lets_the_vehicle_timeout_stop_the_motors(tmp_path: Path) -> None:
    """Rolling, the companion is SIGKILLed: each vehicle's SIM_MOTOR_TO stops its rotors."""
    watch = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    watch.bind(("127.0.0.1", 0))
    watch.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    m = Mission(tmp_path, sitl_gcs_port=int(watch.getsockname()[1]))
    try:
        m.wait(lambda: (1, "HEARTBEAT") in m.last and m.config() is not None, 30, "vehicles")
        m.takeoff(1)  # the base (2) is on the ground from the start
        m.wait(lambda: m.alt_m(1) > 2.0, 30, "top airborne")
        _dock(m)
        assert m.command_acked(loader.CMD_ROLL_DISTANCE, 50.0, 1.5) == d.MAV_RESULT_ACCEPTED, m.texts[-5:]
        m.wait(lambda: m.config() == PairConfig.ROLLING, 5, "ROLLING")
        m.pump(2.0)
        m.companion.signal_group(signal.SIGKILL)
        assert m.companion.wait_exit(5) is not None
        # Watch the SITL's own GCS link: both report the timeout, rotors spin down, pair stops.
        dec = loader.new_codec(0, 0)
        timeouts: set[int] = set()
        rotors: dict[int, list[float]] = {}
        end = time.monotonic() + 30.0
        watch.settimeout(0.2)
        while time.monotonic() < end and not (timeouts == {1, 2} and all(
                max(v) < 1.0 for v in rotors.values()) and len(rotors) == 2):  # fmt: skip
            try:
                data = watch.recv(65535)
            except TimeoutError:
                continue
            for msg in dec.parse_buffer(data) or []:  # a tick's telemetry shares one datagram
                if msg.get_type() == "STATUSTEXT" and "Motor command timeout" in msg.text:
                    timeouts.add(msg.get_srcSystem())
                elif msg.get_type() == "ACTUATOR_OUTPUT_STATUS" and msg.get_srcSystem() in timeouts:
                    rotors[msg.get_srcSystem()] = list(msg.actuator[:4])
        assert timeouts == {1, 2}
        assert len(rotors) == 2
        assert all(max(v) < 1.0 for v in rotors.values()), rotors
    finally:
        m.close()
        watch.close()
