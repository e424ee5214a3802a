"""Docking failure branches in the real SITL world: the SITL and the companion as the demo starts
them (``gcs.demo.launch.start_children``: lockstep, free ports, the demo's terrain), the operator a
``GcsSession`` in the test that uses the operator's commands. What is asserted is what the
operator receives (the COMMAND_ACK result, the companion's STATUSTEXT reason) and where the pair
ends (SHAPESHIFTER_CONFIGURATION), plus the top back in AUTO.LOITER after an abort.

* the base is not landed (it flies): docking refused;
* the top cannot reach the approach point (the operator set its MPC_XY_VEL_MAX to 0);
* the PEMs do not latch: a misalignment (``--set cobot.pem.funnel_yaw_tolerance_deg=0.01``, far
  below the yaw the top holds over the base);
* the base's link is cut (a ``sitl_models.netem`` proxy on it) while the top flies to the base.

The table of every branch: docs/reliability.md ("Docking and undocking failures").
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import pytest

from companion.airframe.loader import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.demo.launch import ROOT, SYSIDS, TERRAIN, start_children
from gcs.demo.processes import ChildProcesses
from gcs.fleet.fleet import Fleet
from gcs.fleet.names import config_name
from gcs.operator.mission_file import parse_mission, run_mission
from gcs.session.session import GcsSession
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.netem import NetemProxy

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(600)]
COMPANION = 191

TAKEOFF = """
[[step]]
until = "heard(1) and heard(2) and config() == 'SINGLE_FLIGHT'"
timeout_s = 30
{steps}
"""
UP = """
[[step]]
command = "arm"
args = [{s}]
until = "armed({s})"
timeout_s = 5
retry_s = 0.5
[[step]]
command = "takeoff"
args = [{s}]
kwargs = {{ alt_m = 3.0 }}
until = "alt({s}) > 2.7"
timeout_s = 30
"""


class Pair:
    """The SITL + companion (children of this test) and the operator's session."""

    def __init__(self, tmp: Path, overrides: Sequence[str] = (), proxy_base: bool = False) -> None:
        cfg = load_airframe("titan", list(overrides))
        self.session: GcsSession = open_gcs(
            cfg, GcsOptions(connect="udpin:127.0.0.1:0", terrain=TERRAIN, cobots=SYSIDS)
        )
        self.children = ChildProcesses(log_dir=tmp / "logs", cwd=ROOT)
        self.proxy: NetemProxy | None = None
        via: Callable[[list[int]], list[int]] | None = None
        if proxy_base:

            def via(ports: list[int]) -> list[int]:
                self.proxy = NetemProxy(("127.0.0.1", ports[1])).start()
                return [ports[0], self.proxy.address[1]]

        args = argparse.Namespace(world="titan", overrides=list(overrides), seed=3, wall_limit_s=480.0)
        try:
            start_children(self.children, args, self.session.link.local_address[1], tmp, 1200.0, via=via)
            assert self.wait(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_s=240.0), "SITL clock"
        except BaseException:
            self.close()
            raise

    def wait(self, cond: Callable[[Fleet], bool], vehicle_s: float, wall_s: float = 300.0) -> bool:
        return self.session.wait_until(cond, vehicle_s, wall_timeout_s=wall_s)

    def fly(self, *sysids: int) -> None:
        steps = "".join(UP.format(s=s) for s in sysids)
        res = run_mission(self.session, parse_mission(TAKEOFF.format(steps=steps)))
        assert res.ok, [r.line() for r in res.steps]

    def said(self) -> list[tuple[int, str]]:
        """The companion's STATUSTEXTs (severity, text)."""
        with self.session.locked():
            return [(sev, t) for (_w, s, sev, t) in self.session.fleet.texts if s == COMPANION]

    def config(self) -> str:
        with self.session.locked():
            comp = self.session.fleet.companion
            return config_name(comp.configuration) if comp is not None else "?"

    def mode(self, sysid: int) -> str:
        with self.session.locked():
            return str(self.session.fleet.cobot(sysid).mode)

    def dock(self) -> int:
        res = self.session.command("dock", base=2, top=1, imu=1)
        return int(res.result)

    def failed(self, reason: str, vehicle_s: float) -> None:
        """The companion says ``reason`` (ERROR) and the pair is SINGLE_FLIGHT again."""
        ok = self.wait(lambda f: any(reason in t for t in (x[3] for x in f.texts)), vehicle_s)
        assert ok, self.said()[-6:]
        assert (d.MAV_SEVERITY_ERROR, reason) in [(s, t) for s, t in self.said() if reason in t]
        assert self.wait(lambda f: self.config() == "SINGLE_FLIGHT", 5.0)
        assert any(f"DOCKING -> SINGLE_FLIGHT: {reason}" in t for _s, t in self.said())

    def close(self) -> None:
        self.children.stop_all()
        self.session.close()
        if self.proxy is not None:
            self.proxy.stop()


