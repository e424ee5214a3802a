"""The vehicle face over real UDP sockets (in-process World + Vehicle + SimLoop, a pymavlink codec
as the client): commands and acks, parameters, stream rates, motor and PEM commands, signing, and
bad input that must be dropped, counted and survived."""

from __future__ import annotations

import math
import socket
import struct
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import pytest

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.signing import LinkSigning, SigningState
from mavlink_dialect.signing_key import load_key
from sitl_models.energy.range_table import range_remaining_m
from sitl_models.sim_loop import LoopOptions, SimLoop
from sitl_models.vehicle.fc.quat import Quat, Vec3
from sitl_models.vehicle.mavlink.link import UdpMavLink
from sitl_models.vehicle.params import INT32, REAL32, decode_bytewise, encode_bytewise
from sitl_models.vehicle.vehicle import Vehicle
from sitl_models.world import World

CFG = load_airframe("titan")
KEY = bytes(range(32))
ACK = mavlink.MAVLINK_MSG_ID_COMMAND_ACK


def _udp() -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
    s.bind(("127.0.0.1", 0))
    s.settimeout(0.0)
    return s


@dataclass
class Client:
    sock: socket.socket
    mav: Any
    peer: tuple[str, int]
    got: list[Any]
    link: UdpMavLink  # the vehicle's end
    sent: int = 0  # datagrams sent to the vehicle
    received: int = 0  # datagrams read from it

    def send(self, msg: Any) -> None:
        self.raw(msg.pack(self.mav))
        self.mav.seq = (self.mav.seq + 1) % 256

    def raw(self, data: bytes) -> None:
        self.sock.sendto(data, self.peer)
        self.sent += 1

    def drain(self) -> list[Any]:
        while True:
            try:
                data, _ = self.sock.recvfrom(65535)
            except BlockingIOError:
                break
            self.received += 1
            self.got.extend(m for m in (self.mav.parse_buffer(data) or []) if m.get_type() != "BAD_DATA")
        return self.got

    def settled(self) -> bool:
        """Every datagram either way has arrived (and the vehicle has read the client's)."""
        c = self.link.counters
        return c["rx_datagrams"] == self.sent and self.received == c["tx_datagrams"]

    def of(self, kind: str) -> list[Any]:
        return [m for m in self.drain() if m.get_type() == kind]


@dataclass
class Rig:
    world: World
    vehicles: list[Vehicle]
    loop: SimLoop
    api: list[Client]
    gcs: list[Client]

    def run(self, seconds: float) -> None:
        for k in range(round(seconds / self.loop.opt.tick_s)):
            self.loop.poll(0.0)
            self.loop.tick()
            if k % 10 == 9:  # read as a client would, so that loopback buffers never overflow
                for c in (*self.api, *self.gcs):
                    c.drain()
        self.loop.poll(0.0)

    def settle(self, timeout_s: float = 10.0) -> None:
        """Until every datagram sent either way has crossed loopback and been handled (no simulated
        time passes): the vehicle's links have read what the clients sent, the clients what the
        links sent. Waits on the sockets, never a fixed time."""
        clients = (*self.api, *self.gcs)
        end = time.monotonic() + timeout_s
        while True:
            self.loop.poll(0.0)
            for c in clients:
                c.drain()
            if all(c.settled() for c in clients):
                return
            assert time.monotonic() < end, "datagrams still missing after the timeout"
            self.loop.poll(0.001)  # select on the vehicle's sockets, at most 1 ms

    def ack(self, client: Client, command: int) -> Any:
        self.settle()
        acks = [m for m in client.of("COMMAND_ACK") if m.command == command]
        assert acks, f"no COMMAND_ACK for {command}"
        client.got[:] = [m for m in client.got if m.get_type() != "COMMAND_ACK"]
        return acks[-1]

    def command(self, client: Client, cmd: int, *params: float, target: int = 1) -> Any:
        p = [*params, *([0.0] * (7 - len(params)))]
        client.send(mavlink.MAVLink_command_long_message(target, 1, cmd, 0, *p))
        return self.ack(client, cmd)


