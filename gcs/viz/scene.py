"""What the 3D scene draws beyond poses: the static world (frame, terrain, Home-base), each
Cobot's PEM plates, the docked pair's cylinder and the trail of each Cobot (rerun calls at the
given times; the caller decides when something changed)."""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np
import rerun as rr

from companion.airframe import Airframe
from gcs.fleet.tracks import DockTrack

from . import entities as ent
from . import geometry, series_style
from .columns import VEHICLE_TIME, WALL_TIME

_Q_Z_TO_Y = (-math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5))  # xyzw: rotates the cylinder's z axis onto y


def at(rec: rr.RecordingStream, t_vehicle_s: float, t_wall_s: float) -> None:
    """Set both timelines for the next ``rec.log`` calls."""
    rec.set_time(VEHICLE_TIME, duration=t_vehicle_s)
    rec.set_time(WALL_TIME, timestamp=t_wall_s)


def log_world(rec: rr.RecordingStream, terrain: geometry.HeightFn, half_extent_m: float) -> None:
    """World frame (NED: x north, y east, z down), terrain mesh, Home-base, the pair's series names."""
    rec.log(ent.WORLD, rr.ViewCoordinates.FRD, static=True)
    v, t, c = geometry.terrain_mesh_ned(terrain, half_extent_m=half_extent_m)
    rec.log(ent.TERRAIN, rr.Mesh3D(vertex_positions=v, triangle_indices=t, vertex_colors=c), static=True)
    rec.log(
        ent.HOME,
        rr.Points3D(
            [[0.0, 0.0, -terrain(0.0, 0.0)]], radii=0.15, colors=[(255, 255, 255)], labels=["Home-base"]
        ),
        static=True,
    )
    log_scale(rec, terrain)
    rec.log(ent.FOCUS, rr.Points3D([[0.0, 0.0, 0.0]], radii=0.04, colors=[(255, 255, 255)]), static=True)
    for name, (labels, colours, width) in {**series_style.PAIR, **series_style.GCS_LINK}.items():
        rec.log(name, rr.SeriesLines(names=labels, colors=colours, widths=width), static=True)


SCALE_BARS_M = (10.0, 50.0)


