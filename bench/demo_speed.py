"""How fast the demo mission runs end to end: `shapeshifter demo` (lockstep, recording on), timed.

    python bench/demo_speed.py                       # the full mission (100 m roll), <= 600 s wall
    python bench/demo_speed.py --roll-distance-m 10  # the short one the tests fly

Runs ``shapeshifter demo --no-progress`` as it ships (the SITL and the companion in lockstep, the
headless GCS in the demo's own process recording ``mission.rrd`` and ``mission.tlog``) into a
temporary folder, and meanwhile samples the CPU time of its three processes from
``/proc/PID/stat`` every ``--sample-s``: ``sitl`` and ``companion`` (the pids the demo prints when
it starts them), ``gcs`` (the demo process itself). The demo's own figure is read from its zombie
before it is reaped, so it is exact; the children's are the last sample before the demo stopped
them (``children_cpu_s_exact``, the demo's reaped-children time, says how much the samples miss).
Bounded: the demo's ``--wall-limit-s`` (default 600 s) and, should the demo hang, a stop of its
process group 60 s later.

Prints one JSON object last: ``wall_s`` (the demo's start to its report), ``vehicle_s`` (the
SITL's clock at the end), ``realtime_factor`` (their ratio), ``phases_wall_s``,
``phases_vehicle_s`` and ``realtime_factor_phases`` (the mission's phases only: no start-up or
clean-up), ``startup_s`` (until the SITL's clock runs), ``cpu_s`` and
``cpu_s_per_vehicle_s`` per process, ``ok`` (every phase passed), ``exit_code``, the load average.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from shapeshifter.children import Child, spawn  # noqa: E402

_TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")
_STARTED = re.compile(r"demo: started (\w+) \(pid (\d+)")
_CLOCK = re.compile(r"demo: SITL clock running ([0-9.]+) s after the start")


def proc_cpu_s(pid: int) -> tuple[float, float] | None:
    """(own, reaped children's) CPU seconds of ``pid`` from ``/proc/PID/stat``; None if gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    f = text[text.rindex(")") + 2 :].split()  # after "pid (comm) ": field 3 (state) is f[0]
    utime, stime, cutime, cstime = (int(x) for x in f[11:15])
    return (utime + stime) * _TICK_S, (cutime + cstime) * _TICK_S


class Sampler:
    """The last CPU time seen of each named pid, read every ``period_s`` on a thread."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self.pids: dict[str, int] = {}
        self.cpu_s: dict[str, float] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="cpu-sampler", daemon=True)

    def start(self) -> Sampler:
        self._thread.start()
        return self

    def sample(self) -> None:
        for name, pid in list(self.pids.items()):
            got = proc_cpu_s(pid)
            if got is not None:
                self.cpu_s[name] = got[0]

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            self.sample()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()


def _read(child: Child, sampler: Sampler, lines: list[str]) -> None:
    assert child.proc.stdout is not None
    for line in child.proc.stdout:
        lines.append(line.rstrip("\n"))
        m = _STARTED.search(line)
        if m:
            sampler.pids[m.group(1)] = int(m.group(2))


def run_demo(args: argparse.Namespace, out: Path) -> dict[str, Any]:
    argv = [
        sys.executable, "-m", "shapeshifter.cli", "demo", "--out", str(out), "--no-progress",
        "--roll-distance-m", f"{args.roll_distance_m:g}", "--wall-limit-s", f"{args.wall_limit_s:g}",
    ]  # fmt: skip
    sampler = Sampler(args.sample_s)
    lines: list[str] = []
    t0 = time.monotonic()
    child = spawn(argv, name="demo", cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    sampler.pids["gcs"] = child.pid
    sampler.start()
    reader = threading.Thread(target=_read, args=(child, sampler, lines), daemon=True)
    reader.start()
    code = child.wait_exit(args.wall_limit_s + 60.0)  # exited, not reaped: its zombie's stat is final
    sampler.stop()
    final = proc_cpu_s(child.pid)
    if code is None:
        print("demo_speed: the demo outlived its wall limit by 60 s; stopping it", file=sys.stderr)
    code = child.stop(grace_s=10.0)
    reader.join(timeout=5.0)
    wall_bench_s = time.monotonic() - t0
    if final is not None:
        sampler.cpu_s["gcs"] = final[0]
    report_path = out / "mission_report.json"
    if not report_path.exists():
        print("\n".join(lines[-30:]), file=sys.stderr)
        raise SystemExit(f"demo_speed: no {report_path} (demo exit code {code})")
    report = json.loads(report_path.read_text())
    clock = next((float(m.group(1)) for ln in lines if (m := _CLOCK.search(ln))), float("nan"))
    return {
        "report": report,
        "exit_code": code,
        "cpu_s": dict(sampler.cpu_s),
        "children_cpu_s_exact": final[1] if final is not None else float("nan"),
        "wall_bench_s": wall_bench_s,
        "startup_s": clock,
        "tail": lines[-3:],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--roll-distance-m", type=float, default=100.0, help="the demo's roll (default 100 m)")
    ap.add_argument("--wall-limit-s", type=float, default=600.0, help="the demo's wall limit (600 s)")
    ap.add_argument("--sample-s", type=float, default=0.1, help="CPU sampling period (0.1 s)")
    ap.add_argument("--keep", type=Path, default=None, help="write the demo's output here and keep it")
    a = ap.parse_args()
    load0 = os.getloadavg()[0]
    out = a.keep if a.keep is not None else Path(tempfile.mkdtemp(prefix="demo_speed_"))
    try:
        r = run_demo(a, out)
    finally:
        if a.keep is None:
            shutil.rmtree(out, ignore_errors=True)
    meta, phases = r["report"]["meta"], r["report"]["phases"]
    vehicle_s = float(meta["vehicle_s"])
    wall_s = float(meta["wall_s"])
    ph_wall = sum(float(p.get("wall_s") or 0.0) for p in phases)
    ph_veh = sum(float(p.get("duration_s") or 0.0) for p in phases)
    cpu = {k: round(v, 2) for k, v in sorted(r["cpu_s"].items())}
    per_s = {k: round(v / vehicle_s, 4) if vehicle_s > 0 else None for k, v in r["cpu_s"].items()}
    for line in r["tail"]:
        print(line)
    print(
        json.dumps(
            {
                "wall_s": round(wall_s, 2),
                "vehicle_s": round(vehicle_s, 2),
                "realtime_factor": round(vehicle_s / wall_s, 2) if wall_s > 0 else None,
                "phases_wall_s": round(ph_wall, 2),
                "phases_vehicle_s": round(ph_veh, 2),
                "realtime_factor_phases": round(ph_veh / ph_wall, 2) if ph_wall > 0 else None,
                "startup_s": round(r["startup_s"], 2),
                "cpu_s": cpu,
                "cpu_s_per_vehicle_s": dict(sorted(per_s.items())),
                "children_cpu_s_exact": round(r["children_cpu_s_exact"], 2),
                "roll_distance_m": a.roll_distance_m,
                "ok": bool(r["report"]["summary"]["ok"]),
                "exit_code": r["exit_code"],
                "wall_bench_s": round(r["wall_bench_s"], 2),
                "load_avg_1min_start": round(load0, 2),
                "load_avg_1min_end": round(os.getloadavg()[0], 2),
            }
        )
    )


if __name__ == "__main__":
    main()
