"""Missions with MAVSDK 4 (mission, mission_raw, geofence and action plugins) against the real
``shapeshifter sitl`` over UDP: upload, download and compare; the rally points; the geofence; a
mission flown to completion in AUTO.MISSION with MISSION_ITEM_REACHED for every item (read on the
vehicle's GCS link). Waits are on conditions, bounded in wall time."""

from __future__ import annotations

import asyncio
import itertools
import math
import socket
import threading
from collections.abc import AsyncGenerator, Callable, Coroutine
from typing import Any

import pytest

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.sitl_process import SitlProcess, free_udp_port

mavsdk = pytest.importorskip("mavsdk.asyncio", reason="mavsdk >= 4 (native binding) is a dependency")
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk, System  # noqa: E402
from mavsdk.asyncio.plugins.action import ActionAsync, OrbitYawBehavior  # noqa: E402
from mavsdk.asyncio.plugins.geofence import GeofenceAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission import MissionAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync  # noqa: E402
from mavsdk.asyncio.plugins.telemetry import FlightMode, TelemetryAsync  # noqa: E402
from mavsdk.plugins.geofence import Circle, FenceType, GeofenceData, Point, Polygon  # noqa: E402
from mavsdk.plugins.mission import MissionItem, MissionPlan  # noqa: E402
from mavsdk.plugins.mission_raw import MissionItem as RawItem  # noqa: E402

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
SPEED = 3.0
CFG = load_airframe("titan")
LAT0, LON0 = CFG.world.origin_lat_deg, CFG.world.origin_lon_deg
M_PER_DEG = CFG.world.body_radius_m * math.pi / 180.0


def offset(north_m: float, east_m: float) -> tuple[float, float]:
    """(lat, lon) [deg] of a point north_m, east_m from the world's origin."""
    return LAT0 + north_m / M_PER_DEG, LON0 + east_m / (M_PER_DEG * math.cos(math.radians(LAT0)))


async def first(
    gen: AsyncGenerator[Any, None], pred: Callable[[Any], bool] = lambda _x: True, timeout_s: float = 30.0
) -> Any:
    async def go() -> Any:
        async for x in gen:
            if pred(x):
                return x
        raise AssertionError("stream ended")

    try:
        return await asyncio.wait_for(go(), timeout_s)
    finally:
        await gen.aclose()


async def connect(port: int) -> tuple[Mavsdk, System]:
    mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    await mav.add_any_connection(f"udpin://127.0.0.1:{port}")
    for _ in range(3600):  # up to 180 s: a fresh checkout's SITL compiles its numba cache first
        for s in await mav.get_systems():
            if await s.has_autopilot():
                return mav, s
        await asyncio.sleep(0.05)
    mav.destroy()
    raise AssertionError("MAVSDK never saw the vehicle")


def plan(points: list[tuple[float, float, float]], speed_m_s: float = math.nan) -> MissionPlan:
    items = []
    for n, e, alt in points:
        lat, lon = offset(n, e)
        items.append(
            MissionItem(
                latitude_deg=lat,
                longitude_deg=lon,
                relative_altitude_m=alt,
                speed_m_s=speed_m_s,
                is_fly_through=True,
                acceptance_radius_m=1.0,
            )
        )
    return MissionPlan(items)


async def _round_trip(port: int) -> dict[str, Any]:
    mav, system = await connect(port)
    try:
        mission, raw, fence = MissionAsync(system), MissionRawAsync(system), GeofenceAsync(system)
        up = plan([(5.0, 0.0, 3.0), (5.0, 5.0, 4.0), (0.0, 5.0, 3.0)], speed_m_s=0.8)
        await mission.upload_mission(up)
        down = await mission.download_mission()
        progress = await first(mission.subscribe_mission_progress(), lambda p: p.total > 0)
        raw_items = await raw.download_mission()
        # rally points through mission_raw, read back
        lat, lon = offset(-3.0, 2.0)
        rally = [RawItem(0, 6, 5100, 0, 1, 0, 0, 0, 0, int(lat * 1e7), int(lon * 1e7), 2.0, 2)]
        await raw.upload_rally_points(rally)
        rally_down = await raw.download_rallypoints()
        # the geofence: an inclusion polygon and an exclusion circle, read back
        square = [Point(*offset(n, e)) for n, e in ((-20, -20), (-20, 20), (20, 20), (20, -20))]
        circle = Circle(Point(*offset(10.0, 10.0)), 3.0, FenceType.EXCLUSION)
        await fence.upload_geofence(GeofenceData([Polygon(square, FenceType.INCLUSION)], [circle]))
        fence_down = await fence.download_geofence()
        await mission.clear_mission()
        cleared = await mission.download_mission()
        return {
            "up": up, "down": down, "progress": progress, "raw": raw_items, "rally": rally_down,
            "fence": fence_down, "cleared": cleared,
        }  # fmt: skip
    finally:
        mav.destroy()


