"""The roll-or-fly planner (gcs/planner): heat-map agreement, transitions, time budget, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from companion.airframe.loader import load_airframe
from companion.control.roll_supervisor import RollLimits
from companion.pair import procedures
from gcs.planner.plan import DockingParams, FlightParams, PlanError, RollRamp, plan_route, transition_costs
from gcs.planner.route import EDGE_M, RouteSegment, split_route
from shapeshifter.cli import main
from sitl_models import api, terrain
from sitl_models.energy.model import EnergyModel, build_model
from sitl_models.energy.sweep import heatmap
from sitl_models.ground import CrrField, CrrPatch, uniform_field
from sitl_models.terrain import FlatTerrain, SlopeTerrain

SLOPES_DEG = np.array([-5.0, -2.0, 0.0, 1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0])
CRRS = np.array([0.005, 0.01, 0.05, 0.1, 0.2, 0.3])  # the paper's 0.01..0.2 and beyond


@pytest.fixture(scope="module")
def model() -> EnergyModel:
    return build_model(load_airframe("titan"))


def _leg(slope_deg: float, crr: float, max_segment_m: float = 100.0) -> list[RouteSegment]:
    ground = uniform_field(crr)
    return split_route(
        SlopeTerrain(slope_deg), ground, (0.0, 0.0), (1000.0, 0.0), max_segment_m=max_segment_m
    )


def test_uniform_ground_chooses_as_the_heat_map(model: EnergyModel) -> None:
    hm = heatmap(model, SLOPES_DEG, CRRS)
    diff = hm.diff_m
    scale = np.maximum(np.abs(hm.roll_range_m), hm.fly_range_m[None, :])
    checked = 0
    for i, crr in enumerate(CRRS):
        for j, slope in enumerate(SLOPES_DEG):
            segs = _leg(float(slope), float(crr), max_segment_m=250.0)
            assert len(segs) == 4
            assert all(abs(s.slope_deg - slope) < 1e-9 for s in segs)
            expected = "fly" if np.isnan(hm.roll_range_m[i, j]) or diff[i, j] < 0 else "roll"
            if np.isfinite(diff[i, j]) and abs(diff[i, j]) < 1e-3 * scale[i, j]:
                continue  # on the transition line: either is right
            free = plan_route(model, segs, start_mode=None)
            assert {s.mode for s in free.segments} == {expected}, (slope, crr)
            assert free.total_energy_J == pytest.approx(min(free.always_roll_J, free.always_fly_J))
            checked += 1
    assert checked >= 0.9 * SLOPES_DEG.size * CRRS.size
    # Both answers occur over the grid (the test is not vacuous).
    assert np.any(diff > 0)
    assert np.any((diff < 0) | np.isnan(hm.roll_range_m))


def test_always_fly_counts_the_undock_and_the_dock_at_the_goal(model: EnergyModel) -> None:
    segs = _leg(10.0, 0.2)
    undock, dock = transition_costs(model)
    p = plan_route(model, segs, start_mode="roll")
    assert {s.mode for s in p.segments} == {"fly"}
    assert [(i, t.kind) for i, t in p.transitions] == [(0, "undock"), (len(segs), "dock")]
    moving = sum(s.energy_J for s in p.segments)
    assert p.total_energy_J == pytest.approx(moving + undock.energy_J + dock.energy_J)
    assert p.always_fly_J == pytest.approx(p.total_energy_J)
    assert undock.energy_J > 0
    assert undock.time_s > 0


def _patch_plan(model: EnergyModel, radius_m: float) -> tuple[list[RouteSegment], list[str]]:
    ground = CrrField(0.01, (CrrPatch(500.0, 0.0, radius_m, 0.3),))
    segs = split_route(FlatTerrain(), ground, (0.0, 0.0), (1000.0, 0.0))
    return segs, [s.mode for s in plan_route(model, segs).segments]


def test_segments_end_at_the_edges_of_a_patch() -> None:
    """A patch of radius 12 m at 25 m north, the leg sampled from 0.5 m every 5 m: its edges at
    13 and 37 m fall between samples, and the segments end there (to EDGE_M), not at a sample."""
    ground = CrrField(0.02, (CrrPatch(25.0, 0.0, 12.0, 0.25),))
    segs = split_route(FlatTerrain(), ground, (0.5, 0.0), (50.0, 0.0))
    assert [round(s.crr, 3) for s in segs] == [0.02, 0.25, 0.02]
    assert abs(segs[0].end_ne[0] - 13.0) <= EDGE_M
    assert abs(segs[1].end_ne[0] - 37.0) <= EDGE_M
    assert sum(s.distance_m for s in segs) == pytest.approx(49.5)
    narrow = split_route(
        FlatTerrain(), CrrField(0.02, (CrrPatch(12.0, 0.0, 1.0, 0.3),)), (0.0, 0.0), (20.0, 0.0)
    )
    assert [round(s.crr, 3) for s in narrow] == [0.02, 0.3, 0.02]  # inside one 5 m step
    assert narrow[1].distance_m == pytest.approx(2.0, abs=2 * EDGE_M)


def test_a_roll_run_pays_its_start_and_stop_ramps(model: EnergyModel) -> None:
    segs = _leg(0.0, 0.02)
    p = plan_route(model, segs, start_mode="roll")
    assert [(i, t.kind) for i, t in p.transitions] == [(0, "start"), (len(segs), "stop")]
    moving = sum(s.energy_J for s in p.segments)
    ramps = sum(t.energy_J for _, t in p.transitions)
    assert 0.0 < ramps < 0.1 * moving
    assert p.total_energy_J == pytest.approx(moving + ramps)
    alone = plan_route(model, segs, start_mode=None)  # the leg alone: no ramps at its ends
    assert alone.transitions == []
    assert alone.total_energy_J == pytest.approx(moving)


def test_short_switch_not_taken_when_transitions_cost_more(model: EnergyModel) -> None:
    segs, modes = _patch_plan(model, 4.0)
    soft = [s for s in segs if s.crr > 0.2]
    assert soft, "the patch must be its own segment"
    for s in soft:  # taken alone, flying the patch costs less than rolling it ...
        alone = plan_route(model, [s], start_mode=None)
        assert alone.segments[0].mode == "fly"
    assert set(modes) == {"roll"}  # ... but not with a dock and an undock around it


def test_long_soft_patch_is_flown(model: EnergyModel) -> None:
    segs, modes = _patch_plan(model, 150.0)
    for s, m in zip(segs, modes, strict=True):
        assert m == ("fly" if s.crr > 0.2 else "roll"), s
    assert modes.count("fly") >= 3
    assert modes[0] == modes[-1] == "roll"


def test_max_time_is_met_at_least_energy(model: EnergyModel) -> None:
    segs = _leg(2.0, 0.05)
    free = plan_route(model, segs)
    budget = 0.5 * free.total_time_s
    fast = plan_route(model, segs, max_time_s=budget)
    assert fast.total_time_s <= budget
    assert fast.total_energy_J > free.total_energy_J
    assert fast.time_price_J_s > 0
    assert free.time_price_J_s == 0
    with pytest.raises(PlanError, match="out of reach"):
        plan_route(model, segs, max_time_s=1.0)


def test_cli_json(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    ground = CrrField(0.02, (CrrPatch(500.0, 0.0, 150.0, 0.3),))
    path = tmp_path / "ground.json"
    path.write_text(ground.to_json())
    args = ["plan", "--terrain", "flat", "--from", "0,0", "--to", "1000,0", "--crr-map", str(path), "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    seg = out["segments"][0]
    assert set(seg) == {
        "start_ne",
        "end_ne",
        "mode",
        "speed_m_s",
        "distance_m",
        "slope_deg",
        "crr",
        "energy_J",
        "time_s",
    }
    assert {s["mode"] for s in out["segments"]} == {"roll", "fly"}
    total = sum(s["energy_J"] for s in out["segments"]) + sum(t["energy_J"] for t in out["transitions"])
    assert out["total_energy_J"] == pytest.approx(total)
    assert out["total_energy_J"] < min(out["always_roll_J"], out["always_fly_J"])
    assert sum(s["distance_m"] for s in out["segments"]) == pytest.approx(1000.0)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--terrain", "moon", "--from", "0,0", "--to", "10,0"], "unknown terrain 'moon'"),
        (["--terrain", "flat", "--from", "5,5", "--to", "5,5"], "same point"),
        (["--terrain", "flat", "--from", "0,0", "--to", "10,0", "--crr", "nan"], "--crr must be finite"),
        (
            ["--terrain", "slope", "--slope-deg", "nan", "--from", "0,0", "--to", "10,0"],
            "--slope-deg must be finite",
        ),
        (["--terrain", "flat", "--from", "0,0", "--to", "10,0", "--max-time", "nan"], "--max-time"),
        (
            ["--terrain", "flat", "--from", "0,0", "--to", "10,0", "--crr-map", "/nonexistent/g.json"],
            "cannot read",
        ),
    ],
)
def test_bad_input_is_refused(capsys: pytest.CaptureFixture[str], extra: list[str], message: str) -> None:
    assert main(["plan", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("shapeshifter plan: ")
    assert message in err


def test_bad_crr_map_and_nan_point(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    assert main(["plan", "--terrain", "flat", "--from", "0,0", "--to", "10,0", "--crr-map", str(bad)]) == 2
    assert "not JSON" in capsys.readouterr().err
    bad.write_text(
        json.dumps(
            {"background_crr": 0.02, "patches": [{"north_m": 1, "east_m": 0, "radius_m": 5, "crr": 7}]}
        )
    )
    assert main(["plan", "--terrain", "flat", "--from", "0,0", "--to", "10,0", "--crr-map", str(bad)]) == 2
    assert "within [0, 1]" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["plan", "--terrain", "flat", "--from", "nan,0", "--to", "10,0"])
    assert exc.value.code == 2
    assert "finite" in capsys.readouterr().err


def test_mirrors_stay_equal() -> None:
    ours = DockingParams()
    theirs = procedures.DockingParams()
    for name in DockingParams.__dataclass_fields__:
        assert getattr(ours, name) == getattr(theirs, name), name
    assert RollRamp().accel_rad_s2 == RollLimits().accel_rad_s2
    import inspect

    from sitl_models.physics.pack import StepOptions
    from sitl_models.vehicle.fc.land_detector import land_detect
    from sitl_models.vehicle.vehicle_params import default_specs

    px4 = {p.name: p.default for p in default_specs(load_airframe("titan"), 1)}
    fl = FlightParams()
    for name, ours in [
        ("COM_SPOOLUP_TIME", fl.spoolup_s),
        ("MPC_TKO_SPEED", fl.takeoff_speed_m_s),
        ("MPC_LAND_SPEED", fl.land_speed_m_s),
        ("COM_DISARM_LAND", fl.disarm_land_s),
        ("MPC_Z_VEL_MAX_UP", fl.climb_speed_m_s),
        ("MPC_Z_VEL_MAX_DN", fl.descent_speed_m_s),
        ("MPC_ACC_UP_MAX", fl.acc_up_m_s2),
        ("MPC_ACC_DOWN_MAX", fl.acc_down_m_s2),
        ("MPC_ACC_HOR", fl.acc_hor_m_s2),
    ]:
        assert px4[name] == ours, name
    assert inspect.signature(land_detect).parameters["trigger_s"].default == fl.land_trigger_s
    assert StepOptions().dock_pose_duration_s == fl.dock_pose_s
    assert api.TERRAIN_NAMES == terrain.TERRAIN_NAMES