def make_rig(signing_key: bytes | None = None, **world_kw: Any) -> Rig:
    world = World(CFG, cobot_count=2, seed=7, **world_kw)
    api_c = [_udp(), _udp()]
    gcs_c = [_udp(), _udp()]
    vehicles = []
    for i in range(2):
        api = UdpMavLink(_udp(), api_c[i].getsockname(), i + 1, 1, f"api{i}")
        sg = LinkSigning(signing_key, 0, SigningState(), name=f"gcs{i}") if signing_key else None
        gcs = UdpMavLink(_udp(), gcs_c[i].getsockname(), i + 1, 1, f"gcs{i}", signing=sg)
        vehicles.append(Vehicle(world, i, CFG, api, gcs, reversed_spin=i == world.base_index))
    loop = SimLoop(world, vehicles, LoopOptions(speed=0.0))

    def client(sock: socket.socket, link: UdpMavLink, key: bytes | None = None) -> Client:
        mav = mavlink.MAVLink(None, srcSystem=245, srcComponent=190)
        mav.robust_parsing = True
        if key:
            mav.signing.secret_key = key
            mav.signing.sign_outgoing = True
            mav.signing.link_id = 9
            mav.signing.timestamp = int((time.time() - 1420070400) * 1e5)
        return Client(sock, mav, ("127.0.0.1", link.local_port), [], link)

    api_clients = [client(api_c[i], vehicles[i].api) for i in range(2)]
    gcs_clients = []
    for i in range(2):
        g = vehicles[i].gcs
        assert g is not None
        gcs_clients.append(client(gcs_c[i], g, signing_key))
    return Rig(world, vehicles, loop, api_clients, gcs_clients)


@pytest.fixture
def rig() -> Iterator[Rig]:
    r = make_rig()
    yield r
    for v in r.vehicles:
        for lk in v.links:
            lk.close()
    for c in (*r.api, *r.gcs):
        c.sock.close()


# ---- telemetry ----------------------------------------------------------------------------------
def test_heartbeat_and_default_streams_on_both_links(rig: Rig) -> None:
    rig.run(1.0)
    rig.settle()
    for i in range(2):
        api = rig.api[i].drain()
        gcs = rig.gcs[i].drain()
        hb = [m for m in api if m.get_type() == "HEARTBEAT"]
        assert hb
        assert hb[0].get_srcSystem() == i + 1
        assert hb[0].get_srcComponent() == 1
        assert hb[0].autopilot == mavlink.MAV_AUTOPILOT_PX4
        assert hb[0].type == mavlink.MAV_TYPE_QUADROTOR
        assert hb[0].base_mode & mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        assert hb[0].custom_mode == (4 << 16) | (3 << 24)  # AUTO.LOITER (Hold) at boot
        imu = [m for m in api if m.get_type() == "HIGHRES_IMU"]
        assert 49 <= len(imu) <= 51  # 50 Hz of vehicle time (PX4's onboard default)
        assert imu[-1].zacc == pytest.approx(-CFG.world.gravity_m_s2, abs=0.2)  # resting: specific force
        kinds = {m.get_type() for m in api}
        for k in ("ATTITUDE", "ATTITUDE_QUATERNION", "LOCAL_POSITION_NED", "GLOBAL_POSITION_INT",
                  "SYS_STATUS", "BATTERY_STATUS", "EXTENDED_SYS_STATE", "HOME_POSITION",
                  "SHAPESHIFTER_DOCK_STATUS", "SHAPESHIFTER_ENERGY_STATUS"):  # fmt: skip
            assert k in kinds, k
        assert "HIGHRES_IMU" not in {m.get_type() for m in gcs}
        assert any(m.get_type() == "HEARTBEAT" for m in gcs)
        gp = [m for m in api if m.get_type() == "GLOBAL_POSITION_INT"][-1]
        assert gp.lat == pytest.approx(CFG.world.origin_lat_deg * 1e7, abs=2000)
        energy = [m for m in api if m.get_type() == "SHAPESHIFTER_ENERGY_STATUS"][-1]
        assert energy.range_roll > energy.range_fly > 1000.0  # firm flat ground: rolling goes further
        own = energy.energy_remaining * 100.0
        assert energy.range_fly == pytest.approx(range_remaining_m(CFG, own, "fly"), rel=1e-5)
        assert energy.range_roll == pytest.approx(range_remaining_m(CFG, 2 * own, "roll"), rel=1e-5)
        assert energy.energy_remaining > 0


