"""Rebuild a rerun recording from a .tlog through the live GCS's own code path.

Each record's timestamp is the wall time the live GCS received (or sent) the frame, so the
recorder sees the same messages at the same times as it did live and logs the same series.
Frames that do not decode are counted, as live; so are records whose timestamp cannot be a wall
time (a corrupted tlog: at the epoch or past ``MAX_WALL_US``, year 2255, where a recording's
nanosecond timestamps end), which are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from gcs.link.decode import DecodeCounters, FrameDecoder
from gcs.session.sink import tick
from gcs.viz.recorder import TelemetryRecorder

from .tlog import read_tlog

MAX_WALL_US = 9 * 10**15  # 9e9 s after the epoch: rerun's timestamps are int64 nanoseconds


@dataclass(frozen=True, slots=True)
class ReplayStats:
    records: int
    messages: int
    counters: DecodeCounters
    first_wall_s: float
    last_wall_s: float
    bad_time: int = 0  # records skipped: their timestamp is not a wall time


def replay_tlog(path: str | Path, recorder: TelemetryRecorder) -> ReplayStats:
    decoder = FrameDecoder()
    recorder.counters = decoder.counters
    records = 0
    messages = 0
    first = last = float("nan")
    bad_time = 0
    for rec in read_tlog(path):
        if not 0 < rec.t_us < MAX_WALL_US:
            bad_time += 1
            continue
        if records == 0:
            first = rec.t_wall_s
        last = rec.t_wall_s
        records += 1
        for msg in decoder.decode(rec.frame):
            recorder.handle(msg, rec.t_wall_s)
            messages += 1
        tick(recorder.fleet, recorder, rec.t_wall_s)  # the alarms and the recorder's periodic work
    recorder.flush()
    return ReplayStats(records, messages, decoder.counters, first, last, bad_time)