def test_mavsdk_mission_round_trip() -> None:
    port = free_udp_port()
    with SitlProcess(cobots=1, speed=SPEED, api_remote_ports=[port], gcs_link=False) as sitl:
        r = asyncio.run(asyncio.wait_for(_round_trip(port), 120.0))
        stopped = sitl.stop()
    up, down = r["up"].mission_items, r["down"].mission_items
    assert len(down) == len(up) == 3
    for a, b in zip(up, down, strict=True):
        assert b.latitude_deg == pytest.approx(a.latitude_deg, abs=1e-7)
        assert b.longitude_deg == pytest.approx(a.longitude_deg, abs=1e-7)
        assert b.relative_altitude_m == pytest.approx(a.relative_altitude_m, abs=1e-3)
        assert b.speed_m_s == pytest.approx(0.8, abs=1e-3)
        assert b.acceptance_radius_m == pytest.approx(1.0, abs=1e-3)
    assert r["progress"].total == 3
    # MAVSDK sends DO_CHANGE_SPEED items beside the waypoints: the raw download shows all
    assert [i.command for i in r["raw"]].count(16) == 3
    assert 178 in [i.command for i in r["raw"]]
    assert [(i.command, i.mission_type) for i in r["rally"]] == [(5100, 2)]
    poly = r["fence"].polygons
    assert len(poly) == 1
    assert len(poly[0].points) == 4
    assert poly[0].fence_type == FenceType.INCLUSION
    circles = r["fence"].circles
    assert len(circles) == 1
    assert circles[0].radius == pytest.approx(3.0)
    assert circles[0].fence_type == FenceType.EXCLUSION
    assert r["cleared"].mission_items == []
    c = stopped["vehicles"][0]["vehicle"]
    assert c.get("handler_error", 0) == 0
    assert c.get("mission_ack_0", 0) >= 4  # mission, rally, fence, clear: MAV_MISSION_ACCEPTED


class GcsListener:
    """The vehicle's GCS link read on a thread: every MISSION_ITEM_REACHED and MISSION_CURRENT, the
    vehicle time (LOCAL_POSITION_NED), STATUSTEXTs."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port = self.sock.getsockname()[1]
        self.codec = mavlink.MAVLink(None)
        self.codec.robust_parsing = True
        self.reached: list[int] = []
        self.reached_t_s: list[float] = []
        self.current: list[tuple[int, int, int]] = []  # (seq, total, mission_state) on change
        self.texts: list[str] = []
        self.modes: list[int] = []
        self.t_s = 0.0
        self.pos: list[tuple[float, float, float, float]] = []  # (t, n, e, d)
        self.yaw: list[tuple[float, float]] = []  # (t, yaw rad)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                data = self.sock.recv(65536)
            except TimeoutError:
                continue
            for m in self.codec.parse_buffer(data) or []:
                t = m.get_type()
                if t == "MISSION_ITEM_REACHED" and (not self.reached or self.reached[-1] != m.seq):
                    self.reached.append(m.seq)
                    self.reached_t_s.append(self.t_s)
                elif t == "MISSION_CURRENT":
                    c = (m.seq, m.total, m.mission_state)
                    if not self.current or self.current[-1] != c:
                        self.current.append(c)
                elif t == "STATUSTEXT":
                    self.texts.append(m.text)
                elif t == "HEARTBEAT" and (not self.modes or self.modes[-1] != m.custom_mode):
                    self.modes.append(m.custom_mode)
                elif t == "LOCAL_POSITION_NED":
                    self.t_s = m.time_boot_ms / 1000.0
                    self.pos.append((self.t_s, m.x, m.y, m.z))
                elif t == "ATTITUDE":
                    self.yaw.append((m.time_boot_ms / 1000.0, m.yaw))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.sock.close()


def flown(
    run: Callable[[int, GcsListener], Coroutine[Any, Any, dict[str, Any]]],
) -> tuple[dict[str, Any], dict[str, Any], GcsListener]:
    """A SITL of one Cobot, its GCS link heard by a GcsListener, ``run(api_port, listener)`` done
    against it (240 s at most); what ``run`` returned, the SITL's stopped line, the listener."""
    port = free_udp_port()
    gcs = GcsListener()
    try:
        with SitlProcess(cobots=1, speed=SPEED, api_remote_ports=[port], gcs_remote_port=gcs.port) as sitl:
            r = asyncio.run(asyncio.wait_for(run(port, gcs), 240.0))
            stopped = sitl.stop()
    finally:
        gcs.close()
    return r, stopped, gcs


