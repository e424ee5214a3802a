"""``shapeshifter demo --mission gcs/missions/titan_crossing.toml``: a planned mission (issue 15).

The demo runs the shipped crossing as a subprocess (SITL on ``sotra-crossing``, companion, the GCS
in the demo's process; lockstep, free ports): the top docks onto the base, ``route`` plans 50 m
north on the operator's ground map, and ``go run=I`` carries out each run as a phase of its own.
Checked from ``mission_report.json``: the plan rolls, flies over the soft patch and rolls again,
each run is measured, the pair ends docked at the goal, and the plan costs less than rolling or
flying the whole leg (the planner's totals). Issue 15's goal, each run's measured energy (both
Cobots, the SITL's power model) within 15 % of the planner's, is not met yet: a strict xfail
(measured +50 % to +120 %, docs/planner.md), so that meeting it shows.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from gcs.demo.mission import go_run, load_demo_mission, phases

ROOT = Path(__file__).resolve().parents[2]
MISSION = ROOT / "gcs" / "missions" / "titan_crossing.toml"


def test_crossing_mission_plans_then_runs_each_run_as_a_phase() -> None:
    mission = load_demo_mission(MISSION)
    assert mission.terrain == "sotra-crossing"
    groups = phases(mission)
    assert [key for key, _ in groups] == ["dock", "plan", "run 1", "run 2", "run 3"]
    assert [go_run(s) for _, steps in groups for s in steps if go_run(s)] == [1, 2, 3]
    route = next(s for s in mission.steps if s.command == "route")
    assert Path(route.kwargs["crr_map"]).is_absolute()  # beside the mission file, whatever the cwd
    assert Path(route.kwargs["crr_map"]).exists()


@dataclass(frozen=True)
class Crossing:
    returncode: int
    output: str
    report: dict[str, Any]
    markdown: str


@pytest.fixture(scope="module")
def crossing(tmp_path_factory: pytest.TempPathFactory) -> Crossing:
    """The shipped crossing run once by ``shapeshifter demo --mission`` (the module's tests share it)."""
    d = tmp_path_factory.mktemp("crossing")
    out = d / "mission_out"
    proc = subprocess.run(
        [
            sys.executable, "-m", "shapeshifter.cli", "demo", "--mission", str(MISSION), "--out", str(out),
            "--no-progress", "--wall-limit-s", "800",
        ],
        check=False,
        cwd=d,  # the mission's ground map is found beside it, whatever the cwd
        capture_output=True,
        text=True,
        timeout=880,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    report = json.loads((out / "mission_report.json").read_text())
    for r in (report.get("route") or {}).get("runs", []):
        print(
            f"\nrun {r['run']} {r['mode']} {r['distance_m']:.1f} m: planned {r['planned_J']:.0f} J, "
            f"measured {r['measured_J']} J, off {r['error_fraction']}, {r['vehicle_s']} s vehicle "
            f"(planned {r['planned_s']:.0f} s)"
        )
    return Crossing(proc.returncode, proc.stdout[-3000:] + proc.stderr[-2000:], report,
                    (out / "mission_report.md").read_text())  # fmt: skip


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(900)
def test_crossing_demo_rolls_flies_the_patch_and_docks_again(crossing: Crossing) -> None:
    assert crossing.returncode == 0, crossing.output
    report = crossing.report
    assert report["summary"]["ok"]
    assert report["meta"]["terrain"] == "sotra-crossing"
    route = report["route"]
    assert route["modes"] == ["roll", "fly", "roll"]
    runs = route["runs"]
    assert [r["phase"] for r in runs] == ["run 1", "run 2", "run 3"]
    for r in runs:
        assert r["measured_J"] is not None, r
        assert r["measured_J"] > 0.0, r
        assert r["error_fraction"] is not None, r
        assert math.isfinite(r["error_fraction"]), r
    last = report["phases"][-1]
    assert all(c["docked_at_end"] for c in last["cobots"]), last["cobots"]  # docked again at the goal
    end_n = sum(c["end_ned_m"][0] for c in last["cobots"]) / len(last["cobots"])
    assert abs(end_n - 50.0) < 1.0, end_n
    assert route["saved_vs_always_roll_fraction"] > 0.0
    assert route["saved_vs_always_fly_fraction"] > 0.0
    assert "## Planned route" in crossing.markdown


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(900)
@pytest.mark.xfail(
    strict=True,
    reason="issue 15's goal not met: measured +50..+120 % per run (slow rolls and the SITL's "
    "dock/undock cost more than the planner prices them; docs/planner.md)",
)
def test_crossing_demo_meets_the_planned_energy_within_15_percent(crossing: Crossing) -> None:
    route = crossing.report["route"]
    for r in route["runs"]:
        assert r["error_fraction"] is not None, r
        assert abs(r["error_fraction"]) <= 0.15, r
    assert route["all_within_tolerance"]