def test_set_message_interval_and_request_message(rig: Rig) -> None:
    c = rig.api[0]
    imu_id = mavlink.MAVLINK_MSG_ID_HIGHRES_IMU
    ack = rig.command(c, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, imu_id, 100_000)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    rig.run(2.0)
    rig.settle()
    n = len(c.of("HIGHRES_IMU"))
    assert 19 <= n <= 21  # 10 Hz for 2 s
    assert (
        rig.command(c, mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 4242, 1000).result == mavlink.MAV_RESULT_DENIED
    )
    ack = rig.command(c, mavlink.MAV_CMD_GET_MESSAGE_INTERVAL, imu_id)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    ack = rig.command(c, mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    rig.settle()
    c.got.clear()
    c.send(
        mavlink.MAVLink_command_long_message(1, 1, mavlink.MAV_CMD_REQUEST_MESSAGE, 0, 148, 0, 0, 0, 0, 0, 0)
    )
    rig.settle()
    av = c.of("AUTOPILOT_VERSION")
    assert av
    assert av[0].capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
    assert av[0].flight_sw_version >> 24 == 1
    assert rig.command(c, mavlink.MAV_CMD_REQUEST_MESSAGE, 397).result == mavlink.MAV_RESULT_DENIED


# ---- commands -----------------------------------------------------------------------------------
def test_every_command_gets_px4s_result(rig: Rig) -> None:
    c = rig.api[0]
    r = mavlink
    assert rig.command(c, 31999).result == r.MAV_RESULT_UNSUPPORTED
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, math.nan).result == r.MAV_RESULT_DENIED
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, 3).result == r.MAV_RESULT_DENIED
    assert rig.command(c, r.MAV_CMD_NAV_TAKEOFF).result == r.MAV_RESULT_TEMPORARILY_REJECTED  # disarmed
    base = r.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
    assert (
        rig.command(c, r.MAV_CMD_DO_SET_MODE, base, 3).result == r.MAV_RESULT_TEMPORARILY_REJECTED
    )  # POSCTL
    assert rig.command(c, r.MAV_CMD_DO_SET_MODE, base, 42).result == r.MAV_RESULT_DENIED
    assert (
        rig.command(c, r.MAV_CMD_DO_SET_MODE, base, 6).result == r.MAV_RESULT_TEMPORARILY_REJECTED
    )  # no stream
    assert rig.command(c, r.MAV_CMD_SHAPESHIFTER_SET_CONFIGURATION, 2).result == r.MAV_RESULT_UNSUPPORTED
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == r.MAV_RESULT_ACCEPTED
    assert rig.command(c, r.MAV_CMD_NAV_TAKEOFF, *([math.nan] * 7)).result == r.MAV_RESULT_ACCEPTED
    rig.run(3.0)
    rig.settle()
    hb = c.of("HEARTBEAT")[-1]
    assert hb.base_mode & r.MAV_MODE_FLAG_SAFETY_ARMED
    rig.run(0.5)
    rig.settle()
    landed = {m.landed_state for m in c.of("EXTENDED_SYS_STATE")}
    assert landed & {r.MAV_LANDED_STATE_TAKEOFF, r.MAV_LANDED_STATE_IN_AIR}
    assert rig.world.cobot_state(0).p_ned_m[2] < -1.0  # climbing
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, 0).result == r.MAV_RESULT_TEMPORARILY_REJECTED
    texts = [m.text for m in rig.api[0].of("STATUSTEXT")] + [m.text for m in rig.gcs[0].of("STATUSTEXT")]
    assert any("not landed" in t for t in texts)
    assert rig.command(c, r.MAV_CMD_NAV_LAND).result == r.MAV_RESULT_ACCEPTED
    # the same command over COMMAND_INT, and a SET_MODE message (answered as DO_SET_MODE)
    c.send(
        r.MAVLink_command_int_message(1, 1, 0, r.MAV_CMD_NAV_RETURN_TO_LAUNCH, 0, 0, 0, 0, 0, 0, 0, 0, 0.0)
    )
    assert rig.ack(c, r.MAV_CMD_NAV_RETURN_TO_LAUNCH).result == r.MAV_RESULT_ACCEPTED
    c.send(r.MAVLink_set_mode_message(1, base, (4 << 16) | (3 << 24)))
    assert rig.ack(c, r.MAV_CMD_DO_SET_MODE).result == r.MAV_RESULT_ACCEPTED
    assert rig.vehicles[0].commander.mode.name == "HOLD"


