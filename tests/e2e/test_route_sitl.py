"""End to end: the operator's ``route`` and ``go`` on the real SITL and companion, replanned on the
C_rr the companion learns (issue 15: "plan and go; the GCS replans when the learnt C_rr differs
from the assumed one").

The SITL and the companion as the demo starts them (lockstep, free ports, the demo's terrain, the
Sotra flank, whose ground is the configured C_rr 0.01), the operator a ``GcsSession`` in the test.
The pair docks; the operator plans 12 m along the pair's axis assuming C_rr 0.05, and ``go`` rolls
it. Checked: the pair ends within 0.5 m of the goal, the learnt C_rr is the ground's (0.01, not
the assumed 0.05), the learnt map file plans, and the disagreement replanned the route (a MISSION
event that names both values).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import pytest

from companion.airframe.loader import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.demo.launch import ROOT, SYSIDS, TERRAIN, start_children
from gcs.demo.processes import ChildProcesses
from gcs.fleet.events import Event, Kind
from gcs.fleet.names import config_name
from gcs.operator.commands import execute
from gcs.planner.replan import rolling_direction_ne
from shapeshifter.cli import main

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]
LEG_M = 12.0


def test_route_and_go_roll_the_leg_and_replan_on_the_learnt_ground(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = load_airframe("titan")
    session = open_gcs(cfg, GcsOptions(connect="udpin:127.0.0.1:0", terrain=TERRAIN, cobots=SYSIDS))
    children = ChildProcesses(log_dir=tmp_path / "logs", cwd=ROOT)
    events: list[Event] = []
    session.on_event.append(events.append)

    def config() -> str:
        with session.locked():
            comp = session.fleet.companion
            return config_name(comp.configuration) if comp is not None else "?"

    try:
        args = argparse.Namespace(world="titan", overrides=[], seed=3, wall_limit_s=600.0)
        start_children(children, args, session.link.local_address[1], tmp_path, 1200.0)
        assert session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0)
        assert session.wait_until(lambda f: config() == "SINGLE_FLIGHT", 30.0)
        assert session.command("arm", 1).accepted
        assert session.command("takeoff", 1, alt_m=3.0).accepted
        assert session.wait_until(lambda f: f.cobot(1).altitude_m > 2.7, 30.0)
        assert session.command("dock", base=2, top=1, imu=1).accepted
        assert session.wait_until(lambda f: config() == "DOCKED", 90.0), config()
        session.wait_until(lambda f: False, 1.0)  # 1 s of vehicle time: the pair settles
        with session.locked():
            here = session.fleet.cobot(1).p_world_ned_m
            e = rolling_direction_ne(session.fleet.cobot(2).q_ned_frd)
        goal = (here[0] + LEG_M * e[0], here[1] + LEG_M * e[1])
        planned = execute(session, "route", [goal[0], goal[1]], {"crr": 0.05, "terrain": TERRAIN})
        assert planned.accepted, planned
        assert "roll 0-12 m" in planned.reason, planned.reason
        rolled = execute(session, "go")  # returns once the pair is DOCKED again
        assert rolled.accepted, rolled
        assert config() == "DOCKED"
        with session.locked():
            end = session.fleet.cobot(1).p_world_ned_m
            points = list(session.fleet.ground.points)
        session.fleet.ground.write(tmp_path / "learnt.json")
    finally:
        children.stop_all()
        session.close()
    # the goal, to the rolling controller's stopping accuracy (the lead Cobot circles the axis
    # at h/4 = 0.04 m)
    assert math.dist((end[0], end[1]), goal) < 0.5, (end, goal)
    assert len(points) >= 5
    assert points[-1].crr == pytest.approx(cfg.pair.rolling_resistance, abs=0.005)
    replans = [ev.text for ev in events if ev.kind is Kind.MISSION and "replanned" in ev.text]
    assert replans, [ev.text for ev in events][-10:]
    assert "assumed 0.050" in replans[0]
    with capsys.disabled():
        print(f"\nroute: {planned.reason}\nfirst replan: {replans[0]}\nlast learnt: {points[-1]}")
        print(f"end {math.dist((end[0], end[1]), goal):.3f} m from the goal, {len(points)} estimates")
    # the learnt map plans (the planner's own CLI)
    capsys.readouterr()
    leg = [f"--from={here[0]},{here[1]}", f"--to={goal[0]},{goal[1]}"]  # "=": a point may start with "-"
    learnt_map = str(tmp_path / "learnt.json")
    assert main(["plan", "--terrain", TERRAIN, *leg, "--crr-map", learnt_map, "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["segments"][-1]["crr"] == pytest.approx(cfg.pair.rolling_resistance, abs=0.005)


def test_go_flies_a_leg_planned_over_soft_ground_and_docks_at_its_end(tmp_path: Path) -> None:
    """Assumed C_rr 0.3 for 20 m: the plan flies it (269 J with the undock and the dock at the goal,
    rolling 326 J); ``go`` undocks, flies both Cobots there, lands the base on the goal and docks."""
    cfg = load_airframe("titan")
    session = open_gcs(cfg, GcsOptions(connect="udpin:127.0.0.1:0", terrain=TERRAIN, cobots=SYSIDS))
    children = ChildProcesses(log_dir=tmp_path / "logs", cwd=ROOT)

    def config() -> str:
        with session.locked():
            comp = session.fleet.companion
            return config_name(comp.configuration) if comp is not None else "?"

    try:
        args = argparse.Namespace(world="titan", overrides=[], seed=3, wall_limit_s=900.0)
        start_children(children, args, session.link.local_address[1], tmp_path, 1200.0)
        assert session.wait_until(lambda f: f.t_vehicle_s > 0.5, math.inf, wall_timeout_s=240.0)
        assert session.wait_until(lambda f: config() == "SINGLE_FLIGHT", 30.0)
        assert session.command("arm", 1).accepted
        assert session.command("takeoff", 1, alt_m=3.0).accepted
        assert session.wait_until(lambda f: f.cobot(1).altitude_m > 2.7, 30.0)
        assert session.command("dock", base=2, top=1, imu=1).accepted
        assert session.wait_until(lambda f: config() == "DOCKED", 90.0), config()
        with session.locked():
            here = session.fleet.cobot(2).p_world_ned_m
        goal = (here[0] + 20.0, here[1])
        planned = execute(session, "route", [goal[0], goal[1]], {"crr": 0.3, "terrain": TERRAIN})
        assert planned.accepted, planned
        assert planned.reason.split(": ", 1)[1].startswith("fly 0-20 m"), planned.reason
        t0 = session.fleet.t_vehicle_s
        went = execute(session, "go")
        with session.locked():
            t_go = session.fleet.t_vehicle_s - t0
            end = session.fleet.cobot(2).p_world_ned_m
            docked = session.fleet.cobot(1).dock.docked and session.fleet.cobot(2).dock.docked
        final = config()
    finally:
        children.stop_all()
        session.close()
    print(f"\nroute: {planned.reason}\ngo: {went} in {t_go:.0f} s of vehicle time, "
          f"the pair {math.dist((end[0], end[1]), goal):.2f} m from the goal")  # fmt: skip
    assert went.accepted, went
    assert went.reason == "flew 20 m"
    assert final == "DOCKED"
    assert docked
    assert math.dist((end[0], end[1]), goal) < 1.0, (end, goal)