def log_scale(rec: rr.RecordingStream, terrain: geometry.HeightFn, north_m: float = -4.0) -> None:
    """Scale bars along east from the Home-base (10 m and 50 m, ticked every 10 m), labelled,
    each a little above the ground at ``north_m``; the views' grid has 10 m spacing too."""
    strips, labels = [], []
    for i, length in enumerate(SCALE_BARS_M):
        n = north_m - 2.0 * i
        pts = [[n, e, -terrain(n, e) - 0.15] for e in np.linspace(0.0, length, int(length // 2) + 1)]
        strips.append(pts)
        labels.append(f"{length:.0f} m")
        for e in np.arange(0.0, length + 1e-9, 10.0):  # ticks
            z = -terrain(n, float(e)) - 0.15
            strips.append([[n - 0.6, float(e), z], [n + 0.6, float(e), z]])
            labels.append("")
    rec.log(
        ent.SCALE,
        rr.LineStrips3D(strips, colors=[(250, 250, 250)], radii=0.04, labels=labels),
        static=True,
    )


Mark = tuple[tuple[float, float, float], str, int]  # position NED, label, colour 0xRRGGBBAA


def log_marks(rec: rr.RecordingStream, marks: Iterable[Mark]) -> None:
    """Mode, configuration and phase changes along the track, labelled, at the current times."""
    ms = list(marks)
    rec.log(
        ent.MARKS,
        rr.Points3D(
            [list(p) for p, _, _ in ms],
            radii=0.25,
            colors=np.array([c for _, _, c in ms], dtype=np.uint32),
            labels=[label for _, label, _ in ms],
        ),
    )


def log_trail(
    rec: rr.RecordingStream,
    sysid: int,
    points: Iterable[tuple[float, float, float]],
    colour: tuple[int, int, int],
) -> None:
    rec.log(ent.trail(sysid), rr.LineStrips3D([list(points)], colors=[colour], radii=0.03))


def crr_colour(crr: float) -> tuple[int, int, int]:
    """Green (firm, C_rr 0) through yellow (0.1) to red (loose sand, >= 0.2)."""
    x = min(max(crr / 0.2, 0.0), 1.0)
    if x <= 0.5:
        return (int(510 * x), 200, 60)
    return (255, int(200 * (2.0 - 2.0 * x)), 60)


def log_ground_map(
    rec: rr.RecordingStream, points: Iterable[tuple[float, float, float, float]], terrain: geometry.HeightFn
) -> None:
    """The learnt ground: one point per drawn estimate (north, east, C_rr, sigma) on the terrain."""
    pts = list(points)
    rec.log(
        ent.GROUND_MAP,
        rr.Points3D(
            [[n, e, -terrain(n, e) - 0.05] for n, e, _, _ in pts],
            radii=0.25,
            colors=[crr_colour(c) for _, _, c, _ in pts],
            labels=[f"C_rr {c:.3f} +- {s:.3f}" for _, _, c, s in pts],
        ),
    )


ROUTE_COLOURS = {"roll": (255, 160, 40), "fly": (80, 160, 255)}
RouteSegmentRow = tuple[tuple[float, float], tuple[float, float], str, float]  # start, end N/E, mode, m/s


def log_route(
    rec: rr.RecordingStream,
    segments: Iterable[RouteSegmentRow],
    terrain: geometry.HeightFn,
    step_m: float = 5.0,
    fly_height_m: float = 1.5,
) -> None:
    """The planned route: one strip per segment (start N/E, end N/E, mode, speed) on the terrain,
    orange where the pair rolls, blue (1.5 m up) where the Cobots fly."""
    strips, colours, labels = [], [], []
    for (n0, e0), (n1, e1), mode, speed in segments:
        k = max(1, math.ceil(math.hypot(n1 - n0, e1 - e0) / step_m))
        up = fly_height_m if mode == "fly" else 0.1
        pts = []
        for i in range(k + 1):
            n, e = n0 + (n1 - n0) * i / k, e0 + (e1 - e0) * i / k
            pts.append([n, e, -terrain(n, e) - up])
        strips.append(pts)
        colours.append(ROUTE_COLOURS.get(mode, (200, 200, 200)))
        labels.append(f"{mode} {speed:.2f} m/s")
    rec.log(ent.ROUTE, rr.LineStrips3D(strips, colors=colours, radii=0.2, labels=labels))


def log_pems(rec: rr.RecordingStream, cfg: Airframe, sysid: int, dock: DockTrack) -> None:
    """The two docking plates: green engaged, grey released; labels say whether they touch."""
    centres, half = geometry.pem_boxes_B(cfg)
    colours = [(60, 220, 90) if e else (140, 140, 140) for e in dock.pem_engaged]
    labels = [
        f"PEM {i + 1} {'engaged' if e else 'released'}{' contact' if c else ''}"
        for i, (e, c) in enumerate(zip(dock.pem_engaged, dock.contact, strict=True))
    ]
    rec.log(
        ent.pem(sysid),
        rr.Boxes3D(
            centers=centres,
            half_sizes=half,
            colors=colours,
            labels=labels,
            fill_mode="solid",
            show_labels=False,
        ),
    )


def log_cylinder(rec: rr.RecordingStream, cfg: Airframe, base_sysid: int, rolling: bool) -> None:
    """The docked pair's cylinder in the base Cobot's frame: grey docked, amber rolling."""
    colour = (255, 200, 80, 110) if rolling else (200, 200, 200, 90)
    rec.log(
        ent.cylinder(base_sysid),
        rr.Cylinders3D(
            lengths=[cfg.pair.cylinder_width_m],
            radii=[cfg.pair.cylinder_radius_m],
            centers=[geometry.pair_axis_offset_B(cfg)],
            quaternions=[_Q_Z_TO_Y],
            colors=[colour],
            labels=["rolling" if rolling else "docked"],
        ),
    )


def clear_cylinder(rec: rr.RecordingStream, base_sysid: int) -> None:
    rec.log(ent.cylinder(base_sysid), rr.Clear(recursive=False))
