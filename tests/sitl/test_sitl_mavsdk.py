"""Acceptance by a client this project did not write: MAVSDK 4.1 (native binding) against the real
``shapeshifter sitl`` subprocess, both Cobots at once: telemetry, parameters, arm, takeoff, an
offboard velocity square, hold, land and auto-disarm."""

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
from mavsdk.asyncio.plugins.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.offboard import OffboardAsync, VelocityNedYaw  # noqa: E402
from mavsdk.asyncio.plugins.telemetry import FlightMode, TelemetryAsync  # noqa: E402

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
SPEED = 3.0
CFG = load_airframe("titan")


async def first(
    gen: AsyncGenerator[Any, None], pred: Callable[[Any], bool] = lambda _x: True, timeout_s: float = 30.0
) -> Any:
    """The first item of an async generator that satisfies ``pred`` (bounded in wall time)."""

    async def go() -> Any:
        async for x in gen:
            if pred(x):
                return x
        raise AssertionError("stream ended")

    try:
        return await asyncio.wait_for(go(), timeout_s)
    finally:
        await gen.aclose()


async def sim_sleep(seconds: float) -> None:
    await asyncio.sleep(seconds / SPEED)


async def fly_one(system: System, sysid: int, report: dict[int, dict[str, object]]) -> None:
    tel, act, off = TelemetryAsync(system), ActionAsync(system), OffboardAsync(system)
    r: dict[str, object] = {}
    report[sysid] = r
    # telemetry before flight
    health = await first(tel.subscribe_health(), lambda h: h.is_armable and h.is_home_position_ok)
    assert health.is_local_position_ok
    assert health.is_global_position_ok
    assert health.is_gyrometer_calibration_ok
    pos = await first(tel.subscribe_position())
    assert pos.latitude_deg == pytest.approx(CFG.world.origin_lat_deg, abs=1e-4)
    assert pos.longitude_deg == pytest.approx(CFG.world.origin_lon_deg, abs=1e-4)
    att = await first(tel.subscribe_attitude_euler())
    assert abs(att.roll_deg) < 1.0
    assert abs(att.pitch_deg) < 1.0
    bat = await first(tel.subscribe_battery())
    assert bat.remaining_percent == pytest.approx(100.0, abs=1.0)
    assert bat.voltage_v == pytest.approx(
        CFG.cobot.battery.cells_in_series * CFG.cobot.battery.cell_full_V, abs=0.2
    )
    assert await first(tel.subscribe_flight_mode()) == FlightMode.HOLD
    assert await first(tel.subscribe_armed()) is False
    assert await first(tel.subscribe_in_air()) is False
    # parameters through MAVSDK's action plugin (MIS_TAKEOFF_ALT)
    await act.set_takeoff_altitude(3.0)
    assert await act.get_takeoff_altitude() == pytest.approx(3.0)
    # arm and take off
    await act.arm()
    assert await first(tel.subscribe_armed(), bool) is True
    await act.takeoff()
    await first(tel.subscribe_in_air(), bool)
    up = await first(tel.subscribe_position(), lambda p: p.relative_altitude_m > 2.8)
    await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD)
    r["takeoff_alt_m"] = up.relative_altitude_m
    await sim_sleep(2.0)
    settled = await first(tel.subscribe_position())
    assert settled.relative_altitude_m == pytest.approx(3.0, abs=0.3)
    # offboard velocity square: 0.8 m/s for 4 s of vehicle time per side
    await off.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 0.0))
    await off.start()
    assert await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.OFFBOARD) == FlightMode.OFFBOARD
    start = (await tel.position_velocity_ned()).position
    corners = []
    for vn, ve in ((0.8, 0.0), (0.0, 0.8), (-0.8, 0.0), (0.0, -0.8)):
        await off.set_velocity_ned(VelocityNedYaw(vn, ve, 0.0, 0.0))
        await sim_sleep(4.0)
        pv = await tel.position_velocity_ned()
        corners.append(pv)
        assert pv.velocity.north_m_s == pytest.approx(vn, abs=0.15)
        assert pv.velocity.east_m_s == pytest.approx(ve, abs=0.15)
        assert pv.position.down_m == pytest.approx(start.down_m, abs=0.3)
    # the square's sides: each ~ v * t (minus the time to turn)
    north_side = corners[0].position.north_m - start.north_m
    east_side = corners[1].position.east_m - corners[0].position.east_m
    r["square_sides_m"] = (north_side, east_side)
    assert 2.0 < north_side < 3.4
    assert 2.0 < east_side < 3.4
    await off.set_velocity_ned(VelocityNedYaw(0.0, 0.0, 0.0, 0.0))
    await sim_sleep(1.5)
    end = (await tel.position_velocity_ned()).position
    assert math.hypot(end.north_m - start.north_m, end.east_m - start.east_m) < 1.0
    # hold
    await act.hold()
    await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.HOLD)
    await sim_sleep(2.0)
    pv = await tel.position_velocity_ned()
    assert math.hypot(pv.velocity.north_m_s, pv.velocity.east_m_s) < 0.15
    # land; PX4 disarms by itself after landing (COM_DISARM_LAND)
    await act.land()
    await first(tel.subscribe_flight_mode(), lambda m: m == FlightMode.LAND)
    await first(tel.subscribe_in_air(), lambda a: a is False, timeout_s=40.0)
    await first(tel.subscribe_armed(), lambda a: a is False, timeout_s=20.0)
    r["landed"] = True