def test_commands_for_another_system_are_dropped_and_counted(rig: Rig) -> None:
    c = rig.api[0]
    c.send(
        mavlink.MAVLink_command_long_message(
            7, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        )
    )
    c.send(
        mavlink.MAVLink_command_long_message(
            1, 99, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
        )
    )
    rig.settle()
    assert not list(c.of("COMMAND_ACK"))
    v = rig.vehicles[0]
    assert v.counters["wrong_target_system"] == 1
    assert v.counters["wrong_target_component"] == 1
    assert not v.commander.armed
    # broadcast (target 0) is for everyone
    assert (
        rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=0).result
        == mavlink.MAV_RESULT_ACCEPTED
    )


def test_parameter_protocol(rig: Rig) -> None:
    c = rig.api[1]
    c.send(mavlink.MAVLink_param_request_list_message(2, 1))
    rig.settle()
    values = c.of("PARAM_VALUE")
    store = rig.vehicles[1].params
    assert len(values) == len(store)
    assert {v.param_count for v in values} == {len(store)}
    by_name = {v.param_id: v for v in values}
    assert decode_bytewise(by_name["MAV_SYS_ID"].param_value, INT32) == 2
    c.got.clear()
    c.send(mavlink.MAVLink_param_set_message(2, 1, b"MIS_TAKEOFF_ALT", 4.5, REAL32))
    rig.settle()
    pv = c.of("PARAM_VALUE")[-1]
    assert pv.param_id == "MIS_TAKEOFF_ALT"
    assert pv.param_value == 4.5
    assert store.get("MIS_TAKEOFF_ALT") == 4.5
    c.got.clear()
    c.send(mavlink.MAVLink_param_set_message(2, 1, b"MIS_TAKEOFF_ALT", math.nan, REAL32))
    c.send(mavlink.MAVLink_param_set_message(2, 1, b"COM_OBL_RC_ACT", encode_bytewise(4, INT32), INT32))
    c.send(mavlink.MAVLink_param_set_message(2, 1, b"COM_OBL_RC_ACT", 4.0, REAL32))  # wrong type
    c.send(mavlink.MAVLink_param_request_read_message(2, 1, b"NO_SUCH_PARAM", -1))
    rig.settle()
    assert store.get("MIS_TAKEOFF_ALT") == 4.5
    assert store.get_int("COM_OBL_RC_ACT") == 4
    errors = c.of("PARAM_ERROR")
    assert len(errors) == 3
    assert rig.vehicles[1].counters["param_refused"] == 2
    assert rig.vehicles[1].counters["param_unknown"] == 1