def raw(seq: int, cmd: int, n: float = 0.0, e: float = 0.0, alt: float = 0.0, p1: float = 0.0,
        p2: float = 0.0, p4: float = math.nan) -> RawItem:  # fmt: skip
    lat, lon = offset(n, e)
    if cmd == 178:  # DO_CHANGE_SPEED: MAV_FRAME_MISSION, no position
        return RawItem(seq, 2, cmd, 1 if seq == 0 else 0, 1, p1, p2, -1.0, 0.0, 0, 0, 0.0, 0)
    return RawItem(
        seq, 6, cmd, 1 if seq == 0 else 0, 1, p1, p2, 0.0, p4, int(lat * 1e7), int(lon * 1e7), alt, 0
    )


MISSION_ITEMS = [
    raw(0, 22, alt=3.0),  # NAV_TAKEOFF to 3 m above home
    raw(1, 16, 8.0, 0.0, 3.0, p2=1.0, p4=90.0),  # WAYPOINT, 1 m acceptance, heading east
    raw(2, 19, 8.0, 6.0, 4.0, p1=2.0),  # LOITER_TIME 2 s
    raw(3, 178, p1=1.0, p2=0.6),  # DO_CHANGE_SPEED 0.6 m/s
    raw(4, 16, 2.0, 6.0, 3.0),  # WAYPOINT
    raw(5, 21, 2.0, 6.0, 0.0),  # NAV_LAND
]


async def _fly(port: int, items: list[RawItem]) -> dict[str, Any]:
    """Upload ``items`` with mission_raw, arm, fly AUTO.MISSION until landed and disarmed; the
    progress and the mission downloaded after."""
    mav, system = await connect(port)
    try:
        raw_plugin, action = MissionRawAsync(system), ActionAsync(system)
        tel = TelemetryAsync(system)
        await raw_plugin.upload_mission(items)
        await first(tel.subscribe_health(), lambda h: h.is_armable and h.is_home_position_ok)
        await action.arm()
        await raw_plugin.start_mission()
        await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.MISSION)
        await first(tel.subscribe_in_air(), bool, timeout_s=60.0)
        await first(tel.subscribe_in_air(), lambda a: a is False, timeout_s=180.0)
        await first(tel.subscribe_armed(), lambda a: a is False, timeout_s=60.0)
        progress = await raw_plugin.mission_progress()
        return {"progress": progress, "down": await raw_plugin.download_mission()}
    finally:
        mav.destroy()


def test_mavsdk_flies_a_mission_to_completion() -> None:
    r, stopped, gcs = flown(lambda port, _gcs: _fly(port, MISSION_ITEMS))
    print("reached at vehicle time", list(zip(gcs.reached, gcs.reached_t_s, strict=True)))
    assert gcs.reached == [0, 1, 2, 3, 4, 5]  # MISSION_ITEM_REACHED for every item, in order
    assert gcs.reached_t_s[2] - gcs.reached_t_s[1] > 2.0  # LOITER_TIME held its 2 s
    seqs = [c[0] for c in gcs.current]
    assert seqs == sorted(seqs)
    assert gcs.current[-1][2] == mavlink.MISSION_STATE_COMPLETE
    assert r["progress"].total == 6
    # landed near the LAND item, the Cobot on the ground, no hard landing
    _, n, e, _ = gcs.pos[-1]
    assert math.hypot(n - 2.0, e - 6.0) < 1.0
    c = stopped["vehicles"][0]["vehicle"]
    assert c.get("handler_error", 0) == 0
    assert stopped["world"]["hard_landings"] == 0


def do_jump(seq: int, target: int, repeat: int) -> RawItem:
    """MAV_CMD_DO_JUMP (177) in MAV_FRAME_MISSION: param1 the target item, param2 the repeats."""
    return RawItem(seq, 2, 177, 0, 1, float(target), float(repeat), 0.0, 0.0, 0, 0, 0.0, 0)


