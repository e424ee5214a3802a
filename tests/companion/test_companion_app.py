"""The companion process logic through real UDP sockets, with scripted vehicles and GCS peers.

The peers are plain sockets that speak MAVLink: two "Cobots" that report being docked and stream
HIGHRES_IMU from a one-degree-of-freedom wheel integrated here from the motor commands they
receive (torque through the SITL's rotor geometry), and a "GCS" that commands the roll. The
companion runs in-process (its ``poll`` is called by the test), on vehicle time.
"""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Iterator
from typing import Any

import pytest

from companion.airframe import geometry
from companion.airframe.loader import load_airframe
from companion.bridge.framing import FrameSplitter
from companion.bridge.links import UdpLink, open_link
from companion.control.safety import WatchdogLimits
from companion.mainloop import Companion, VehicleClock, WallClock
from companion.pair.state import PairConfig
from companion.settings import CompanionSettings
from mavlink_dialect import loader, pair_frames
from mavlink_dialect.generated import shapeshifter as d

CFG = load_airframe("titan")
KT = CFG.cobot.k_t(CFG.world)


class Peer:
    """A MAVLink speaker on a UDP socket (a scripted vehicle or GCS)."""

    def __init__(self, sysid: int, compid: int, dest: tuple[str, int] | None) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.mav = loader.new_codec(sysid, compid)
        self.dec = loader.new_codec(0, 0)
        self.dest = dest
        self.split = FrameSplitter()
        self.inbox: list[Any] = []

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    def send(self, name: str, *args: Any) -> None:
        assert self.dest is not None
        msg = getattr(self.mav, f"{name}_encode")(*args)
        self.sock.sendto(bytes(msg.pack(self.mav)), self.dest)

    def drain(self) -> list[Any]:
        got = []
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except BlockingIOError:
                break
            if self.dest is None:
                self.dest = addr
            for f in self.split.split(data):
                got.append(self.dec.decode(bytearray(f.raw)))
        self.inbox += got
        return got

    def of_type(self, t: str) -> list[Any]:
        return [m for m in self.inbox if m.get_type() == t]


def texts(msgs: list[Any]) -> list[str]:
    """STATUSTEXT texts, chunks (id != 0) reassembled as a GCS does."""
    out: list[str] = []
    parts: dict[int, list[str]] = {}
    for m in msgs:
        if m.get_type() != "STATUSTEXT":
            continue
        if m.id == 0:
            out.append(m.text)
            continue
        parts.setdefault(m.id, []).append(m.text)
        if len(m.text) < 50:
            out.append("".join(parts.pop(m.id)))
    return out