# ---- bad input ----------------------------------------------------------------------------------
def test_malformed_input_is_dropped_counted_and_survived(rig: Rig) -> None:
    c = rig.api[0]
    good = mavlink.MAVLink_command_long_message(
        1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 1, 0, 0, 0, 0, 0, 0
    )
    frame = bytearray(good.pack(c.mav))
    bad_crc = bytearray(frame)
    bad_crc[12] ^= 0xFF
    c.raw(bytes(bad_crc))
    c.raw(bytes(frame[: len(frame) // 2]))  # truncated
    c.raw(b"\x00\x01\x02garbage" * 10)
    # a well-formed MAVLink 2 frame with an unknown message id (60001)
    hdr = struct.pack("<BBBBBBBHB", 0xFD, 3, 0, 0, 0, 245, 190, 60001 & 0xFFFF, 60001 >> 16)
    c.raw(hdr + b"abc" + b"\x00\x00")
    c.raw(b"")
    c.raw(bytes(range(256)) * 4)
    # NaN / out-of-range setpoints and motor commands
    c.send(
        mavlink.MAVLink_set_position_target_local_ned_message(0, 1, 1, 1, 0b110111000111, *([math.nan] * 11))
    )
    c.send(mavlink.MAVLink_set_attitude_target_message(0, 1, 1, 0, [1, 0, 0, 0], 0, 0, 0, 7.0))
    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, 0, [math.nan, 1, 1, 1], 0))
    rig.settle()
    lk = rig.vehicles[0].api.counters
    assert lk["bad_crc"] >= 1
    assert lk["truncated"] >= 1
    assert lk["unknown_id"] == 1
    assert lk["bad_prefix"] >= 1
    v = rig.vehicles[0].counters
    assert v["setpoint_refused"] == 2
    assert v["motor_command_refused"] == 1
    assert v["handler_error"] == 0
    # still alive and correct: the good frame arms
    c.got.clear()
    assert rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == mavlink.MAV_RESULT_ACCEPTED
    rig.run(0.1)
    sys_status = [m for m in rig.api[0].drain() if m.get_type() == "SYS_STATUS"]
    assert sys_status
    assert sys_status[-1].errors_comm >= 3


# ---- direct motor control, PEM, dock pose -------------------------------------------------------
def test_motor_command_needs_armed_offboard_and_times_out(rig: Rig) -> None:
    c = rig.api[0]
    v = rig.vehicles[0]
    speeds = [120.0, 130.0, 140.0, 150.0]
    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, 0, speeds, 0))
    rig.settle()
    assert v.counters["motor_command_refused"] == 1
    assert not v.motors.active
    assert any("disarmed" in m.text for m in c.of("STATUSTEXT"))
    assert rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, 1, speeds, 0))
    rig.settle()
    assert v.counters["motor_command_refused"] == 2  # armed, but not offboard and not docked
    ack = rig.command(c, mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 6)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED  # the motor commands count as the offboard signal
    for seq in range(2, 12):
        c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, seq, speeds, 0))
        rig.settle()
        rig.run(0.02)
    assert v.motors.active
    assert v.motors.accepted == 10
    assert v.motors.lost == 0
    n = rig.world.cobot_state(0).rotor_speed_rad_s
    assert n == pytest.approx(tuple(speeds), rel=0.02)  # straight to the rotors (after the motor lag)
    rig.run(v.params.get("SIM_MOTOR_TO") + 0.02)
    assert v.motors.stopped
    assert v.motors.timeouts == 1
    rig.run(0.2)
    assert max(rig.world.cobot_state(0).rotor_speed_rad_s) < 1.0
    assert any("timeout" in m.text for m in c.of("STATUSTEXT"))
    # legacy SET_ACTUATOR_CONTROL_TARGET (PX4 <= 1.13) takes over again
    for _ in range(10):
        c.send(
            mavlink.MAVLink_set_actuator_control_target_message(0, 0, 1, 1, [0.2, 0.2, 0.2, 0.2, 0, 0, 0, 0])
        )
        rig.settle()
        rig.run(0.02)
    n_max = CFG.cobot.max_rotor_speed_rad_s(CFG.world)
    assert rig.world.cobot_state(0).rotor_speed_rad_s[0] == pytest.approx(0.2 * n_max, rel=0.02)


