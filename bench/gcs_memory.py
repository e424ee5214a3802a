"""The GCS recorder's memory over a long recording: a ``.tlog`` replayed again and again.

    python bench/gcs_memory.py soak_out/soak.tlog --passes 8
    python bench/gcs_memory.py soak_out/soak.tlog --passes 8 --trim

Each pass feeds every record of the tlog through the live GCS's recorder (``gcs.app.new_recorder``
with the ``.rrd`` file sink the soak uses, ``FILE`` batching; the fleet, its alarms and the
periodic work as ``shapeshifter replay`` does), the wall times shifted by the tlog's span each pass
so the recording goes on in time. Prints the resident set (VmRSS) and Python's heap (tracemalloc,
with ``--tracemalloc``) after each pass; last line one JSON object: ``rss_mb`` per pass,
``growth_mb_per_pass`` after the first pass (the warm-up: buffers that fill and then stay), and the
records per pass.
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import gc
import json
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from companion.airframe.loader import load_airframe  # noqa: E402
from gcs.app import GcsOptions, new_recorder  # noqa: E402
from gcs.demo.launch import SYSIDS, TERRAIN  # noqa: E402
from gcs.link.decode import FrameDecoder  # noqa: E402
from gcs.recording.tlog import read_tlog  # noqa: E402
from gcs.session.sink import tick  # noqa: E402
from gcs.viz.batching import FILE  # noqa: E402


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def trim() -> None:
    """Hand the memory glibc's allocator holds free back to the system (every arena)."""
    ctypes.CDLL("libc.so.6").malloc_trim(0)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("tlog", type=Path)
    p.add_argument("--passes", type=int, default=6)
    p.add_argument("--tracemalloc", action="store_true", help="Python's heap after each pass too")
    p.add_argument(
        "--batcher-tick",
        type=float,
        default=None,
        metavar="S",
        help="rerun's batcher period for the file sink (default: FILE batching's 10 s)",
    )
    p.add_argument(
        "--trim",
        action="store_true",
        help="glibc malloc_trim(0) before each reading: the memory freed but kept by the "
        "allocator goes back to the system, so the RSS is what is still in use",
    )
    args = p.parse_args(argv)
    if args.passes < 2:
        p.error("--passes must be >= 2")
    records = list(read_tlog(args.tlog))
    if not records:
        p.error(f"{args.tlog}: no records")
    span_s = records[-1].t_wall_s - records[0].t_wall_s + 1.0
    cfg = load_airframe("titan", [])
    with tempfile.TemporaryDirectory() as tmp:
        save = Path(tmp) / "memory.rrd"
        batching = None
        if args.batcher_tick is not None:
            batching = dataclasses.replace(FILE, name="file-tick", batcher_tick_s=args.batcher_tick)
        rec = new_recorder(cfg, GcsOptions(connect="udpin:127.0.0.1:0", save_rrd=save, terrain=TERRAIN,
                                           cobots=SYSIDS, batching=batching))  # fmt: skip
        if args.tracemalloc:
            tracemalloc.start(1)
        rss: list[float] = []
        heap: list[float] = []
        wall0 = time.monotonic()
        for k in range(args.passes):
            decoder = FrameDecoder()
            rec.counters = decoder.counters
            for r in records:
                t = r.t_wall_s + k * span_s
                for msg in decoder.decode(r.frame):
                    rec.handle(msg, t)
                tick(rec.fleet, rec, t)
            gc.collect()
            if args.trim:
                trim()
            rss.append(round(rss_mb(), 1))
            if args.tracemalloc:
                heap.append(round(tracemalloc.get_traced_memory()[0] / 1e6, 1))
            print(f"gcs_memory: pass {k + 1}: RSS {rss[-1]} MB" + (f", heap {heap[-1]} MB" if heap else ""),
                  file=sys.stderr, flush=True)  # fmt: skip
        rec.close()
    out = {
        "records_per_pass": len(records),
        "passes": args.passes,
        "trim": args.trim,
        "batcher_tick_s": args.batcher_tick,
        "rss_mb": rss,
        "python_heap_mb": heap or None,
        "growth_mb_per_pass": round((rss[-1] - rss[0]) / (args.passes - 1), 2),
        "wall_s": round(time.monotonic() - wall0, 1),
    }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
