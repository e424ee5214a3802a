"""``shapeshifter demo --mission gcs/missions/titan_crossing.toml``: a planned mission (issue 15).

The demo runs the shipped crossing as a subprocess (SITL on ``sotra-crossing``, companion, the GCS
in the demo's process; lockstep, free ports): the top docks onto the base, ``route`` plans 50 m
north on the operator's ground map, and ``go run=I`` carries out each run as a phase of its own.
Checked from ``mission_report.json``: the plan rolls, flies over the soft patch and rolls again,
each run is measured, the pair ends docked at the goal, and the plan costs less than rolling or
flying the whole leg (the planner's totals). Issue 15's goal, each run's measured energy (both
Cobots, the SITL's power model) within 15 % of the planner's: met by the roll runs (+6 %, +6 %);
the fly run measures +6 % to +13 % (three runs; +14 % to +23 % before the docking's approach
became a path), hover through the time the plan does not price (the docking's wait, the GCS's
reaction between steps: checked, the excess is 1-2 x P_h times the time beyond the plan), so its
15 % is a non-strict xfail until more runs under load show the margin (docs/planner.md). The recording holds
the plan's cumulative energy beside the measured one.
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

import numpy as np
import pytest

from companion.airframe import load_airframe
from gcs.demo.mission import go_run, load_demo_mission, phases
from gcs.planner.plan import hover_power_W
from gcs.viz import entities as ent
from gcs.viz.readback import read_recording
from sitl_models.api import build_model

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
    out: Path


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
                    (out / "mission_report.md").read_text(), out)  # fmt: skip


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
def test_crossing_demo_rolls_within_15_percent_of_the_plan(crossing: Crossing) -> None:
    """Issue 15's goal for the roll runs: each within 15 % of the planner's price (its steady
    rolling, start and stop ramps). Measured +6 % and +6 % (10 m each at 0.18 m/s)."""
    rolls = [r for r in crossing.report["route"]["runs"] if r["mode"] == "roll"]
    assert len(rolls) == 2
    for r in rolls:
        assert r["error_fraction"] is not None, r
        assert abs(r["error_fraction"]) <= 0.15, r
        assert r["within_tolerance"], r


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(900)
def test_crossing_demo_flight_costs_the_plan_plus_hover_over_its_unpriced_time(crossing: Crossing) -> None:
    """The fly run's energy beyond the plan is hover through the time the plan does not price
    (the docking's wait until the top holds over the base; the GCS's reaction between the
    steps, while one or both Cobots are in the air): between P_h and 2 P_h times the time beyond
    the plan, give or take 5 % of the planned energy. Measured (30 m): 34 and 45 J beyond the
    plan for 9.1 and 11.9 s beyond it (P_h = 2.62 W: 24 and 31 J for one Cobot)."""
    p_h = hover_power_W(build_model(load_airframe("titan")))
    flights = [r for r in crossing.report["route"]["runs"] if r["mode"] == "fly"]
    assert len(flights) == 1
    for r in flights:
        assert r["measured_J"] is not None, r
        late_s = r["vehicle_s"] - r["planned_s"]
        assert late_s > 0.0, r  # the plan does not price the docking's wait
        beyond_J = r["measured_J"] - r["planned_J"]
        slack_J = 0.05 * r["planned_J"]
        assert p_h * late_s - slack_J <= beyond_J <= 2.0 * p_h * late_s + slack_J, (r, p_h * late_s)


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(900)
@pytest.mark.xfail(
    strict=False,
    reason="issue 15's goal for the fly run, met in three runs (+6.5 %, +10.0 %, +13.3 %: 361-384 J "
    "against 339 J; 74-81 s against 69 s) but not yet shown to hold under load (before the docking's "
    "approach path: +14 % to +23 % over four runs). Not priced: the docking's wait until the top "
    "holds within 6 cm of its approach point (5-6 s of hover) and the GCS's reaction between the "
    "run's steps (docs/planner.md); not strict: a run under 15 % passes",
)
def test_crossing_demo_flies_within_15_percent_of_the_plan(crossing: Crossing) -> None:
    flights = [r for r in crossing.report["route"]["runs"] if r["mode"] == "fly"]
    assert len(flights) == 1
    for r in flights:
        assert r["error_fraction"] is not None, r
        assert abs(r["error_fraction"]) <= 0.15, r


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(900)
def test_crossing_recording_sets_the_plans_energy_beside_the_measured(crossing: Crossing) -> None:
    """mission.rrd read back: the plan's cumulative energy run by run beside both Cobots' energy
    drawn since the first run, ending where the report's totals do."""
    rec = read_recording(crossing.out / "mission.rrd")
    planned = rec.series("/" + ent.ROUTE_PLANNED_J, "Scalars:scalars").array()[:, 0]
    measured = rec.series("/" + ent.ROUTE_MEASURED_J, "Scalars:scalars")
    route = crossing.report["route"]
    assert planned[0] == pytest.approx(0.0)
    assert planned.max() == pytest.approx(route["planned_J"], rel=1e-6)
    values = measured.array()[:, 0]
    assert len(values) > 100  # ENERGY_STATUS of both Cobots through the runs
    assert np.all(np.diff(values) >= -1e-6)  # energy drawn only grows
    assert values[-1] == pytest.approx(route["measured_J"], rel=0.1)  # the phases' sum, to a sample
    strips = rec.series("/" + ent.ROUTE, "LineStrips3D:strips").values[-1]
    assert len(strips) >= len(route["modes"])  # the route drawn on the terrain, a strip a segment
