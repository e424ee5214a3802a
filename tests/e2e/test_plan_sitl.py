"""A QGroundControl plan through the whole chain: the SITL (lockstep, two Cobots), the companion
(lockstep) and an in-process GCS session on free ports. The example plan goes up to Cobot 1
through the companion, comes back by download equal item by item (mission, fence, rally), Cobot 2
holds nothing of it (also across a lossy GCS link); then the plan is flown to completion in
AUTO.MISSION (every item reached)."""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from chain import ROOT, Chain, free_ports

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.operator.mission_file import parse_mission, run_mission
from gcs.operator.plan_commands import download_plan
from gcs.plan.items import FENCE, MISSION, RALLY
from gcs.plan.plan_file import load_plan
from gcs.session import mission_protocol as protocol
from gcs.session.session import GcsSession
from sitl_models.netem.proxy import NetemProxy
from sitl_models.netem.settings import NetemSettings

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
EXAMPLE = ROOT / "gcs" / "missions" / "home_base_square.plan"
CFG = load_airframe("titan")


@contextlib.contextmanager
def _chain(
    d: Path, netem: NetemSettings | None = None, lockstep: bool = True, speed: float = 1.0
) -> Iterator[tuple[GcsSession, NetemProxy | None]]:
    """SITL + companion (lockstep, or both in real time) + a GCS session; with ``netem`` a
    fault-injection proxy on the companion's GCS link (both directions); ``speed`` the SITL's
    (0: lockstep as fast as the companion answers)."""
    gcs_port, c0, c1 = free_ports(3)
    proxy = NetemProxy(("127.0.0.1", gcs_port), netem).start() if netem is not None else None
    companion_gcs = proxy.address[1] if proxy is not None else gcs_port
    with Chain(d) as chain:
        try:
            chain.companion((c0, c1), companion_gcs, lockstep=lockstep)
            sitl = chain.sitl(api_remote_ports=[c0, c1], lockstep=lockstep, speed=speed)
            options = GcsOptions(connect=f"udpin:127.0.0.1:{gcs_port}", save_rrd=d / "plan.rrd")
            session = open_gcs(CFG, options)
            try:
                assert session.wait_for_cobots((1, 2), timeout_s=90.0), "".join(sitl.stderr_lines)[-2000:]
                # Running, not only started: a SITL whose compiled kernels are not cached yet (a
                # fresh checkout) sends its first heartbeats, then compiles before its first tick.
                assert session.wait_until(lambda f: f.t_vehicle_s > 2.0, math.inf, wall_timeout_s=600.0)
                yield session, proxy
            finally:
                session.close()
        finally:
            if proxy is not None:
                proxy.stop()


@pytest.fixture(scope="module")
def chain(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[GcsSession, Path]]:
    d = tmp_path_factory.mktemp("plan_sitl")
    with _chain(d) as (session, _proxy):
        yield session, d


def _round_trip(session: GcsSession) -> None:
    plan = load_plan(EXAMPLE)
    res = session.command("plan", "upload", str(EXAMPLE), "1")
    assert res.accepted, res
    back = download_plan(session, 1)
    for part in (MISSION, FENCE, RALLY):
        sent, got = plan.items(part), back.items(part)
        assert len(got) == len(sent), part
        for i, (a, b) in enumerate(zip(sent, got, strict=True)):
            assert a.same_as(b), (part, i, a, b)


def test_a_plan_goes_up_through_the_companion_and_comes_back_equal(chain: tuple[GcsSession, Path]) -> None:
    session, d = chain
    _round_trip(session)
    assert protocol.download(session, 2, MISSION) == ()  # the other Cobot holds nothing of it
    out = d / "back.plan"
    assert session.command("plan", "download", "1", str(out)).accepted
    assert len(load_plan(out).mission) == len(load_plan(EXAMPLE).mission)


def test_the_plan_is_flown_to_completion_in_auto_mission(chain: tuple[GcsSession, Path]) -> None:
    """Take off, DO_CHANGE_SPEED, four waypoints, land: every item reached in order
    (MISSION_ITEM_REACHED), on vehicle time, and the Cobot lands where the plan ends."""
    session, _d = chain
    mission = parse_mission(
        f"""
[mission]
name = "square"
timeout_s = 30

[[step]]
command = "arm"
args = [1]
until = "armed(1)"
retry_s = 0.5

[[step]]
plan = "{EXAMPLE}"
args = [1]
until = "mission_done(1)"
timeout_s = 240

[[step]]
until = "landed(1)"
""",
        "square.toml",
    )
    result = run_mission(session, mission)
    assert result.ok, [s.line() for s in result.steps]
    with session.locked():
        progress = session.fleet.missions.get(1)
        assert progress.reached == list(range(7))
        t = session.fleet.cobot(1)
        north, east, _down = t.p_world_ned_m
    assert abs(north) < 0.6  # the plan lands at the Home-base (0, 0)
    assert abs(east) < 0.6


def test_a_lossy_gcs_link_costs_retries_not_the_plan(tmp_path: Path) -> None:
    """5 % of the datagrams lost each way between the companion and the GCS, 20 +- 10 ms, the
    SITL in lockstep as fast as the companion answers (several times real time): the lost
    requests, items and acks are sent again (the GCS after 1.5 s, the vehicle after 0.25 s, both
    on the vehicle's clock, so the vehicle's 5 s protocol timeout never falls between two of the
    GCS's resends) and the plan still comes back equal. (At 15 % it failed 2 whole-suite runs of
    3, passing 5 of 5 alone: requests for an item lost for longer than the vehicle's 5 s end the
    transfer, and the vehicle then ignores them, as PX4 does; on a busy machine the GCS in this
    process also falls behind the lockstep vehicles.)"""
    lossy = NetemSettings(drop_pct=5.0, delay_ms=20.0, jitter_ms=10.0, seed=7)
    with _chain(tmp_path, lossy, lockstep=True, speed=0.0) as (session, proxy):
        w0, v0 = time.monotonic(), session.fleet.t_vehicle_s
        _round_trip(session)
        _round_trip(session)
        factor = (session.fleet.t_vehicle_s - v0) / (time.monotonic() - w0)
        print(f"two round trips at {factor:.1f} x real time")
        assert proxy is not None
        dropped = sum(c.dropped for c in proxy.counters.values())
        assert dropped > 0