class Rig:
    def __init__(self, clock: VehicleClock | WallClock, settings: CompanionSettings | None = None) -> None:
        self.gcs = Peer(255, 190, None)
        links = [open_link("udpin:127.0.0.1:0", f"cobot{i}") for i in range(2)]
        gcs_link = open_link(f"udpout:127.0.0.1:{self.gcs.port}", "gcs")
        assert all(isinstance(x, UdpLink) for x in links)
        self.links: list[UdpLink] = links  # type: ignore[assignment]
        self.companion = Companion(links, gcs_link, CFG, settings or CompanionSettings(), clock)
        self.v = [Peer(i + 1, 1, self.links[i].local_address) for i in range(2)]
        self.t_us = 1_000_000
        self.omega_y = 0.0  # pair rate about y_P (the wheel)
        self.gcs_link = gcs_link
        assert isinstance(gcs_link, UdpLink)
        self.gcs.dest = ("127.0.0.1", gcs_link.local_address[1])

    def pump(self, n: int = 3) -> None:
        for _ in range(n):
            self.companion.poll(0.0)

    def status(self, index: int, docked: bool = True, armed: bool = True, send_imu: bool = True) -> None:
        v = self.v[index]
        base_mode = d.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | (d.MAV_MODE_FLAG_SAFETY_ARMED if armed else 0)
        v.send("heartbeat", d.MAV_TYPE_QUADROTOR, d.MAV_AUTOPILOT_PX4, base_mode, 6 << 16, d.MAV_STATE_ACTIVE)
        v.send("sys_status", 0, 0, 0, 0, 11000, 0, 80, 0, 0, 0, 0, 0, 0)
        v.send("extended_sys_state", 0, d.MAV_LANDED_STATE_ON_GROUND)
        v.send("local_position_ned", 0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        partner = 2 - index
        v.send(
            "shapeshifter_dock_status",
            self.t_us,
            [1, 1],
            [1, 1],
            [90.0, 90.0],
            partner,
            1 if docked else 0,
            1 if index == 1 else 0,
        )

    def imu(self, index: int) -> None:
        """HIGHRES_IMU of Cobot ``index`` (top: FRD = P turned about x: y_top = -y_P)."""
        gyro_y = -self.omega_y if index == 0 else self.omega_y
        self.v[index].send(
            "highres_imu", self.t_us, 0.0, 0.0, -1.352, 0.0, gyro_y, 0.0, 0, 0, 0, 0, 0, 0, 0, 0
        )

    def motor_torque_y(self) -> float | None:
        """tau_y of the latest motor commands both Cobots received, through the SITL geometry."""
        last = []
        for v in self.v:
            cmds = v.of_type("SHAPESHIFTER_MOTOR_COMMAND")
            if not cmds:
                return None
            last.append(cmds[-1].rotor_speed)
        rotors = geometry.pair_rotors_P(CFG.cobot, CFG.pair.height_rotor_to_rotor_m)
        tau_y = 0.0
        for k in range(4):
            for rotor, n in (
                (rotors[k], last[0][pair_frames.PAIR_TO_TOP_PX4[k]]),
                (rotors[k + 4], last[1][pair_frames.PAIR_TO_BASE_PX4[k]]),
            ):
                fz = rotor.thrust_axis[2] * KT * n * n
                tau_y += -rotor.position_m[0] * fz
        return tau_y

    def close(self) -> None:
        self.companion.close()
        for p in (*self.v, self.gcs):
            p.sock.close()


@pytest.fixture
def rig() -> Iterator[Rig]:
    r = Rig(VehicleClock())
    yield r
    r.close()


def _docked_rig(rig: Rig) -> None:
    for _ in range(3):
        for i in range(2):
            rig.status(i)
            rig.imu(i)
        rig.t_us += 4000
        rig.pump()
    assert state(rig) == PairConfig.DOCKED


def state(rig: Rig) -> PairConfig:
    """The companion's configuration (a call, so that mypy does not narrow it across steps)."""
    return rig.companion.pair.config


def _gcs_command(rig: Rig, command: int, *params: float) -> None:
    p = [*params, 0, 0, 0, 0, 0, 0, 0][:7]
    rig.gcs.send("command_long", 191, 191, command, 0, *p)


def test_heartbeat_configuration_and_forwarding(rig: Rig) -> None:
    rig.status(0, docked=False)
    rig.status(1, docked=False)
    rig.t_us += 4000
    rig.imu(0)
    rig.pump()
    got = rig.gcs.drain()
    types = [m.get_type() for m in got]
    assert "HEARTBEAT" in types
    assert "SHAPESHIFTER_CONFIGURATION" in types
    hb = next(m for m in got if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 191)
    assert hb.type == d.MAV_TYPE_ONBOARD_CONTROLLER
    # Every vehicle message reached the GCS.
    from_vehicles = [m for m in got if m.get_srcSystem() in (1, 2)]
    assert len(from_vehicles) == 11
    cfg = rig.gcs.of_type("SHAPESHIFTER_CONFIGURATION")[-1]
    assert cfg.configuration == PairConfig.SINGLE_FLIGHT
    assert cfg.link_ok == 0b11
    assert (cfg.base_sysid, cfg.top_sysid, cfg.imu_sysid) == (2, 1, 1)


def test_timesync_is_answered_after_the_motor_commands_of_that_tick(rig: Rig) -> None:
    _docked_rig(rig)
    for v in rig.v:
        v.drain()
        v.inbox.clear()
    rig.t_us += 4000
    rig.imu(0)
    rig.v[0].send("timesync", 0, rig.t_us * 1000)
    rig.pump(1)
    got0 = rig.v[0].drain()
    kinds = [m.get_type() for m in got0 if m.get_type() in ("SHAPESHIFTER_MOTOR_COMMAND", "TIMESYNC")]
    # The motor command for this IMU tick comes before the answer (and our own TIMESYNC probes
    # have tc1 == 0, answers have tc1 != 0).
    answers = [m for m in got0 if m.get_type() == "TIMESYNC" and m.tc1 != 0]
    assert len(answers) == 1
    assert answers[0].ts1 == rig.t_us * 1000
    assert kinds.index("SHAPESHIFTER_MOTOR_COMMAND") < kinds.index("TIMESYNC")
    mc = rig.v[0].of_type("SHAPESHIFTER_MOTOR_COMMAND")[-1]
    assert mc.time_usec == rig.t_us
    assert rig.v[1].drain()  # the base got its command in the same pass
    # The vehicle's TIMESYNC request is not forwarded to the GCS.
    assert not [m for m in rig.gcs.drain() if m.get_type() == "TIMESYNC"]


def test_roll_distance_closed_loop_and_refusals(rig: Rig) -> None:
    _docked_rig(rig)
    # NaN distance refused with a reason.
    _gcs_command(rig, loader.CMD_ROLL_DISTANCE, math.nan, 1.0)
    rig.pump()
    acks = rig.gcs.drain()
    ack = [m for m in acks if m.get_type() == "COMMAND_ACK"][-1]
    assert ack.result == d.MAV_RESULT_DENIED
    assert any("must be finite" in t for t in texts(acks))
    # Roll 1 m at 2 rad/s: closed loop through the sockets on a wheel J w' = tau - b w.
    j = CFG.pair_inertia_kg_m2()[1] + CFG.pair_mass_kg() * CFG.pair.cylinder_radius_m**2
    _gcs_command(rig, loader.CMD_ROLL_DISTANCE, 1.0, 2.0)
    rig.pump()
    ack = [m for m in rig.gcs.drain() if m.get_type() == "COMMAND_ACK"][-1]
    assert ack.result == d.MAV_RESULT_ACCEPTED
    assert state(rig) == PairConfig.ROLLING
    travelled = 0.0
    rates = []
    said: list[str] = []
    for step in range(1500):
        rig.t_us += 4000
        if step % 25 == 0:
            rig.status(0)
            rig.status(1)
        rig.imu(0)
        rig.imu(1)
        rig.pump(1)
        for v in rig.v:
            v.drain()
        said += texts(rig.gcs.drain())
        tau = rig.motor_torque_y() or 0.0
        rig.omega_y += 0.004 * (tau - 0.01 * rig.omega_y) / j
        travelled += rig.omega_y * CFG.pair.cylinder_radius_m * 0.004
        rates.append(rig.omega_y)
        if state(rig) == PairConfig.DOCKED:
            break
    assert state(rig) == PairConfig.DOCKED
    assert travelled == pytest.approx(1.0, rel=0.01)
    assert rig.companion.pair.roll.distance_m == pytest.approx(travelled, rel=0.01)
    cruise = rates[len(rates) // 3 : len(rates) // 2]
    assert cruise
    assert all(abs(w - 2.0) < 0.02 for w in cruise)
    assert any("ROLLING -> DOCKED: roll done: 1.00 m goal" in t and "rolled 1.0" in t for t in said)
    # DOCKED with both armed holds omega = 0: a push (a slope) meets an opposing torque.
    rig.omega_y = 0.3
    for _ in range(3):
        rig.t_us += 4000
        rig.imu(0)
        rig.pump(1)
        for v in rig.v:
            v.drain()
    tau_hold = rig.motor_torque_y()
    assert tau_hold is not None
    assert tau_hold < -0.1


def test_quiet_link_while_rolling_brakes_then_commands_zero_torque_to_both(rig: Rig) -> None:
    _docked_rig(rig)
    rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
    rig.pump()
    assert state(rig) == PairConfig.ROLLING
    # Cobot 2 falls silent; Cobot 1's IMU keeps the (vehicle) clock going. The pair (not turning
    # here) is braked on Cobot 1's IMU, at rest at once, then gets zero torque.
    for _ in range(200):  # 0.8 s
        rig.t_us += 4000
        rig.imu(0)
        rig.pump(1)
    assert state(rig) == PairConfig.DOCKED
    assert rig.companion.pair.safety_stop
    for v in rig.v:
        v.drain()
        last = v.of_type("SHAPESHIFTER_MOTOR_COMMAND")[-1]
        assert last.flags & d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE
        assert list(last.rotor_speed) == [0.0, 0.0, 0.0, 0.0]
    got = rig.gcs.drain()
    said = texts(got)
    assert any(
        "link to Cobot 2 quiet for 0.2" in t and t.endswith("braking to rest on Cobot 1's IMU") for t in said
    )
    assert any(
        t.startswith("safety stop: the pair is at rest") and t.endswith("zero torque to both") for t in said
    )
    assert any(m.get_type() == "STATUSTEXT" and m.severity == d.MAV_SEVERITY_CRITICAL for m in got)
    assert rig.gcs.of_type("SHAPESHIFTER_CONFIGURATION")[-1].safety_stop == 1


def test_stale_imu_on_wall_time_stops_the_roll() -> None:
    """No IMU from either Cobot (both streams gone, the links busy): ``silence_s`` on the clock."""
    rig = Rig(WallClock(), CompanionSettings(watchdog=WatchdogLimits(silence_s=0.1)))
    try:
        _docked_rig(rig)
        rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
        rig.pump()
        assert state(rig) == PairConfig.ROLLING
        end = time.monotonic() + 5.0  # links stay busy (heartbeats), but no IMU
        while state(rig) == PairConfig.ROLLING and time.monotonic() < end:
            rig.status(0)
            rig.status(1)
            rig.companion.poll(0.01)
        assert state(rig) == PairConfig.DOCKED
        assert "IMU of leading Cobot 1 stale: none for 0.1" in rig.companion.pair.safety_reason
    finally:
        rig.close()


def test_a_stall_of_both_streams_is_not_a_fault() -> None:
    """The producer of both streams stalls (a loaded machine: the SITL, or the companion itself)
    and goes on where it was: no sample is missing, the roll goes on. With the default limits."""
    rig = Rig(WallClock())
    try:
        _docked_rig(rig)
        rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
        rig.pump()
        for stall_s in (0.06, 0.3, 0.6, 1.5):  # a 0.05 s limit on the clock trips on all of these
            for k in range(50):
                rig.t_us += 4000
                if k % 25 == 0:
                    rig.status(0)
                    rig.status(1)
                rig.imu(0)
                rig.imu(1)
                rig.companion.poll(0.0)
            end = time.monotonic() + stall_s
            while time.monotonic() < end:
                rig.companion.poll(0.01)
            assert state(rig) == PairConfig.ROLLING, rig.companion.pair.safety_reason
        assert rig.companion.pair.counters_dict()["safety_stops"] == 0
    finally:
        rig.close()


def test_set_configuration_refusals_reach_the_gcs(rig: Rig) -> None:
    rig.status(0, docked=False)
    rig.status(1, docked=False, armed=False)
    rig.pump()
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.ROLLING)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, 9)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 7)
    _gcs_command(rig, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED)  # top is landed: refused
    rig.pump()
    got = rig.gcs.drain()
    acks = [m.result for m in got if m.get_type() == "COMMAND_ACK"]
    assert acks == [
        d.MAV_RESULT_DENIED,
        d.MAV_RESULT_DENIED,
        d.MAV_RESULT_DENIED,
        d.MAV_RESULT_TEMPORARILY_REJECTED,
    ]
    said = texts(got)
    assert any("not docked" in t for t in said)
    assert any("unknown configuration" in t for t in said)
    assert any("no Cobot with sysid 7" in t for t in said)
    assert any("top Cobot 1 must be flying" in t for t in said)
    assert state(rig) == PairConfig.SINGLE_FLIGHT