JUMP_ITEMS = [
    raw(0, 22, alt=3.0),  # NAV_TAKEOFF
    raw(1, 16, 5.0, 0.0, 3.0, p2=1.0),  # WAYPOINT A, 1 m acceptance
    raw(2, 16, 5.0, 5.0, 3.0, p2=1.0),  # WAYPOINT B, 5 m east of A
    do_jump(3, 1, 1),  # back to A, once
    raw(4, 21, 0.0, 5.0, 0.0),  # NAV_LAND
]


def test_mavsdk_do_jump_flies_the_loop_again() -> None:
    """A DO_JUMP back to waypoint A once: A and B flown twice, then the landing; the jump item is
    never current nor reached, MISSION_CURRENT goes back from B to A, the jump item is sent again
    to MAVSDK (the transfer partner) when taken, and the download still shows repeat count 1."""
    r, stopped, gcs = flown(lambda port, _gcs: _fly(port, JUMP_ITEMS))
    print("reached at vehicle time", list(zip(gcs.reached, gcs.reached_t_s, strict=True)))
    assert gcs.reached == [0, 1, 2, 1, 2, 4]
    lap = gcs.reached_t_s
    assert lap[3] - lap[2] > 2.0
    assert lap[4] - lap[3] > 2.0
    seqs = [c[0] for c in gcs.current]
    assert 3 not in seqs
    assert seqs[seqs.index(2) + 1] == 1  # from B back to A
    assert gcs.current[-1][2] == mavlink.MISSION_STATE_COMPLETE
    jump_down = r["down"][3]
    assert (jump_down.command, jump_down.param1, jump_down.param2) == (177, 1.0, 1.0)
    c = stopped["vehicles"][0]["vehicle"]
    assert c.get("mission_jump_item_sent", 0) == 1
    assert c.get("handler_error", 0) == 0
    assert stopped["world"]["hard_landings"] == 0


async def _breach(port: int, gcs: GcsListener) -> dict[str, Any]:
    mav, system = await connect(port)
    try:
        raw_plugin, action, fence = MissionRawAsync(system), ActionAsync(system), GeofenceAsync(system)
        tel = TelemetryAsync(system)
        square = [Point(*offset(n, e)) for n, e in ((-8, -8), (-8, 8), (8, 8), (8, -8))]
        await fence.upload_geofence(GeofenceData([Polygon(square, FenceType.INCLUSION)], []))
        await raw_plugin.upload_mission([raw(0, 22, alt=3.0), raw(1, 16, 20.0, 0.0, 3.0)])
        await first(tel.subscribe_health(), lambda h: h.is_armable and h.is_home_position_ok)
        await action.arm()
        await raw_plugin.start_mission()
        await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.MISSION)
        await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD, timeout_s=120.0)
        t_breach = gcs.t_s
        while gcs.t_s < t_breach + 6.0:  # six seconds of vehicle time in Hold
            await asyncio.sleep(0.1)
        mode = await first(tel.subscribe_flight_mode())
        await action.land()
        await first(tel.subscribe_armed(), lambda a: a is False, timeout_s=120.0)
        return {"mode_after": mode}
    finally:
        mav.destroy()


def test_geofence_breach_holds_the_mission() -> None:
    """An inclusion square of 16 m, a waypoint 20 m north: GF_ACTION 2 (PX4's default) stops the
    mission in Hold just past the fence, on vehicle time."""
    r, stopped, gcs = flown(_breach)
    breach = [t for t in gcs.texts if t.startswith("Geofence breach")]
    assert breach == ["Geofence breach: outside inclusion fence, Hold"]
    assert r["mode_after"] == FlightMode.HOLD
    north_max = max(n for _, n, _, _ in gcs.pos)
    print("furthest north", north_max)
    assert 8.0 < north_max < 9.5  # the stopping distance past the fence at 1 m/s
    assert any(c[2] == mavlink.MISSION_STATE_PAUSED for c in gcs.current)
    assert stopped["vehicles"][0]["vehicle"]["geofence_breaches"] == 1


async def _orbit(port: int, gcs: GcsListener) -> dict[str, Any]:
    mav, system = await connect(port)
    try:
        action, tel = ActionAsync(system), TelemetryAsync(system)
        await first(tel.subscribe_health(), lambda h: h.is_armable and h.is_home_position_ok)
        home = await first(tel.subscribe_home())
        await action.set_takeoff_altitude(3.0)
        await action.arm()
        await action.takeoff()
        await first(tel.subscribe_position(), lambda p: p.relative_altitude_m > 2.8)
        await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD)
        lat, lon = offset(5.0, 0.0)
        await action.do_orbit(3.0, 1.0, OrbitYawBehavior.HOLD_FRONT_TO_CIRCLE_CENTER, lat, lon,
                              home.absolute_altitude_m + 3.0)  # fmt: skip
        t0 = gcs.t_s
        while gcs.t_s < t0 + 35.0:  # the approach and more than one turn (2 pi 3 m / 1 m/s = 19 s)
            await asyncio.sleep(0.1)
        mode = gcs.modes[-1]
        await action.land()
        await first(tel.subscribe_armed(), lambda a: a is False, timeout_s=120.0)
        return {"t0": t0, "mode": mode}
    finally:
        mav.destroy()