async def _mission(ports: list[int]) -> dict[int, dict[str, object]]:
    mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        for p in ports:
            await mav.add_any_connection(f"udpin://127.0.0.1:{p}")
        systems: dict[int, System] = {}
        for _ in range(200):
            for s in await mav.get_systems():
                if await s.has_autopilot():
                    systems[await s.get_system_id()] = s
            if len(systems) == 2:
                break
            await asyncio.sleep(0.05)
        assert sorted(systems) == [1, 2]
        report: dict[int, dict[str, object]] = {}
        await asyncio.gather(*(fly_one(systems[sid], sid, report) for sid in (1, 2)))
        return report
    finally:
        mav.destroy()


def test_mavsdk_flies_both_cobots() -> None:
    ports = [free_udp_port(), free_udp_port()]
    with SitlProcess(cobots=2, speed=SPEED, api_remote_ports=ports, gcs_link=False) as sitl:
        report = asyncio.run(asyncio.wait_for(_mission(ports), 180.0))
        stopped = sitl.stop()
    assert report[1]["landed"]
    assert report[2]["landed"]
    for v in stopped["vehicles"]:
        c = v["vehicle"]
        assert c.get("handler_error", 0) == 0
        assert c["setpoint_accepted"] > 20  # MAVSDK's offboard stream
        assert c.get("command_400", 0) >= 1
        assert c.get("command_22", 0) == 1
        assert c.get("command_21", 0) == 1
    assert stopped["world"]["hard_landings"] == 0


async def _arm_and_disarm(port: int) -> bool:
    """Connect MAVSDK to one Cobot and arm it; True if the vehicle accepted (then disarmed again)."""
    mav = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    try:
        await mav.add_any_connection(f"udpin://127.0.0.1:{port}")
        system = None
        for _ in range(200):
            for s in await mav.get_systems():
                if await s.has_autopilot():
                    system = s
            if system is not None:
                break
            await asyncio.sleep(0.05)
        assert system is not None, "MAVSDK never saw the (signed) vehicle"
        tel, act = TelemetryAsync(system), ActionAsync(system)
        await first(tel.subscribe_health(), lambda h: h.is_armable)
        try:
            await act.arm()
        except Exception:  # ActionError: no ack (our unsigned COMMAND_LONG was dropped)
            return False
        assert await first(tel.subscribe_armed(), bool) is True
        await act.disarm()
        return True
    finally:
        mav.destroy()


@pytest.mark.parametrize("open_api", [True, False], ids=["accept-unsigned api", "strict"])
def test_mavsdk_on_a_signed_sitl(tmp_path: Any, open_api: bool) -> None:
    """MAVSDK cannot sign: on a signed SITL it reads the (signed) telemetry either way, and its
    commands are obeyed only where ``--accept-unsigned api`` opens the API link (counted)."""
    key = tmp_path / "k.key"
    key.write_text(bytes(range(32)).hex())
    port = free_udp_port()
    extra = ["--key", str(key), *(["--accept-unsigned", "api"] if open_api else [])]
    with SitlProcess(cobots=1, speed=1.0, api_remote_ports=[port], gcs_link=False, extra_args=extra) as sitl:
        accepted = asyncio.run(asyncio.wait_for(_arm_and_disarm(port), 120.0))
        stopped = sitl.stop()
    s = stopped["vehicles"][0]["signing"]["cobot0-api"]
    assert s["signed_out"] > 100  # the vehicle signs what it sends; MAVSDK reads it unchecked
    assert accepted is open_api
    if open_api:
        assert s["unsigned_accepted"] > 5
        assert s["unsigned_rejected"] == 0
    else:
        assert s["unsigned_rejected"] > 5
        assert s["unsigned_accepted"] == 0
