"""Missions with MAVSDK 4 (mission, mission_raw, geofence and action plugins) against the real
``shapeshifter sitl`` over UDP: upload, download and compare; the rally points; the geofence."""

from __future__ import annotations

import asyncio
import math
from collections.abc import AsyncGenerator, Callable
from typing import Any

import pytest

from companion.airframe import load_airframe
from sitl_models.sitl_process import SitlProcess, free_udp_port

mavsdk = pytest.importorskip("mavsdk.asyncio", reason="mavsdk >= 4 (native binding) is a dependency")
from mavsdk.asyncio import ComponentType, Configuration, Mavsdk, System  # noqa: E402
from mavsdk.asyncio.plugins.geofence import GeofenceAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission import MissionAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission_raw import MissionRawAsync  # noqa: E402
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
    for _ in range(400):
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
