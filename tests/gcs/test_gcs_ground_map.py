"""The learnt ground in the GCS: SHAPESHIFTER_GROUND_ESTIMATE into the fleet's map, the planner's
ground-map file (read back by ``sitl_models.api.load_crr_field`` and ``shapeshifter plan``), and the
rerun recording (the C_rr series and the map's points, read back from the ``.rrd``)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.fleet.fleet import Fleet
from gcs.link.decode import FrameDecoder
from gcs.viz import entities as ent
from gcs.viz.readback import read_recording
from gcs.viz.scene import crr_colour
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec
from shapeshifter.cli import main
from sitl_models.api import load_crr_field

CFG = load_airframe("titan")
ROLLING = mavlink.SHAPESHIFTER_CONFIG_ROLLING


def estimate_frames(n: int, crr_of: Any, step_m: float = 0.63) -> list[bytes]:
    """The companion's configuration (leading IMU sysid 1), then ``n`` estimates northward."""
    comp: Any = new_codec(191, 191)
    out = [comp.shapeshifter_configuration_encode(0, ROLLING, 1, 2, 1, 3, 0, 0.0).pack(comp)]
    for k in range(n):
        north = 2.0 + k * step_m
        out.append(
            comp.shapeshifter_ground_estimate_encode(
                int((10 + 2.1 * k) * 1e6), north, 0.5, crr_of(north), 0.002, 0.01, 4.4, 3675
            ).pack(comp)
        )
    return out


def soft_after_20m(north: float) -> float:
    return 0.02 if north < 20.0 else 0.15


def test_fleet_keeps_the_estimates_and_refuses_nonsense() -> None:
    fleet, decoder = Fleet(), FrameDecoder()
    comp: Any = new_codec(191, 191)
    frames = estimate_frames(5, soft_after_20m)
    frames.append(
        comp.shapeshifter_ground_estimate_encode(1, math.nan, 0.0, 0.1, 0.0, 0.0, 4.0, 1).pack(comp)
    )
    for f in frames:
        for msg in decoder.decode(f):
            fleet.apply(msg, 1.7e9)
    assert len(fleet.ground.points) == 5
    assert fleet.ground.refused == 1
    p = fleet.ground.latest
    assert p is not None
    assert (p.north_m, p.east_m, p.crr, p.samples) == pytest.approx((2.0 + 4 * 0.63, 0.5, 0.02, 3675))
    assert p.t_vehicle_s == pytest.approx(10 + 2.1 * 4)


def test_the_map_file_is_the_planners_ground_map(tmp_path: Path) -> None:
    fleet, decoder = Fleet(), FrameDecoder()
    for f in estimate_frames(60, soft_after_20m):
        for msg in decoder.decode(f):
            fleet.apply(msg, 1.7e9)
    path = tmp_path / "learnt.json"
    fleet.ground.write(path)
    data = json.loads(path.read_text())
    assert data["background_crr"] == pytest.approx(0.15, abs=1e-6)  # the median of the estimates
    field = load_crr_field(path)
    assert len(field.patches) == 60
    assert field.crr_at(5.0, 0.5) == pytest.approx(0.02)
    assert field.crr_at(30.0, 0.5) == pytest.approx(0.15)


def test_plan_reads_the_learnt_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fleet, decoder = Fleet(), FrameDecoder()
    for f in estimate_frames(60, soft_after_20m):
        for msg in decoder.decode(f):
            fleet.apply(msg, 1.7e9)
    path = tmp_path / "learnt.json"
    fleet.ground.write(path)
    capsys.readouterr()
    assert main(["plan", "--terrain", "flat", "--from", "2,0.5", "--to", "38,0.5", "--crr-map", str(path),
                 "--json"]) == 0  # fmt: skip
    plan = json.loads(capsys.readouterr().out)
    crrs = [s["crr"] for s in plan["segments"]]
    assert min(crrs) == pytest.approx(0.02, abs=0.01)
    assert max(crrs) == pytest.approx(0.15, abs=0.01)


def test_the_recording_holds_the_series_and_the_coloured_map(tmp_path: Path) -> None:
    path = tmp_path / "ground.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=path))
    decoder = FrameDecoder()
    for k, f in enumerate(estimate_frames(40, soft_after_20m)):
        for msg in decoder.decode(f):
            recorder.handle(msg, 1.7e9 + k)
        recorder.tick(1.7e9 + k)
    recorder.close()
    rec = read_recording(path)
    crr = rec.series("/" + ent.GROUND_CRR, "Scalars:scalars").array()[:, 0]
    assert len(crr) == 40
    assert crr[0] == pytest.approx(0.02)
    assert crr[-1] == pytest.approx(0.15)
    sigma = rec.series("/" + ent.GROUND_CRR_SIGMA, "Scalars:scalars").array()[:, 0]
    assert np.allclose(sigma, 0.002)
    pts = rec.series("/" + ent.GROUND_MAP, "Points3D:positions")
    last = np.asarray(pts.values[-1])
    # drawn every 2 m of track (one estimate in four at 0.63 m), on the terrain
    assert 10 <= len(last) <= 14
    assert last[0][0] == pytest.approx(2.0)
    colours = rec.series("/" + ent.GROUND_MAP, "Points3D:colors").values[-1]
    assert len(colours) == len(last)
    assert colours[0] != colours[-1]  # firm and soft are told apart


def test_crr_colour_runs_green_to_red() -> None:
    assert crr_colour(0.0) == (0, 200, 60)
    assert crr_colour(0.1) == (255, 200, 60)
    assert crr_colour(0.3) == (255, 0, 60)