@pytest.fixture
def make(tmp_path: Path) -> Iterator[Callable[..., Pair]]:
    made: list[Pair] = []

    def factory(**kw: object) -> Pair:
        made.append(Pair(tmp_path, **kw))  # type: ignore[arg-type]
        return made[-1]

    yield factory
    for p in made:
        p.close()


def test_dock_refused_while_the_base_flies(make: Callable[..., Pair]) -> None:
    pair = make()
    pair.fly(1, 2)
    assert pair.dock() == d.MAV_RESULT_TEMPORARILY_REJECTED
    reason = "dock refused: base Cobot 2 must be landed and disarmed, land it first"
    assert pair.wait(lambda f: any(reason in x[3] for x in f.texts), 2.0), pair.said()[-3:]
    assert pair.config() == "SINGLE_FLIGHT"


def test_top_that_cannot_reach_the_approach_point(make: Callable[..., Pair]) -> None:
    pair = make()
    pair.fly(1)
    s = pair.session
    s.send(s.codec.param_set_encode(1, 1, b"MPC_XY_VEL_MAX", 0.0, d.MAV_PARAM_TYPE_REAL32), 1)
    assert pair.dock() == d.MAV_RESULT_ACCEPTED
    pair.failed("docking failed: Cobot 1 not over the base after 40 s", 70.0)
    assert pair.wait(lambda f: self_mode(pair, 1) == "AUTO.LOITER", 5.0), pair.mode(1)


def test_pems_that_do_not_latch(make: Callable[..., Pair]) -> None:
    pair = make(overrides=["cobot.pem.funnel_yaw_tolerance_deg=0.01"])
    pair.fly(1)
    assert pair.dock() == d.MAV_RESULT_ACCEPTED
    pair.failed("docking failed: no latch (PEMs did not hold); abort and retry", 90.0)
    assert pair.wait(lambda f: self_mode(pair, 1) == "AUTO.LOITER", 5.0), pair.mode(1)
    # It lifted off the face before the end (touched without a latch: it says so), so it is still
    # armed in the air, and the base turns back onto its feet.
    assert any("touched the base without a latch; lifting off" in t for _s, t in pair.said())
    assert pair.wait(lambda f: not f.cobot(2).dock.dock_pose, 10.0), pair.said()[-4:]
    with pair.session.locked():
        top = pair.session.fleet.cobot(1)
        assert not top.dock.docked
        assert not top.dock.contact[0]
        assert top.armed


def test_base_link_cut_while_docking(make: Callable[..., Pair]) -> None:
    pair = make(proxy_base=True)
    pair.fly(1)
    assert pair.dock() == d.MAV_RESULT_ACCEPTED
    assert pair.wait(lambda f: self_mode(pair, 1) == "OFFBOARD", 20.0), pair.said()[-4:]
    assert pair.proxy is not None
    pair.proxy.cut(600.0, "both")
    pair.failed("docking failed: pem_engage_base refused (no answer after retries)", 60.0)
    assert pair.wait(lambda f: self_mode(pair, 1) == "AUTO.LOITER", 5.0), pair.mode(1)


def self_mode(pair: Pair, sysid: int) -> str:
    """The Cobot's PX4 mode as the GCS last heard it (called under the session's lock)."""
    return str(pair.session.fleet.cobots[sysid].mode) if sysid in pair.session.fleet.cobots else "?"
