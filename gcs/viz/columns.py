"""Row buffers that leave for rerun in columns (``rr.send_columns``): the lean hot path.

A message appends one row (two times and a few floats) to Python lists; ``flush()`` turns every
non-empty buffer into numpy columns and sends them in one call per entity: one chunk of the
recording each, so how often it runs (``batching.py``) sets the chunks' size. Each row carries both
timelines: ``vehicle_time`` (duration, s since the vehicle booted) and ``wall_time`` (timestamp,
s since the Unix epoch, the reception time written in the tlog).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import rerun as rr
from numpy.typing import NDArray

VEHICLE_TIME = "vehicle_time"
WALL_TIME = "wall_time"


class _Buffer:
    __slots__ = ("path", "rows", "vt", "wt")

    def __init__(self, path: str) -> None:
        self.path = path
        self.vt: list[float] = []
        self.wt: list[float] = []
        self.rows: list[Any] = []

    def add(self, t_vehicle_s: float, t_wall_s: float, row: Any) -> None:
        self.vt.append(t_vehicle_s)
        self.wt.append(t_wall_s)
        self.rows.append(row)

    def take(self) -> tuple[list[rr.TimeColumn], list[Any]]:
        indexes = [
            rr.TimeColumn(VEHICLE_TIME, duration=np.asarray(self.vt, dtype=np.float64)),
            rr.TimeColumn(WALL_TIME, timestamp=np.asarray(self.wt, dtype=np.float64)),
        ]
        rows = self.rows
        self.vt, self.wt, self.rows = [], [], []
        return indexes, rows


class ScalarSeries(_Buffer):
    """``rr.Scalars`` with ``width`` values a row (one line per value in the time series view)."""

    __slots__ = ("width",)

    def __init__(self, path: str, width: int) -> None:
        super().__init__(path)
        self.width = width

    def send(self, rec: rr.RecordingStream) -> None:
        indexes, rows = self.take()
        values = np.asarray(rows, dtype=np.float64)
        if self.width > 1:
            columns = rr.Scalars.columns(scalars=values.reshape(-1)).partition([self.width] * len(rows))
        else:
            columns = rr.Scalars.columns(scalars=values.reshape(-1))
        rec.send_columns(self.path, indexes=indexes, columns=columns)


class PoseSeries(_Buffer):
    """An entity's ``rr.Transform3D``: rows of (translation xyz, quaternion xyzw).

    Both components go in every row: rerun resolves a Transform3D row as a whole, so a row with
    only a rotation would drop the translation (and the Cobot would jump to the origin).
    """

    __slots__ = ()

    def send(self, rec: rr.RecordingStream) -> None:
        indexes, rows = self.take()
        arr = np.asarray(rows, dtype=np.float64)
        columns = rr.Transform3D.columns(translation=arr[:, 0:3], quaternion=arr[:, 3:7])
        rec.send_columns(self.path, indexes=indexes, columns=columns)


class ArrowSeries(_Buffer):
    """``rr.Arrows3D`` vectors, ``count`` arrows a row (origins are logged once, static).

    Rows hold whatever ``to_vectors`` turns, for the whole batch at flush time, into an array of
    shape (rows, count, 3) -- e.g. rotor speeds into thrust arrows, vectorised once per batch.
    """

    __slots__ = ("count", "to_vectors")

    def __init__(
        self, path: str, count: int, to_vectors: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    ) -> None:
        super().__init__(path)
        self.count = count
        self.to_vectors = to_vectors

    def send(self, rec: rr.RecordingStream) -> None:
        indexes, rows = self.take()
        vectors = self.to_vectors(np.asarray(rows, dtype=np.float64)).reshape(-1, 3)
        columns = rr.Arrows3D.columns(vectors=vectors).partition([self.count] * len(rows))
        rec.send_columns(self.path, indexes=indexes, columns=columns)


class ColumnBatcher:
    """All buffers of one recording. ``flush(min_rows)`` sends the buffers that hold that many rows."""

    def __init__(self, rec: rr.RecordingStream) -> None:
        self.rec = rec
        self._buffers: list[_Buffer] = []
        self.rows_sent = 0
        self.sends = 0

    def register(self, buf: _Buffer) -> _Buffer:
        self._buffers.append(buf)
        return buf

    def scalars(self, path: str, width: int = 1) -> ScalarSeries:
        buf = ScalarSeries(path, width)
        self._buffers.append(buf)
        return buf

    def pose(self, path: str) -> PoseSeries:
        buf = PoseSeries(path)
        self._buffers.append(buf)
        return buf

    def arrows(
        self, path: str, count: int, to_vectors: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    ) -> ArrowSeries:
        buf = ArrowSeries(path, count, to_vectors)
        self._buffers.append(buf)
        return buf

    def flush(self, min_rows: int = 1) -> None:
        """Send every buffer holding at least ``min_rows`` rows: one chunk per buffer."""
        for buf in self._buffers:
            n = len(buf.rows)
            if n and n >= min_rows:
                buf.send(self.rec)  # type: ignore[attr-defined]
                self.rows_sent += n
                self.sends += 1
