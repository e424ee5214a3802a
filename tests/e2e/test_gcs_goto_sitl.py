"""`goto` against the real Python SITL running 4x faster than real time, with PX4's default
offboard-loss timeout (COM_OF_LOSS_T = 1 s of vehicle time): the GCS stalls twice for 0.6 s of
wall time (2.4 s of vehicle time) on the way, and the Cobot still gets there without a failsafe.

An offboard `goto` (a setpoint stream on the GCS's wall clock) fails here: the stall starves the
stream, the commander falls back to Hold short of the target. A MAV_CMD_DO_REPOSITION is one
command that the vehicle flies on its own clock.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from chain import Chain

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.fleet.events import Event, Kind
from gcs.fleet.fleet import Fleet
from gcs.session.session import GcsSession
from mavlink_dialect.generated import shapeshifter as mavlink

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
CFG = load_airframe("titan")
TARGET = (6.0, 0.0, -3.0)


@pytest.fixture
def flying(tmp_path: Path) -> Iterator[tuple[GcsSession, list[Event]]]:
    session = open_gcs(CFG, GcsOptions(connect="udpin:127.0.0.1:0", tlog=tmp_path / "goto.tlog"))
    events: list[Event] = []
    session.on_event.append(events.append)
    chain = Chain(tmp_path)
    try:
        chain.sitl(1, lockstep=False, speed=4.0, gcs_remote_port=session.link.local_address[1])
        assert session.wait_for_cobots((1,), timeout_s=120.0)
        assert session.wait_until(lambda f: f.cobot(1).t_vehicle_s > 1.0, 10.0, wall_timeout_s=120.0)
        for _ in range(5):
            if session.command("arm", 1).accepted:
                break
            time.sleep(0.5)
        assert session.command("takeoff", 1, alt_m=3.0).accepted
        assert session.wait_until(lambda f: f.cobot(1).altitude_m > 2.7, 30.0)
        yield session, events
    finally:
        chain.close()
        session.close()


def test_goto_survives_gcs_stalls_at_4x_with_the_default_offboard_timeout(
    flying: tuple[GcsSession, list[Event]],
) -> None:
    session, events = flying
    n_events = len(events)
    res = session.command("goto", 1, *TARGET)
    assert res.accepted, res
    for _ in range(2):  # the GCS stalls: nothing is received or sent for 0.6 s of wall time
        assert session.wait_until(lambda f: False, 1.0) is False  # 1 s of vehicle time in flight
        with session.locked():
            time.sleep(0.6)

    def there(f: Fleet) -> bool:
        t = f.cobot(1)
        n, e, _ = t.p_world_ned_m
        return abs(n - TARGET[0]) < 0.3 and abs(e - TARGET[1]) < 0.3 and t.speed_m_s < 0.2

    assert session.wait_until(there, 40.0), session.fleet.cobot(1).p_world_ned_m
    with session.locked():
        track = session.fleet.cobot(1)
        assert track.mode == "AUTO.LOITER"
        assert abs(-track.p_world_ned_m[2] - 3.0) < 0.3
    failsafes = [e.text for e in events[n_events:] if e.kind is Kind.FAILSAFE]
    assert failsafes == []
    assert session.streams() == []  # nothing streamed from the GCS
    assert session.wait_until(lambda f: 1 not in f.goals.active, 5.0)  # within 0.5 m, < 0.3 m/s
    progress = [e.text for e in events[n_events:] if e.kind is Kind.PROGRESS]
    assert progress[-1].startswith(f"goto: arrived at N {TARGET[0]:.1f} E {TARGET[1]:.1f}"), progress


def test_orbit_from_the_console_is_flown_as_px4s(flying: tuple[GcsSession, list[Event]]) -> None:
    """`orbit 1 radius_m=3 velocity_m_s=1 north_m=5 east_m=0`: MAV_CMD_DO_ORBIT, flown by the
    SITL as PX4's orbit (POSCTL.ORBIT, on the circle, clockwise at 1 m/s) on vehicle time; a speed
    too high for the radius is DENIED by the vehicle with its limit, a far centre refused locally;
    a new radius without a centre keeps the orbit's centre."""
    session, _events = flying
    far = session.command("orbit", 1, radius_m=3.0, north_m=2000.0, east_m=0.0)
    assert not far.accepted
    assert "beyond the 1000 m goto limit" in far.reason
    fast = session.command("orbit", 1, radius_m=3.0, velocity_m_s=5.0, north_m=5.0, east_m=0.0)
    assert fast.result == mavlink.MAV_RESULT_DENIED, fast
    assert "too fast for a 3 m radius" in fast.reason
    res = session.command("orbit", 1, radius_m=3.0, velocity_m_s=1.0, north_m=5.0, east_m=0.0)
    assert res.accepted, res
    track: list[tuple[float, float, float, float, str]] = []

    def record(f: Fleet) -> bool:
        t = f.cobot(1)
        n, e, d = t.p_world_ned_m
        if not track or track[-1][0] != t.t_vehicle_s:
            track.append((t.t_vehicle_s, n, e, d, t.mode))
        return False

    session.wait_until(record, 35.0)  # the approach and more than one turn (2 pi 3 m / 1 m/s = 19 s)
    assert track[-1][4] == "POSCTL.ORBIT"
    on = [i for i, (_, n, e, _, _) in enumerate(track) if abs(math.hypot(n - 5.0, e) - 3.0) < 0.2]
    assert on, "never reached the circle"
    circling = track[on[0] :]
    radius_err = max(abs(math.hypot(n - 5.0, e) - 3.0) for _, n, e, _, _ in circling[len(circling) // 4 :])
    angles = [math.atan2(e, n - 5.0) for _, n, e, _, _ in circling]
    swept = sum((b - a + math.pi) % (2 * math.pi) - math.pi for a, b in itertools.pairwise(angles))
    speed = swept * 3.0 / (circling[-1][0] - circling[0][0])
    print(f"console orbit: radius err {radius_err:.2f} m, {math.degrees(swept):.0f} deg, {speed:.2f} m/s")
    assert swept > 1.2 * math.pi  # clockwise (north -> east)
    assert radius_err < 0.4
    assert speed == pytest.approx(1.0, abs=0.2)
    smaller = session.command("orbit", 1, 2.0)  # no centre (INT32_MAX): the orbit's own is kept
    assert smaller.accepted, smaller

    def on_2_m(f: Fleet) -> bool:
        n, e, _ = f.cobot(1).p_world_ned_m
        return abs(math.hypot(n - 5.0, e) - 2.0) < 0.15

    assert session.wait_until(on_2_m, 20.0), session.fleet.cobot(1).p_world_ned_m
    assert session.command("hold", 1).accepted
    assert session.wait_until(lambda f: f.cobot(1).mode == "AUTO.LOITER", 5.0)