def _take_rotors_directly(rig: Rig, speeds: list[float]) -> None:
    """Arm Cobot 1, stream motor commands, switch to Offboard: the commands own the rotors."""
    c, v = rig.api[0], rig.vehicles[0]
    assert rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1).result == 0
    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, 0, speeds, 0))
    rig.settle()
    ack = rig.command(c, mavlink.MAV_CMD_DO_SET_MODE, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 6)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    for seq in range(1, 11):
        c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, seq, speeds, 0))
        rig.settle()
        rig.run(0.02)
    assert v.motors.active
    assert rig.world.cobot_state(0).rotor_speed_rad_s == pytest.approx(tuple(speeds), rel=0.02)


CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
NAN = math.nan
_MODE_REQUESTS = {
    "do_set_mode_hold": (mavlink.MAV_CMD_DO_SET_MODE, (CUSTOM, 4, 3)),
    "do_set_mode_offboard_again": (mavlink.MAV_CMD_DO_SET_MODE, (CUSTOM, 6, 0)),
    "set_mode_message_hold": (None, ()),
    "nav_land": (mavlink.MAV_CMD_NAV_LAND, (NAN,) * 7),
    "nav_return_to_launch": (mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH, ()),
    "nav_takeoff": (mavlink.MAV_CMD_NAV_TAKEOFF, (NAN,) * 7),
}


@pytest.mark.parametrize("how", list(_MODE_REQUESTS))
def test_a_commanded_mode_change_hands_the_rotors_back(rig: Rig, how: str) -> None:
    """PX4: a mode change commanded over MAVLink (DO_SET_MODE, SET_MODE, takeoff, land, return)
    hands the rotors back to the flight controller; direct motor control ends at once."""
    c, v = rig.api[0], rig.vehicles[0]
    speeds = [300.0, 310.0, 320.0, 330.0]
    _take_rotors_directly(rig, speeds)
    cmd, params = _MODE_REQUESTS[how]
    if cmd is None:
        c.send(mavlink.MAVLink_set_mode_message(1, CUSTOM, (4 << 16) | (3 << 24)))
        ack = rig.ack(c, mavlink.MAV_CMD_DO_SET_MODE)
    else:
        ack = rig.command(c, cmd, *params)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    assert not v.motors.active  # released by the command itself, before the next tick
    assert v.counters["motors_released"] == 1
    rig.run(0.3)  # no more motor commands: the flight controller flies (no motor timeout either)
    assert v.motors.timeouts == 0
    assert v.commander.armed
    n = rig.world.cobot_state(0).rotor_speed_rad_s
    if how == "nav_takeoff":
        rig.run(4.0)
        assert not rig.world.cobot_state(0).on_ground  # the flight controller took off
        assert rig.world.cobot_state(0).p_ned_m[2] < -0.3
    else:  # on the ground in Hold / Land / Return / Offboard without a climb: idle
        assert n == pytest.approx((v.gains.idle_speed_rad_s,) * 4, rel=0.02)


def test_direct_control_survives_setpoints_and_resumes_after_a_release(rig: Rig) -> None:
    """Offboard position setpoints do not take the rotors back; a motor command after the
    release takes them again (Offboard allows it)."""
    c, v = rig.api[0], rig.vehicles[0]
    speeds = [300.0, 310.0, 320.0, 330.0]
    _take_rotors_directly(rig, speeds)
    c.send(
        mavlink.MAVLink_set_position_target_local_ned_message(
            0, 1, 1, mavlink.MAV_FRAME_LOCAL_NED, 0b110111111000, 0, 0, -2, 0, 0, 0, 0, 0, 0, 0, 0
        )
    )
    rig.settle()
    assert v.motors.active
    ack = rig.command(c, mavlink.MAV_CMD_DO_SET_MODE, CUSTOM, 6)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    assert not v.motors.active
    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(1, 1, 0, 9, speeds, 0))
    rig.settle()
    assert v.motors.active


