"""The mission protocol over real UDP with pymavlink against ``shapeshifter sitl``: the bad input
of issue 16 (a count of 0, items out of sequence, NaN coordinates, an upload abandoned half-way,
a second upload during one), each answered as PX4 answers it, and the stored mission (read back
by a download) never half-written. Waits are on conditions (bounded in wall time), the time-out
on vehicle time."""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Callable, Iterator
from typing import Any

import pytest

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.sitl_process import SitlProcess, free_udp_port
from sitl_models.vehicle.geodesy import GeoOrigin, ned_to_geo

pytestmark = pytest.mark.sitl
SPEED = 4.0
REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT
WP = mavlink.MAV_CMD_NAV_WAYPOINT
LAT0, LON0 = 47.3977419, 8.5455938


class _Out:
    """A codec's file: what it packs goes to the vehicle's address."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.peer: tuple[str, int] | None = None

    def write(self, buf: bytes) -> None:
        if self.peer is not None:
            self.sock.sendto(buf, self.peer)


class Client:
    """A GCS (sysid 255, compid 190) on the vehicle's API link: a UDP socket, pymavlink's codec
    (``parse_buffer`` reads every frame of a datagram; the SITL packs a tick's frames in one)."""

    def __init__(self, port: int) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", port))
        self.sock.settimeout(0.2)
        self.out = _Out(self.sock)
        self.mav = mavlink.MAVLink(self.out, srcSystem=255, srcComponent=190)
        self.mav.robust_parsing = True
        self.rx = mavlink.MAVLink(None)
        self.rx.robust_parsing = True
        self.pending: list[Any] = []
        self.texts: list[str] = []
        self.vehicle_t_s = 0.0

    def close(self) -> None:
        self.sock.close()

    def codec(self, sysid: int) -> Any:
        """Another client's codec on the same socket (a second GCS)."""
        return mavlink.MAVLink(self.out, srcSystem=sysid, srcComponent=190)

    def _next(self) -> Any | None:
        if not self.pending:
            try:
                data, addr = self.sock.recvfrom(65536)
            except TimeoutError:
                return None
            self.out.peer = addr
            self.pending = [m for m in (self.rx.parse_buffer(data) or []) if m.get_type() != "BAD_DATA"]
        return self.pending.pop(0) if self.pending else None

    def wait(self, pred: Callable[[Any], bool], timeout_s: float = 30.0) -> Any:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            m = self._next()
            if m is None:
                continue
            t = m.get_type()
            if t == "STATUSTEXT":
                self.texts.append(m.text)
            elif t == "LOCAL_POSITION_NED":
                self.vehicle_t_s = m.time_boot_ms / 1000.0
            if pred(m):
                return m
        raise AssertionError("condition not met in time")

    def of(self, kind: str) -> Callable[[Any], bool]:
        return lambda m: m.get_type() == kind

    def ack(self, timeout_s: float = 30.0) -> int:
        return int(self.wait(self.of("MISSION_ACK"), timeout_s).type)

    def item(self, seq: int, lat: float = LAT0, lon: float = LON0, alt: float = 5.0) -> None:
        self.mav.mission_item_int_send(
            1, 1, seq, REL, WP, 0, 1, 0.0, 0.0, 0.0, math.nan, int(lat * 1e7), int(lon * 1e7), alt, 0
        )

    def upload(self, n: int, lat0: float = LAT0) -> int:
        self.mav.mission_count_send(1, 1, n, 0)
        for _ in range(n):
            req = self.wait(lambda m: m.get_type() in ("MISSION_REQUEST_INT", "MISSION_ACK"))
            if req.get_type() == "MISSION_ACK":
                return int(req.type)
            self.item(req.seq, lat0 + req.seq * 1e-5)
        return self.ack()

    def download(self) -> list[Any]:
        self.mav.mission_request_list_send(1, 1, 0)
        n = int(self.wait(self.of("MISSION_COUNT")).count)
        items = []
        for seq in range(n):
            self.mav.mission_request_int_send(1, 1, seq, 0)
            items.append(self.wait(lambda m, s=seq: m.get_type() == "MISSION_ITEM_INT" and m.seq == s))
        self.mav.mission_ack_send(1, 1, mavlink.MAV_MISSION_ACCEPTED, 0)
        return items


@pytest.fixture(scope="module")
def sitl() -> Iterator[SitlProcess]:
    port = free_udp_port()
    with SitlProcess(cobots=1, speed=SPEED, api_remote_ports=[port], gcs_link=False) as s:
        s.test_port = port  # type: ignore[attr-defined]
        yield s


@pytest.fixture
def gcs(sitl: SitlProcess) -> Iterator[Client]:
    c = Client(sitl.test_port)  # type: ignore[attr-defined]
    c.wait(c.of("HEARTBEAT"), timeout_s=180.0)  # a fresh checkout's SITL compiles its numba cache first
    yield c
    c.close()


def test_upload_download_and_count_zero(gcs: Client) -> None:
    assert gcs.upload(3) == mavlink.MAV_MISSION_ACCEPTED
    items = gcs.download()
    assert [i.seq for i in items] == [0, 1, 2]
    assert [i.x for i in items] == [int((LAT0 + k * 1e-5) * 1e7) for k in range(3)]
    assert all(i.frame == REL and i.command == WP and i.z == pytest.approx(5.0) for i in items)
    cur = gcs.wait(gcs.of("MISSION_CURRENT"))
    assert cur.total == 3
    # a count of 0: accepted, the mission cleared (PX4's handle_mission_count)
    gcs.mav.mission_count_send(1, 1, 0, 0)
    assert gcs.ack() == mavlink.MAV_MISSION_ACCEPTED
    assert gcs.download() == []


def test_out_of_sequence_nan_and_second_upload_leave_the_mission(gcs: Client) -> None:
    assert gcs.upload(2) == mavlink.MAV_MISSION_ACCEPTED
    before = [(i.x, i.y) for i in gcs.download()]
    # items out of sequence: ignored, the awaited one requested again (0.25 s retry)
    gcs.mav.mission_count_send(1, 1, 3, 0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 0)
    gcs.item(0, 1.0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 1)
    gcs.item(2, 2.0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 1)
    # a second upload during this one, from the same client mid-way: busy, MAV_MISSION_ERROR
    gcs.mav.mission_count_send(1, 1, 5, 0)
    assert gcs.ack() == mavlink.MAV_MISSION_ERROR
    # NaN altitude: MAV_MISSION_INVALID_PARAM7, the transfer ends
    gcs.mav.mission_item_int_send(
        1, 1, 1, REL, WP, 0, 1, 0, 0, 0, 0, int(LAT0 * 1e7), int(LON0 * 1e7), math.nan, 0
    )
    assert gcs.ack() == mavlink.MAV_MISSION_INVALID_PARAM7
    # NaN latitude in the float message: MAV_MISSION_INVALID_PARAM5_X
    gcs.mav.mission_count_send(1, 1, 1, 0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 0)
    gcs.mav.mission_item_send(
        1, 1, 0, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, WP, 0, 1, 0, 0, 0, 0, math.nan, LON0, 5.0, 0
    )
    assert gcs.ack() == mavlink.MAV_MISSION_INVALID_PARAM5_X
    assert [(i.x, i.y) for i in gcs.download()] == before


def test_abandoned_upload_times_out_on_vehicle_time(gcs: Client) -> None:
    assert gcs.upload(2) == mavlink.MAV_MISSION_ACCEPTED
    before = [(i.x, i.y) for i in gcs.download()]
    gcs.mav.mission_count_send(1, 1, 4, 0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 0)
    gcs.item(0, 3.0)
    first = gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 1)
    assert first is not None
    t0 = gcs.vehicle_t_s
    retries = 0

    def done(m: Any) -> bool:
        nonlocal retries
        if m.get_type() == "MISSION_REQUEST_INT" and m.seq == 1:
            retries += 1
        return m.get_type() == "STATUSTEXT" and "Operation timeout" in m.text

    gcs.wait(done, timeout_s=30.0)
    assert gcs.vehicle_t_s - t0 == pytest.approx(5.0, abs=0.3)  # MAVLINK_MISSION_PROTOCOL_TIMEOUT_DEFAULT
    assert retries >= 15  # asked again every 0.25 s of vehicle time
    assert [(i.x, i.y) for i in gcs.download()] == before


