"""Read a GCS recording (.rrd) back with rerun's own reader (``rerun.chunk.RrdReader``).

Used by the tests (what the GCS wrote agrees with the tlog; replay reproduces the series) and by
anything that wants numbers out of a recording (a mission report). Rows of every temporal chunk
are gathered per entity and component, ordered by (vehicle time, wall time), nulls skipped.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from rerun.chunk import RrdReader

from .columns import VEHICLE_TIME, WALL_TIME


@dataclass(frozen=True, slots=True)
class Series:
    """One component of one entity over time."""

    t_vehicle_s: NDArray[np.float64]
    t_wall_s: NDArray[np.float64]
    values: list[Any]  # one entry a row: the component's instances (a list)

    def __len__(self) -> int:
        return len(self.values)

    def array(self) -> NDArray[np.float64]:
        """Rows as a float array (rows, instances) -- or (rows, instances, n) for vectors."""
        return np.asarray(self.values, dtype=np.float64)


@dataclass(frozen=True, slots=True)
class Recording:
    temporal: dict[str, dict[str, Series]]
    static: dict[str, dict[str, Any]]

    def series(self, entity: str, component: str) -> Series:
        """``series("/cobot/1/rates", "Scalars:scalars")``; KeyError lists what exists."""
        try:
            return self.temporal[entity][component]
        except KeyError:
            have = sorted(self.temporal.get(entity, {})) or sorted(self.temporal)
            raise KeyError(f"{entity} {component}: not recorded (have: {have})") from None

    @property
    def entities(self) -> set[str]:
        return set(self.temporal) | set(self.static)

    def events(self) -> list[tuple[float, str, str]]:
        """Every event as (vehicle time s, level, text), in time order, from ``/events/<level>``."""
        rows: list[tuple[float, float, str, str]] = []
        for entity, comps in self.temporal.items():
            if not entity.startswith("/events/") or "TextLog:text" not in comps:
                continue
            level = entity.rsplit("/", 1)[1]
            texts = comps["TextLog:text"]
            for t_v, t_w, value in zip(texts.t_vehicle_s, texts.t_wall_s, texts.values, strict=True):
                rows.append((float(t_v), float(t_w), level, str(value[0])))
        rows.sort(key=lambda r: (r[0], r[1]))
        return [(t_v, level, text) for t_v, _t_w, level, text in rows]

    def event_texts(self) -> list[str]:
        return [text for _t, _level, text in self.events()]


@dataclass(frozen=True, slots=True)
class ChunkStats:
    """How a recording's store is cut: chunks and rows per entity (temporal chunks only)."""

    chunks: dict[str, int]
    rows: dict[str, int]
    static_chunks: int
    blueprints: int  # blueprint stores in the file (the layout travels with the data)

    @property
    def total_chunks(self) -> int:
        return sum(self.chunks.values())

    @property
    def rows_per_chunk(self) -> float:
        return sum(self.rows.values()) / max(1, self.total_chunks)


def chunk_stats(path: str | Path) -> ChunkStats:
    """The recording store's chunks per entity, as ``rerun rrd stats`` counts them."""
    reader = RrdReader(path)
    chunks: dict[str, int] = defaultdict(int)
    rows: dict[str, int] = defaultdict(int)
    static = 0
    for chunk in reader.stream():
        if chunk.is_static:
            static += 1
            continue
        chunks[chunk.entity_path] += 1
        rows[chunk.entity_path] += chunk.num_rows
    return ChunkStats(dict(chunks), dict(rows), static, len(reader.blueprints()))


def read_recording(path: str | Path) -> Recording:
    rows: dict[str, dict[str, list[tuple[int, int, Any]]]] = defaultdict(lambda: defaultdict(list))
    static: dict[str, dict[str, Any]] = defaultdict(dict)
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        data_cols = [n for n in names if ":" in n and not n.startswith("rerun.")]
        entity = chunk.entity_path
        if chunk.is_static:
            for n in data_cols:
                static[entity][n] = batch.column(n).to_pylist()[-1]
            continue
        if VEHICLE_TIME not in names:
            continue
        vt = batch.column(VEHICLE_TIME).cast("int64").to_pylist()
        wt = batch.column(WALL_TIME).cast("int64").to_pylist() if WALL_TIME in names else [0] * len(vt)
        for n in data_cols:
            for t_v, t_w, value in zip(vt, wt, batch.column(n).to_pylist(), strict=True):
                if value is not None:
                    rows[entity][n].append((t_v, t_w, value))
    temporal: dict[str, dict[str, Series]] = {}
    for entity, comps in rows.items():
        temporal[entity] = {}
        for n, items in comps.items():
            items.sort(key=lambda r: (r[0], r[1]))
            temporal[entity][n] = Series(
                np.array([r[0] for r in items], dtype=np.float64) * 1e-9,
                np.array([r[1] for r in items], dtype=np.float64) * 1e-9,
                [r[2] for r in items],
            )
    return Recording(temporal, dict(static))


@dataclass(frozen=True, slots=True)
class ViewInfo:
    """One view of a blueprint as the file holds it."""

    name: str
    kind: str  # rerun's class identifier: TimeSeries, Spatial3D, TextDocument, TextLog, ...
    legend_visible: bool | None = None  # PlotLegend:visible (None: not set, rerun shows it)
    legend_corner: int | None = None  # PlotLegend:corner, Corner2D: 1 LeftTop .. 4 RightBottom


def blueprint_views(path: str | Path) -> dict[str, dict[str, ViewInfo]]:
    """The views of each blueprint store in the file, by name; the stores by their id (the
    order they were sent in is the activation commands', ``rerun rrd print`` shows them)."""
    reader = RrdReader(path)
    out: dict[str, dict[str, ViewInfo]] = {}
    for store in reader.blueprints():
        fields: dict[str, dict[str, Any]] = defaultdict(dict)
        for chunk in reader.stream(store=store):
            parts = chunk.entity_path.strip("/").split("/")
            if len(parts) < 2 or parts[0] != "view":
                continue
            batch = chunk.to_record_batch()
            for col in batch.schema.names:
                if ":" in col:
                    values = [v for v in batch.column(col).to_pylist() if v is not None]
                    if values and values[-1]:
                        fields[parts[1]][col] = values[-1][0]
        views: dict[str, ViewInfo] = {}
        for f in fields.values():
            if "ViewBlueprint:display_name" in f:
                name = str(f["ViewBlueprint:display_name"])
                visible = f.get("PlotLegend:visible")
                corner = f.get("PlotLegend:corner")
                views[name] = ViewInfo(
                    name,
                    str(f.get("ViewBlueprint:class_identifier", "")),
                    None if visible is None else bool(visible),
                    None if corner is None else int(corner),
                )
        out[store.recording_id] = views
    return out
