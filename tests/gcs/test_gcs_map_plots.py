"""The map and the plots, read back from the ``.rrd`` the GCS wrote for a scripted mission
(``mission_view.py``) with rerun's own reader: the terrain's relief in its colours, the scale bars,
the cameras' target following the active Cobot and then the docked pair, mode, configuration and
phase changes marked where they happened, every series named with its unit and coloured apart
(setpoints in their measurement's hue, lighter), the state lanes, and the chunk counts."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import rerun as rr
from mission_view import ARM_2_S, CONFIGS, EVENTS, MissionRecording, record_mission
from numpy.typing import NDArray

from gcs.viz import entities as ent
from gcs.viz import series_style
from gcs.viz.blueprint import TABS, build_blueprint
from gcs.viz.geometry import terrain_colours
from gcs.viz.readback import Recording, Series, chunk_stats, read_recording


@pytest.fixture(scope="module")
def mission(tmp_path_factory: pytest.TempPathFactory) -> tuple[MissionRecording, Recording]:
    m = record_mission(tmp_path_factory.mktemp("view") / "mission.rrd")
    return m, read_recording(m.rrd)


def _rgb(packed: int) -> tuple[int, int, int]:
    return (packed >> 24 & 255, packed >> 16 & 255, packed >> 8 & 255)


def test_terrain_relief_shows_in_its_colours(mission: tuple[MissionRecording, Recording]) -> None:
    """The Sotra flank's mesh (the demo's): heights vary, and so do the colours (height tint
    times hillshade); a flat grid is one colour, a peak lit from the north-west is lighter on
    that side."""
    _, rec = mission
    mesh = rec.static["/" + ent.TERRAIN]
    heights = -np.asarray(mesh["Mesh3D:vertex_positions"], dtype=float)[:, 2]
    colours = np.asarray([_rgb(c) for c in mesh["Mesh3D:vertex_colors"]], dtype=float)
    assert heights.max() - heights.min() > 1.0  # the flank's relief within the mesh
    assert colours[:, 0].std() > 8.0, colours[:, 0].std()  # visible on the map
    corr = np.corrcoef(heights, colours.sum(axis=1))[0, 1]
    assert corr > 0.2, corr  # higher is lighter (the tint), shading apart
    flat = terrain_colours(np.zeros((5, 5)), 1.0, 1.0).reshape(-1, 3)
    assert (flat == flat[0]).all()
    ridge = terrain_colours(np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]), 1.0, 1.0)
    # Rows run south to north: the peak's north face (row 2) faces the sun, its south face not.
    assert int(ridge[2, 1].sum()) > int(ridge[0, 1].sum()) + 50


def test_scale_bars_are_labelled(mission: tuple[MissionRecording, Recording]) -> None:
    _, rec = mission
    scale = rec.static["/" + ent.SCALE]
    labels = [x for x in scale["LineStrips3D:labels"] if x]
    assert labels == ["10 m", "50 m"]
    strips = scale["LineStrips3D:strips"]
    bar = np.asarray(strips[0], dtype=float)
    assert math.isclose(bar[-1][1] - bar[0][1], 10.0)


def test_the_cameras_follow_the_active_cobot_then_the_pair(
    mission: tuple[MissionRecording, Recording],
) -> None:
    """``world/focus`` (the map's and the 3D view's tracking entity) is Cobot 1 while it flies
    alone, Cobot 2 once it arms, the mid-point of base (2) and top (1) while the companion says
    DOCKED or ROLLING."""
    _, rec = mission
    focus = rec.series("/" + ent.FOCUS, "Transform3D:translation")
    c1 = rec.series("/" + ent.cobot_frame(1), "Transform3D:translation")
    c2 = rec.series("/" + ent.cobot_frame(2), "Transform3D:translation")
    p = np.asarray(focus.values, dtype=float).reshape(-1, 3)
    assert len(p) > 100
    assert np.all(np.diff(focus.t_vehicle_s) >= 0.09)  # a row every 0.1 s of vehicle time at most

    def at(s: Series, t: float) -> NDArray[np.float64]:
        i = int(np.argmin(np.abs(s.t_vehicle_s - t)))
        return np.asarray(s.values[i], dtype=np.float64).reshape(3)

    docked = [t for t in CONFIGS if CONFIGS[t] in (2, 3)]
    assert docked
    assert np.allclose(at(focus, 12.0), at(c1, 12.0), atol=0.5)  # flying alone: Cobot 1
    assert np.allclose(at(focus, ARM_2_S + 1), at(c2, ARM_2_S + 1), atol=0.5)  # the last one armed
    mid = (at(c1, 25.0) + at(c2, 25.0)) / 2
    assert np.allclose(at(focus, 25.0), mid, atol=0.5)  # rolling: the pair's middle


def test_changes_are_marked_along_the_track(mission: tuple[MissionRecording, Recording]) -> None:
    m, rec = mission
    marks = rec.series("/" + ent.MARKS, "Points3D:labels")
    last = marks.values[-1]
    for label in ("1: AUTO.TAKEOFF", "2: OFFBOARD", "pair: DOCKED", "pair: ROLLING", "roll", "dock"):
        assert label in last, last
    assert last == m.marks
    pos = np.asarray(rec.series("/" + ent.MARKS, "Points3D:positions").values[-1], dtype=float)
    assert np.isfinite(pos).all()
    assert len(pos) == len(last)


def test_every_series_is_named_with_its_unit_and_coloured_apart(
    mission: tuple[MissionRecording, Recording],
) -> None:
    _, rec = mission
    styled = {e: c for e, c in rec.static.items() if "SeriesLines:names" in c}
    temporal_scalars = {e for e, c in rec.temporal.items() if "Scalars:scalars" in c}
    missing = sorted(temporal_scalars - set(styled))
    assert not missing, missing  # every plotted series has its names
    for entity, comps in styled.items():
        names = comps["SeriesLines:names"]
        assert all("[" in n and n.endswith("]") for n in names), (entity, names)
        colours = comps["SeriesLines:colors"]
        assert len(set(colours)) == len(names), (entity, colours)  # no two alike in one entity
    rates = [_rgb(c) for c in styled["/cobot/1/rates"]["SeriesLines:colors"]]
    sp = [_rgb(c) for c in styled["/cobot/1/rates_setpoint"]["SeriesLines:colors"]]
    assert sp == [series_style.lighter(c) for c in rates]  # each setpoint in its axis' hue
    assert (
        styled["/cobot/1/rates"]["SeriesLines:widths"][0]
        > styled["/cobot/1/rates_setpoint"]["SeriesLines:widths"][0]
    )
    for a, b in (("power_W", "model_power_W"), ("energy/measured_J", "energy/model_J")):
        assert styled[f"/cobot/1/{a}"]["SeriesLines:colors"] != styled[f"/cobot/1/{b}"]["SeriesLines:colors"]
    assert styled["/link/1/rate_hz"]["SeriesLines:names"] == ["Cobot 1 [msg/s]"]


def test_state_lanes_and_events(mission: tuple[MissionRecording, Recording]) -> None:
    m, rec = mission
    modes = [v[0] for v in rec.series("/state/cobot/1/mode", "StateChange:state").values]
    assert modes == ["AUTO.TAKEOFF", "AUTO.LOITER", "OFFBOARD"]
    configs = [v[0] for v in rec.series("/state/pair/configuration", "StateChange:state").values]
    assert configs == ["SINGLE_FLIGHT", "DOCKING", "DOCKED", "ROLLING", "DOCKED"]
    phases = [v[0] for v in rec.series("/state/mission/phase", "StateChange:state").values]
    assert phases == ["take-off", "fly", "dock", "roll", "undock"]
    levels = {level for _t, level, _text in rec.events()}
    assert {"WARN", "ERROR", "CRITICAL"} <= levels
    assert m.events_logged >= len(EVENTS)


def test_chunks_are_few(mission: tuple[MissionRecording, Recording]) -> None:
    """24 s at 25 Hz of two Cobots, compacted on close: a few chunks per entity."""
    m, _ = mission
    stats = chunk_stats(m.rrd)
    assert stats.blueprints == 1
    assert stats.chunks["/" + ent.FOCUS] <= 4, stats.chunks  # with the first row, at the start
    assert stats.rows_per_chunk > 20, stats.rows_per_chunk


def test_blueprint_tabs() -> None:
    """Each tab can be the one shown (the web test screenshots them so); a typo is refused."""
    rec = rr.RecordingStream("shapeshifter_gcs_test", make_default=False, make_thread_default=False)
    rec.memory_recording()
    for tab in TABS:
        rec.send_blueprint(build_blueprint([1, 2], active_tab=tab))  # serialised: tab found
    with pytest.raises(ValueError, match="the tabs are States, Rates"):
        build_blueprint([1, 2], active_tab="Nope")


def test_record_mission_writes_a_file(mission: tuple[MissionRecording, Recording]) -> None:
    m, _ = mission
    assert isinstance(m.rrd, Path)
    assert m.rrd.stat().st_size > 10_000