def test_second_client_during_an_upload_is_refused(sitl: SitlProcess, gcs: Client) -> None:
    gcs.mav.mission_count_send(1, 1, 2, 0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 0)
    # another system on the same link: MAV_MISSION_ERROR to it, the first transfer goes on
    other = gcs.codec(250)
    other.mission_count_send(1, 1, 1, 0)
    assert gcs.ack() == mavlink.MAV_MISSION_ERROR
    gcs.item(0)
    gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT" and m.seq == 1)
    gcs.item(1)
    assert gcs.ack() == mavlink.MAV_MISSION_ACCEPTED


def test_arming_outside_the_geofence_is_refused(gcs: Client) -> None:
    """PX4's pre-arm geofence check: an inclusion square 50 m away, home outside it."""
    geo = GeoOrigin.of(load_airframe("titan").world)
    poly = mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION
    gcs.mav.mission_count_send(1, 1, 4, mavlink.MAV_MISSION_TYPE_FENCE)
    for n, e in ((45, 45), (45, 55), (55, 55), (55, 45)):
        req = gcs.wait(lambda m: m.get_type() == "MISSION_REQUEST_INT")
        lat, lon, _ = ned_to_geo(geo, n, e, 0.0)
        gcs.mav.mission_item_int_send(
            1, 1, req.seq, REL, poly, 0, 1, 4.0, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 0.0, 1
        )
    assert gcs.ack() == mavlink.MAV_MISSION_ACCEPTED
    arm = mavlink.MAV_CMD_COMPONENT_ARM_DISARM
    gcs.mav.command_long_send(1, 1, arm, 0, 1, 0, 0, 0, 0, 0, 0)
    ack = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == arm)
    assert ack.result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
    assert any(t.startswith("Arming denied: vehicle outside") for t in gcs.texts)  # sent before the ack
    gcs.mav.mission_clear_all_send(1, 1, mavlink.MAV_MISSION_TYPE_FENCE)
    assert gcs.ack() == mavlink.MAV_MISSION_ACCEPTED
    gcs.mav.command_long_send(1, 1, arm, 0, 1, 0, 0, 0, 0, 0, 0)
    ack = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == arm)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    gcs.mav.command_long_send(1, 1, arm, 0, 0, 0, 0, 0, 0, 0, 0)
    gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == arm)