def test_the_route_is_drawn_on_the_terrain_coloured_by_mode(tmp_path: Path) -> None:
    from gcs.viz.scene import ROUTE_COLOURS

    path = tmp_path / "route.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=path, terrain="slope", slope_deg=2.0))
    recorder.log_route([((0.0, 0.0), (100.0, 0.0), "roll", 0.26), ((100.0, 0.0), (160.0, 0.0), "fly", 0.84)])
    recorder.close()
    rec = read_recording(path)
    strips = rec.series("/" + ent.ROUTE, "LineStrips3D:strips").values[-1]
    assert len(strips) == 2
    roll, fly = (np.asarray(s) for s in strips)
    assert len(roll) == 21  # every 5 m
    assert roll[-1][0] == pytest.approx(100.0)
    # on the 2 deg slope (uphill north): the roll 0.1 m above the ground, the flight 1.5 m
    assert -roll[-1][2] == pytest.approx(100.0 * math.tan(math.radians(2.0)) + 0.1, abs=0.05)
    assert -fly[0][2] == pytest.approx(100.0 * math.tan(math.radians(2.0)) + 1.5, abs=0.05)
    colours = rec.series("/" + ent.ROUTE, "LineStrips3D:colors").values[-1]
    packed = [((c >> 24) & 255, (c >> 16) & 255, (c >> 8) & 255) for c in colours]
    assert packed == [ROUTE_COLOURS["roll"], ROUTE_COLOURS["fly"]]


def test_the_energy_estimate_rolls_on_the_learnt_crr_near_where_it_was_learnt() -> None:
    from gcs.fleet.energy_estimate import LEARNT_REACH_M, EnergyEstimator
    from gcs.viz.geometry import flat_terrain

    est = EnergyEstimator(CFG, flat_terrain)
    fleet, decoder = Fleet(), FrameDecoder()
    assert est.crr_at(fleet, (0.0, 0.0, 0.0)) == CFG.pair.rolling_resistance
    for f in estimate_frames(20, lambda n: 0.15):
        for msg in decoder.decode(f):
            fleet.apply(msg, 1.7e9)
    last = fleet.ground.latest
    assert last is not None
    assert est.crr_at(fleet, (last.north_m + 3.0, 0.5, 0.0)) == pytest.approx(0.15)
    far = (last.north_m + LEARNT_REACH_M + 1.0, 0.5, 0.0)
    assert est.crr_at(fleet, far) == CFG.pair.rolling_resistance


def test_the_recording_sets_the_plans_energy_beside_what_both_cobots_drew(tmp_path: Path) -> None:
    """Each run of a route logs its planned cumulative energy from when it begins (on top of the
    runs before it); both Cobots' energy drawn since the first run is the measured series."""
    from gcs.planner.plan import plan_route
    from gcs.planner.replan import run_timelines
    from gcs.planner.route import split_route
    from sitl_models.api import CrrField, CrrPatch, build_model, terrain_by_name

    ground = CrrField(0.02, (CrrPatch(25.0, 0.0, 15.0, 0.25),))  # the crossing's patch
    plan = plan_route(build_model(CFG), split_route(terrain_by_name("flat"), ground, (0.5, 0.0), (50.0, 0.0)))
    lines = run_timelines(plan)
    assert [len(line) for line in lines] == [4, 4, 4]  # start, segment, stop / undock, segment, dock
    assert sum(line[-1][1] for line in lines) == pytest.approx(plan.total_energy_J)
    assert sum(line[-1][0] for line in lines) == pytest.approx(plan.total_time_s)
    path = tmp_path / "route_energy.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=path))
    decoder = FrameDecoder()
    codecs: dict[int, Any] = {s: new_codec(s, 1) for s in (1, 2)}

    def energy(t_s: float, used_J: dict[int, float]) -> None:
        for s, e in used_J.items():
            frame = codecs[s].shapeshifter_energy_status_encode(int(t_s * 1e6), 1.0, e / 100.0, 8e2, 0, 0)
            for msg in decoder.decode(frame.pack(codecs[s])):
                recorder.handle(msg, 1.7e9 + t_s)

    energy(10.0, {1: 96.0, 2: 0.0})  # docking cost 96 J before the route
    recorder.log_planned_energy(lines[0], 0.0)  # run 1 begins at 10 s
    energy(40.0, {1: 106.0, 2: 10.0})
    energy(95.0, {1: 108.0, 2: 12.0})
    recorder.log_planned_energy(lines[1], lines[0][-1][1])  # run 2 begins at 95 s
    energy(100.0, {1: 150.0, 2: 12.0})
    recorder.close()
    rec = read_recording(path)
    planned = rec.series("/" + ent.ROUTE_PLANNED_J, "Scalars:scalars")
    assert planned.t_vehicle_s[0] == pytest.approx(10.0)
    assert planned.t_vehicle_s[3] == pytest.approx(10.0 + lines[0][-1][0])
    assert planned.array()[3, 0] == pytest.approx(lines[0][-1][1])
    assert planned.t_vehicle_s[4] == pytest.approx(95.0)  # run 2 from where run 1 ended in the plan
    assert planned.array()[4, 0] == pytest.approx(lines[0][-1][1])
    assert planned.array()[-1, 0] == pytest.approx(lines[0][-1][1] + lines[1][-1][1])
    measured = rec.series("/" + ent.ROUTE_MEASURED_J, "Scalars:scalars")
    by_time = dict(zip(measured.t_vehicle_s.tolist(), measured.array()[:, 0].tolist(), strict=True))
    assert by_time[40.0] == pytest.approx(20.0)  # both Cobots, from the route's start
    assert by_time[95.0] == pytest.approx(24.0)
    assert by_time[100.0] == pytest.approx(66.0)
