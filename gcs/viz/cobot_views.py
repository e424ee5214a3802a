"""One Cobot's part of the recording: its column buffers (pose, thrust arrows, every time series)
and the static entities logged once when it first appears (shell mesh, thrust arrow origins,
axes, series names, colours and units)."""

from __future__ import annotations

import math
from collections import deque

import rerun as rr

from companion.airframe import Airframe

from . import entities as ent
from . import geometry, series_style
from .columns import ColumnBatcher

COBOT_COLOURS = ((70, 160, 255), (255, 120, 60), (120, 220, 90), (220, 90, 220))


class CobotViz:
    """Buffers of one Cobot's entities."""

    __slots__ = (
        "altitude",
        "battery_J",
        "battery_V",
        "battery_pct",
        "colour",
        "gyro",
        "measured_J",
        "mission_seq",
        "model_J",
        "model_power",
        "motors_cmd",
        "motors_meas",
        "pem_key",
        "pose",
        "power",
        "rates",
        "rates_sp",
        "speed",
        "thrust",
        "trail",
        "trail_next_s",
    )

    def __init__(self, b: ColumnBatcher, sysid: int, colour: tuple[int, int, int], cfg: Airframe) -> None:
        self.colour = colour
        self.pose = b.pose(ent.cobot_frame(sysid))
        self.thrust = b.arrows(ent.thrust(sysid), 4, lambda n: geometry.thrust_vectors_B(cfg, n))
        self.rates = b.scalars(ent.series(sysid, "rates"), 3)
        self.rates_sp = b.scalars(ent.series(sysid, "rates_setpoint"), 3)
        self.gyro = b.scalars(ent.series(sysid, "gyro"), 3)
        self.motors_meas = b.scalars(ent.series(sysid, "motors/measured"), 4)
        self.motors_cmd = b.scalars(ent.series(sysid, "motors/commanded"), 4)
        self.mission_seq = b.scalars(ent.series(sysid, "mission/current_seq"))
        self.power = b.scalars(ent.series(sysid, "power_W"))
        self.model_power = b.scalars(ent.series(sysid, "model_power_W"))
        self.battery_pct = b.scalars(ent.series(sysid, "battery/remaining_pct"))
        self.battery_V = b.scalars(ent.series(sysid, "battery/voltage_V"))
        self.measured_J = b.scalars(ent.series(sysid, "energy/measured_J"))
        self.model_J = b.scalars(ent.series(sysid, "energy/model_J"))
        self.battery_J = b.scalars(ent.series(sysid, "energy/battery_J"))
        self.altitude = b.scalars(ent.series(sysid, "altitude_m"))
        self.speed = b.scalars(ent.series(sysid, "speed_m_s"))
        self.trail: deque[tuple[float, float, float]] = deque(maxlen=600)
        self.trail_next_s = -math.inf
        self.pem_key: tuple[bool, bool, bool, bool] | None = None


def log_cobot_static(
    rec: rr.RecordingStream,
    cfg: Airframe,
    sysid: int,
    colour: tuple[int, int, int],
    thrust_origins_B: geometry.F64,
) -> None:
    """The Cobot's shell, the origins of its thrust arrows, its axes and its series' styles
    (``series_style``: names with units, colours, widths), its link series' too."""
    verts, tris = geometry.shell_mesh_B(cfg)
    rec.log(
        ent.shell(sysid),
        rr.Mesh3D(vertex_positions=verts, triangle_indices=tris, albedo_factor=colour),
        static=True,
    )
    rec.log(
        ent.thrust(sysid),
        rr.Arrows3D.from_fields(origins=thrust_origins_B, colors=[(255, 230, 80)] * 4),
        static=True,
    )
    rec.log(ent.cobot_frame(sysid), rr.TransformAxes3D(axis_length=0.25), static=True)
    styles = {ent.series(sysid, name): style for name, style in series_style.COBOT.items()}
    styles.update(series_style.link_styles(sysid, colour, f"Cobot {sysid}"))
    for path, (names, colours, width) in styles.items():
        interpolation = "StepAfter" if path.endswith("current_seq") else None
        rec.log(
            path,
            rr.SeriesLines(names=names, colors=colours, widths=width, interpolation_mode=interpolation),
            static=True,
        )
