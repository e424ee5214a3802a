"""How long rows wait before they leave for the sinks, and the pass that compacts an ``.rrd``.

Every flush of a column buffer (``columns.py``) is one chunk per entity, and every chunk in an
``.rrd`` repeats its Arrow schema (~1.5 kB). Flushing every 0.1 s, as a live viewer wants, gave the
demo's recording ~5 rows a chunk, half of its bytes schema, and a file rerun's web viewer could not
open in minutes. So the batching follows the sinks:

* ``FILE`` (an ``.rrd`` and no viewer, or memory only): column buffers leave every 10 s of wall
  time (or as soon as one holds ``max_rows``), and rerun's own batcher (the ``rr.log`` rows:
  events, trails, link health) ticks every 10 s. A crash loses at most those 10 s of the
  ``.rrd``; the ``.tlog`` (flushed every 50 ms) rebuilds it with ``shapeshifter replay``.
* ``LIVE`` (a viewer watches): buffers leave every 0.1 s, rerun's batcher keeps its default. With
  an ``.rrd`` as well, :func:`compact_rrd` rewrites it once the recording is closed
  (``rerun rrd optimize --profile live``: chunks merged up to 4096 rows, both stores kept).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
from dataclasses import dataclass
from datetime import timedelta
from pathlib import Path

import rerun as rr

from shapeshifter.children import SpawnError, spawn

MAX_ROWS = 4096  # rows a chunk may hold: rerun's own LIVE optimisation profile


@dataclass(frozen=True, slots=True)
class Batching:
    """``flush_interval_s``: wall time between flushes of the column buffers; ``max_rows``: a buffer
    this full leaves at the next tick; ``batcher_tick_s``: rerun's batcher period (None: rerun's
    default); ``compact_on_close``: rewrite the ``.rrd`` with large chunks when it is closed."""

    name: str
    flush_interval_s: float
    max_rows: int = MAX_ROWS
    batcher_tick_s: float | None = None
    compact_on_close: bool = False

    def batcher_config(self) -> rr.ChunkBatcherConfig | None:
        if self.batcher_tick_s is None:
            return None
        return rr.ChunkBatcherConfig(
            flush_tick=timedelta(seconds=self.batcher_tick_s), flush_num_bytes=8 << 20
        )


FILE = Batching("file", flush_interval_s=10.0, batcher_tick_s=10.0)
LIVE = Batching("live", flush_interval_s=0.1)
LIVE_AND_FILE = Batching("live+file", flush_interval_s=0.1, compact_on_close=True)


def batching_for(save: Path | None, viewer: bool) -> Batching:
    """The batching for these sinks: a viewer wants 0.1 s, a file alone wants large chunks."""
    if not viewer:
        return FILE
    return LIVE_AND_FILE if save is not None else LIVE


class CompactError(RuntimeError):
    """``rerun rrd optimize`` failed; the recording is left as it was."""


def compact_rrd(path: Path, rerun_cli: str, timeout_s: float = 600.0) -> Path:
    """Rewrite ``path`` in place with rerun's live profile (large chunks, same rows, blueprint
    kept). The new file is written beside it and renamed over it only when rerun succeeded."""
    tmp = path.with_name(path.name + ".compacting")
    argv = [rerun_cli, "rrd", "optimize", "--profile", "live", str(path), "-o", str(tmp)]
    with tempfile.TemporaryFile() as err:
        try:
            child = spawn(argv, name="rerun rrd optimize", stdout=subprocess.DEVNULL, stderr=err)
        except SpawnError as exc:
            raise CompactError(str(exc)) from None
        code = child.wait_exit(timeout_s)
        child.stop(grace_s=2.0)  # reaps it (and ends it if it overran the timeout)
        if code != 0 or not tmp.is_file():
            tmp.unlink(missing_ok=True)
            err.seek(0)
            tail = err.read().decode(errors="replace").strip().splitlines()[-3:]
            why = "timed out" if code is None else f"exited with {code}"
            raise CompactError(f"rerun rrd optimize {path}: {why}: {' / '.join(tail)}")
    os.replace(tmp, path)
    return path
