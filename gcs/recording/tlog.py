"""Telemetry logs in MAVProxy's ``.tlog`` format: records of an 8-byte big-endian timestamp
(microseconds since the Unix epoch) followed by one raw MAVLink frame, back to back.

pymavlink (``mavutil.mavlink_connection("run.tlog")``, ``mavlogdump.py``) reads these files. The
writer flushes its buffer to the operating system whenever the oldest unflushed record is older than
``flush_interval_s`` (50 ms by default), checked on every write and on ``tick()``, which the GCS loop
calls at least every 50 ms: a crash of the GCS process loses at most the last 100 ms.
"""

from __future__ import annotations

import struct
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO

_STAMP = struct.Struct(">Q")
_MAGIC_V1 = 0xFE
_MAGIC_V2 = 0xFD
_V2_SIGNED = 0x01


class TlogError(ValueError):
    """A .tlog that cannot be read; the message says where (byte offset) and why."""


@dataclass(frozen=True, slots=True)
class TlogRecord:
    """One record: wall time of reception (us since the Unix epoch) and the raw MAVLink frame."""

    t_us: int
    frame: bytes

    @property
    def t_wall_s(self) -> float:
        """The same float the live GCS used (``wall_time_us() * 1e-6``)."""
        return self.t_us * 1e-6


def wall_time_us() -> int:
    """Now, in integer microseconds since the Unix epoch: the clock of tlog records. The GCS
    uses ``t_us * 1e-6`` as the wall time of everything it logs, so replay gets identical floats."""
    return time.time_ns() // 1000


class TlogWriter:
    """Append MAVLink frames with their timestamps; flush at least every ``flush_interval_s``."""

    def __init__(
        self,
        path: str | Path,
        *,
        flush_interval_s: float = 0.05,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.path = Path(path)
        self._file: BinaryIO = open(self.path, "wb")  # noqa: SIM115 (closed in close())
        self._flush_interval_s = flush_interval_s
        self._clock = clock
        self._dirty_since: float | None = None
        self.records_written = 0
        self.bytes_written = 0

    def write(self, t_us: int, frame: bytes) -> None:
        """Append one record (``t_us``: microseconds since the Unix epoch)."""
        self._file.write(_STAMP.pack(t_us))
        self._file.write(frame)
        self.records_written += 1
        self.bytes_written += 8 + len(frame)
        now = self._clock()
        if self._dirty_since is None:
            self._dirty_since = now
        elif now - self._dirty_since >= self._flush_interval_s:
            self.flush()

    def tick(self) -> None:
        """Flush if unflushed records are older than the flush interval (call it from the loop)."""
        if self._dirty_since is not None and self._clock() - self._dirty_since >= self._flush_interval_s:
            self.flush()

    def flush(self) -> None:
        if not self._file.closed:
            self._file.flush()
        self._dirty_since = None

    def close(self) -> None:
        if not self._file.closed:
            self._file.flush()
            self._file.close()

    def __enter__(self) -> TlogWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def frame_length(buf: bytes | bytearray | memoryview, offset: int) -> int:
    """Length of the MAVLink frame starting at ``offset`` (v1 or v2, signature included)."""
    if offset + 2 > len(buf):
        raise TlogError(f"truncated frame header at byte {offset}")
    magic = buf[offset]
    if magic == _MAGIC_V2:
        if offset + 3 > len(buf):
            raise TlogError(f"truncated frame header at byte {offset}")
        signed = buf[offset + 2] & _V2_SIGNED
        return 10 + buf[offset + 1] + 2 + (13 if signed else 0)
    if magic == _MAGIC_V1:
        return 6 + buf[offset + 1] + 2
    raise TlogError(f"no MAVLink magic at byte {offset} (0x{magic:02x})")


def read_tlog(path: str | Path) -> Iterator[TlogRecord]:
    """Iterate the records of a .tlog. A truncated last record (a crash mid-write) ends the
    iteration silently; garbage in the middle raises ``TlogError`` with the byte offset."""
    data = Path(path).read_bytes()
    i = 0
    n = len(data)
    while i + 8 < n:
        (t_us,) = _STAMP.unpack_from(data, i)
        try:
            length = frame_length(data, i + 8)
        except TlogError:
            if i + 8 + 3 > n:
                return
            raise
        end = i + 8 + length
        if end > n:
            return
        yield TlogRecord(t_us, data[i + 8 : end])
        i = end