def test_mavsdk_orbit() -> None:
    """action.do_orbit: 3 m radius, 1 m/s, front to the centre, 5 m north of home, 3 m up; flown
    as PX4's orbit (approach, then clockwise around), on vehicle time."""
    r, stopped, gcs = flown(_orbit)
    assert r["mode"] == (3 << 16) | (1 << 24)  # POSCTL.ORBIT, as PX4 reports it
    window = [(t, n, e, d) for t, n, e, d in gcs.pos if r["t0"] <= t <= r["t0"] + 35.0]
    on = [i for i, (_, n, e, _) in enumerate(window) if abs(math.hypot(n - 5.0, e) - 3.0) < 0.2]
    assert on, "never reached the circle"
    circling = window[on[0] :]
    radius_err = max(abs(math.hypot(n - 5.0, e) - 3.0) for _, n, e, _ in circling[25:])
    alt_err = max(abs(-d - 3.0) for *_, d in circling)
    angles = [math.atan2(e, n - 5.0) for _, n, e, _ in circling]
    swept = sum((b - a + math.pi) % (2 * math.pi) - math.pi for a, b in itertools.pairwise(angles))
    speed = swept * 3.0 / (circling[-1][0] - circling[0][0])
    yaw_at = dict(gcs.yaw)
    yaw_errs = []
    for t, n, e, _ in circling[100:]:
        if t in yaw_at:
            want = math.atan2(-e, 5.0 - n)
            yaw_errs.append(abs((yaw_at[t] - want + math.pi) % (2 * math.pi) - math.pi))
    yaw_errs.sort()
    yaw_med = math.degrees(yaw_errs[len(yaw_errs) // 2])
    print(
        f"orbit: radius err {radius_err:.2f} m, alt err {alt_err:.2f} m, swept {math.degrees(swept):.0f} deg"
    )
    print(f"orbit: {speed:.2f} m/s, median yaw err {yaw_med:.1f} deg")
    assert swept > 2 * math.pi  # clockwise (north -> east), more than a full turn
    assert radius_err < 0.4
    assert alt_err < 0.4
    assert speed == pytest.approx(1.0, abs=0.15)
    assert yaw_med < 10.0
    assert stopped["vehicles"][0]["vehicle"].get("handler_error", 0) == 0


async def _mission_plugin(port: int) -> dict[str, Any]:
    mav, system = await connect(port)
    try:
        mission, action, tel = MissionAsync(system), ActionAsync(system), TelemetryAsync(system)
        await mission.upload_mission(plan([(4.0, 0.0, 3.0), (4.0, 4.0, 3.0), (0.0, 4.0, 3.0)]))
        await first(tel.subscribe_health(), lambda h: h.is_armable and h.is_home_position_ok)
        await action.arm()
        await mission.start_mission()
        mid = await first(mission.subscribe_mission_progress(), lambda p: p.current == 1, timeout_s=120.0)
        await mission.pause_mission()
        await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD)
        paused_finished = await mission.is_mission_finished()
        await mission.start_mission()
        done = await first(
            mission.subscribe_mission_progress(), lambda p: p.current == p.total, timeout_s=120.0
        )
        finished = await mission.is_mission_finished()
        await action.land()
        await first(tel.subscribe_armed(), lambda a: a is False, timeout_s=120.0)
        return {"mid": mid, "paused_finished": paused_finished, "done": done, "finished": finished}
    finally:
        mav.destroy()


def test_mavsdk_mission_plugin_progress_pause_and_finish() -> None:
    """The mission plugin as a MAVSDK user drives it: progress, pause (Hold), resume, finished."""
    port = free_udp_port()
    with SitlProcess(cobots=1, speed=SPEED, api_remote_ports=[port], gcs_link=False):
        r = asyncio.run(asyncio.wait_for(_mission_plugin(port), 240.0))
    assert r["mid"].total == 3
    assert r["paused_finished"] is False
    assert (r["done"].current, r["done"].total) == (3, 3)
    assert r["finished"] is True