def _angle_between(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    dot = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, dot))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@pytest.mark.parametrize("direct", [True, False], ids=["motor-commands", "autopilot"])
def test_docked_rolling_attitude_reports_each_cobots_own_attitude_and_rates(direct: bool) -> None:
    """While the docked pair rolls, ATTITUDE and ATTITUDE_QUATERNION of each Cobot carry its own
    attitude and body rates (its FRD on the rigid pair: the top is turned 180 deg about x_P), also
    while direct motor commands own its rotors (the flight controller does not run then)."""
    from sitl_models.vehicle.fc.quat import to_euler

    rig = make_rig(start_docked=True, initial_pair_roll_rate_rad_s=0.6)
    try:
        for i, c in enumerate(rig.api):
            assert rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=i + 1).result == 0
        truth: dict[tuple[int, int], tuple[Quat, Vec3]] = {}
        seq = 0
        for k in range(round(1.5 / rig.loop.opt.tick_s)):
            if direct and k % 10 == 0:  # keep the motor commands fresh (SIM_MOTOR_TO 0.1 s)
                for i, c in enumerate(rig.api):
                    c.send(mavlink.MAVLink_shapeshifter_motor_command_message(i + 1, 1, 0, seq, [0.0] * 4, 0))
                seq += 1
            rig.loop.poll(0.0)
            rig.loop.tick()
            for i in range(2):
                st = rig.world.cobot_state(i)
                truth[(i, int(rig.world.t_s * 1000.0))] = (st.q_ned_frd, st.omega_B_rad_s)
            if k % 10 == 9:
                for c in rig.api:
                    c.drain()
        for i, c in enumerate(rig.api):
            v = rig.vehicles[i]
            assert v.motors.active is direct
            assert v.motors.timeouts == 0
            atts = [m for m in c.of("ATTITUDE") if m.time_boot_ms > 500]  # the gyro filter has settled
            quats = [m for m in c.of("ATTITUDE_QUATERNION") if m.time_boot_ms > 500]
            assert len(atts) > 50
            assert len(quats) > 30
            top_sign = -1.0 if i == rig.world.top_index else 1.0
            for m in atts:
                q, w = truth[(i, m.time_boot_ms)]
                rates = (m.rollspeed, m.pitchspeed, m.yawspeed)
                assert rates == pytest.approx(w, abs=0.02), (i, m.time_boot_ms)
                assert top_sign * m.pitchspeed > 0.4  # rolling about y_P: the top's y_B is -y_P
                r, pch, y = to_euler(q)
                assert abs(_wrap(m.roll - r)) < 0.02
                assert abs(_wrap(m.pitch - pch)) < 0.02
                assert abs(_wrap(m.yaw - y)) < 0.02 or abs(abs(pch) - math.pi / 2) < 0.1
            for m in quats:
                q, w = truth[(i, m.time_boot_ms)]
                assert _angle_between((m.q1, m.q2, m.q3, m.q4), q) < 0.01
                assert (m.rollspeed, m.pitchspeed, m.yawspeed) == pytest.approx(w, abs=0.02)
    finally:
        for v in rig.vehicles:
            for lk in v.links:
                lk.close()
        for c in (*rig.api, *rig.gcs):
            c.sock.close()