def test_legacy_actuator_message_for_px4_1_13() -> None:
    """--motor-message legacy: SET_ACTUATOR_CONTROL_TARGET group 0, controls[0..3] = n / n_max."""
    rig = Rig(VehicleClock(), CompanionSettings(motor_message="legacy"))
    try:
        _docked_rig(rig)
        rig.gcs.send("shapeshifter_roll_setpoint", 191, 191, 0, 0.0, 1.0, 0.0)
        rig.pump()
        for _ in range(30):
            rig.t_us += 4000
            rig.imu(0)
            rig.pump(1)
        got = [m for v in rig.v for m in v.drain() if m.get_type() == "SET_ACTUATOR_CONTROL_TARGET"]
        assert got
        n_max = CFG.cobot.max_rotor_speed_rad_s(CFG.world)
        last = got[-1]
        assert last.group_mlx == 0
        assert all(0.0 <= c <= 1.0 for c in last.controls[:4])
        assert max(last.controls[:4]) > 0.0
        assert max(last.controls[:4]) * n_max < n_max
        assert not [m for v in rig.v for m in v.inbox if m.get_type() == "SHAPESHIFTER_MOTOR_COMMAND"
                    and m.time_usec > rig.t_us - 100_000]  # fmt: skip
    finally:
        rig.close()