def test_pem_and_dock_prepare_commands(rig: Rig) -> None:
    c = rig.api[1]  # the base Cobot
    r = mavlink
    assert (
        rig.command(c, r.MAV_CMD_SHAPESHIFTER_PEM, 1, 2, target=2).result == r.MAV_RESULT_DENIED
    )  # one side
    assert rig.command(c, r.MAV_CMD_SHAPESHIFTER_PEM, 5, target=2).result == r.MAV_RESULT_DENIED
    assert rig.command(c, r.MAV_CMD_SHAPESHIFTER_PEM, 1, 0, target=2).result == r.MAV_RESULT_ACCEPTED
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=2).result == 0
    ack = rig.command(c, r.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE, 1, target=2)
    assert ack.result == r.MAV_RESULT_TEMPORARILY_REJECTED
    assert rig.command(c, r.MAV_CMD_COMPONENT_ARM_DISARM, 0, target=2).result == 0
    assert rig.command(c, r.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE, 1, target=2).result == r.MAV_RESULT_ACCEPTED
    rig.run(3.0)
    rig.settle()
    ds = c.of("SHAPESHIFTER_DOCK_STATUS")[-1]
    assert ds.dock_pose == 1
    assert ds.docked == 0
    assert ds.partner_sysid == 0
    # the top Cobot (not the base) cannot take the dock pose: the physics refuses, with its reason
    top = rig.api[0]
    ack = rig.command(top, r.MAV_CMD_SHAPESHIFTER_DOCK_PREPARE, 1)
    assert ack.result == r.MAV_RESULT_TEMPORARILY_REJECTED
    rig.settle()
    assert any("Dock prepare refused" in m.text for m in top.of("STATUSTEXT"))


def test_timesync_request_is_answered_with_vehicle_time(rig: Rig) -> None:
    rig.run(0.5)
    c = rig.api[0]
    c.send(mavlink.MAVLink_timesync_message(0, 123456789))
    rig.settle()
    ts = [m for m in c.of("TIMESYNC") if m.ts1 == 123456789]
    assert ts
    assert ts[0].tc1 == pytest.approx(rig.world.t_s * 1e9, abs=1e6)


# ---- signing on the GCS link --------------------------------------------------------------------
def test_signed_gcs_link_mixes_with_the_unsigned_api_link(tmp_path: Any) -> None:
    key_file = tmp_path / "key"
    key_file.write_text(KEY.hex())
    r = make_rig(load_key(key_file))
    try:
        r.run(1.0)
        r.settle()
        # outgoing GCS frames are signed (and verify with the key); the API link stays unsigned
        raw_gcs = r.gcs[0].drain()
        assert raw_gcs
        assert r.gcs[0].mav.signing.goodsig_count > 0
        assert r.gcs[0].mav.signing.badsig_count == 0
        api = r.api[0].drain()
        assert api
        assert all(not m._signed for m in api)
        # a signed command on the GCS link is executed
        ack = r.command(r.gcs[0], mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        assert ack.result == mavlink.MAV_RESULT_ACCEPTED
        # unsigned frames are dropped and counted, a HEARTBEAT too (it would steer the replies)
        unsigned = mavlink.MAVLink(None, srcSystem=250, srcComponent=190)
        cmd = mavlink.MAVLink_command_long_message(
            1, 1, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, 0, 0, 0, 0, 0, 0, 0
        )
        r.gcs[0].raw(cmd.pack(unsigned))
        hb = mavlink.MAVLink_heartbeat_message(6, 8, 0, 0, 0, 3)
        r.gcs[0].raw(hb.pack(unsigned))
        r.settle()
        gcs_link = r.vehicles[0].gcs
        assert gcs_link is not None
        assert gcs_link.counters["signature_rejected"] == 2
        assert gcs_link.signing is not None
        assert gcs_link.signing.stats.unsigned_rejected == 2
        assert r.vehicles[0].commander.armed  # the unsigned disarm did nothing
        assert gcs_link.remote == r.gcs[0].sock.getsockname()  # still sending to the signed GCS
        # the unsigned API link still commands the vehicle (MAVSDK cannot sign)
        assert (
            r.command(r.api[0], mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0).result == mavlink.MAV_RESULT_ACCEPTED
        )
    finally:
        for v in r.vehicles:
            for lk in v.links:
                lk.close()


def test_key_file_formats(tmp_path: Any) -> None:
    raw = tmp_path / "raw"
    raw.write_bytes(KEY)
    assert load_key(raw) == KEY
    bad = tmp_path / "bad"
    bad.write_text("not a key")
    with pytest.raises(ValueError, match="32 raw bytes"):
        load_key(bad)
    with pytest.raises(ValueError, match="32 bytes"):
        LinkSigning(b"short", 0, SigningState())
