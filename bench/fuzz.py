"""Fuzz every receiving endpoint with random and mutated MAVLink frames; bounded; JSON last line.

    python bench/fuzz.py                       # 1,000,000 inputs over all endpoints
    python bench/fuzz.py --inputs 20000 --seconds 60 --targets companion_gcs,mission

Endpoints (``bench/fuzz_targets.py``): the SITL vehicle's API and GCS links, the companion's Cobot,
GCS and serial (pseudo-terminal) links, the GCS's decoder (with and without a signing key) and
session (fleet, recorder, tlog), a corrupted ``.tlog`` into replay, mission files. Each runs in a
worker process of its own, one after the other (the machine is shared): coverage-guided with
atheris when it imports (libFuzzer mutates the bytes; an input's first byte picks how they are
used: raw datagram, a frame whose length and CRC are made right so that a payload change reaches
the handlers, or a seed for ``mavlink_dialect.forge``'s structured mutations), else seeded random
mutations of ``forge`` alone. A crash is an exception that escaped the endpoint (or one it caught
and counted as its own failure); a hang is an input that took more than ``--input-timeout`` s
(10; the SITL's physics may compile on an input's first use of it, a few seconds), or a worker
that did not finish within its time (killed). After its inputs, each worker sends valid traffic
(``check``) and fails if it does not get through. Crashing inputs go to ``--artifacts``.

Last line: ``{"inputs": {endpoint: n}, "inputs_total", "crashes": {endpoint: n}, "hangs": {...},
"checks": {endpoint: "ok" | reason}, "engine", "wall_s"}``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
import os
import random
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

TARGET_NAMES = (
    "sitl_api", "sitl_gcs", "companion_cobot", "companion_gcs", "companion_serial",
    "gcs_decoder", "gcs_decoder_signed", "gcs_session", "replay", "mission",
)  # fmt: skip
# Relative input budgets: the slow endpoints (a file per input, a world tick) get fewer.
SHARE = {"replay": 0.3, "mission": 0.5, "sitl_api": 0.8, "sitl_gcs": 0.8}
INSTRUMENT = ["companion", "gcs", "mavlink_dialect", "sitl_models.vehicle", "sitl_models.sim_loop"]


class Worker:
    """Feeds one endpoint; keeps counts, the first crashes (deduplicated by where they raised)."""

    def __init__(self, name: str, artifacts: Path, input_timeout_s: float) -> None:
        import fuzz_targets

        self.name = name
        self.target = fuzz_targets.TARGETS[name]()
        self.crash_type = fuzz_targets.CrashError
        self.seeds = self.target.seeds() or []
        self.artifacts = artifacts
        self.input_timeout_s = input_timeout_s
        self.inputs = 0
        self.crashes = 0
        self.hangs = 0
        self.kinds: dict[str, dict[str, str]] = {}
        self.max_input_s = 0.0

    def run_one(self, data: bytes) -> None:
        """One input. It is never interrupted (a signal in the middle of numba compiling the
        physics would break it): one that takes longer than the timeout counts as a hang, one
        that never returns is a worker killed at its time limit."""
        self.inputs += 1
        t0 = time.perf_counter()
        try:
            self.target.feed(data)
        except Exception as exc:
            self.crashes += 1
            tb = traceback.extract_tb(exc.__traceback__)
            where = next(
                (
                    f"{Path(f.filename).name}:{f.lineno}"
                    for f in reversed(tb)
                    if "/bench/fuzz" not in f.filename
                ),
                "?",
            )
            self._keep(f"{type(exc).__name__} at {where}", data, traceback.format_exc(limit=-8))
        took = time.perf_counter() - t0
        self.max_input_s = max(self.max_input_s, took)
        if took > self.input_timeout_s:
            self.hangs += 1
            self._keep("hang", data, f"input took {took:.1f} s (limit {self.input_timeout_s} s)")

    def _keep(self, kind: str, data: bytes, detail: str) -> None:
        if kind in self.kinds or len(self.kinds) >= 20:
            return
        path = self.artifacts / f"{self.name}-{len(self.kinds)}.bin"
        path.write_bytes(data)
        self.kinds[kind] = {"input": str(path), "detail": detail[-1500:]}

    def finish(self, engine: str, wall_s: float) -> dict[str, Any]:
        try:
            self.target.check()
            check = "ok"
        except Exception as exc:
            check = f"{type(exc).__name__}: {exc}"
        self.target.close()
        return {
            "target": self.name, "engine": engine, "inputs": self.inputs, "crashes": self.crashes,
            "hangs": self.hangs, "max_input_s": round(self.max_input_s, 3), "check": check,
            "wall_s": round(wall_s, 1),
            "inputs_per_s": round(self.inputs / wall_s) if wall_s > 0 else 0, "kinds": self.kinds,
        }  # fmt: skip


def _fix_frame(data: bytes) -> bytes:
    """The bytes as a frame with its length field and CRC made right (a payload change gets in)."""
    from mavlink_dialect import forge

    if len(data) >= 12 and data[0] == forge.STX_V2:
        msgid = data[7] | data[8] << 8 | data[9] << 16
        payload = data[10 : 10 + min(255, len(data) - 12)]
        return forge.frame(msgid, payload, seq=data[4], sysid=data[5], compid=data[6],
                           incompat=data[2], compat=data[3]) + data[12 + len(payload):]  # fmt: skip
    if len(data) >= 8 and data[0] == forge.STX_V1:
        payload = data[6 : 6 + min(255, len(data) - 8)]
        return forge.frame(data[5], payload, v1=True, seq=data[2], sysid=data[3], compid=data[4])
    return data


def _shaped(worker: Worker, data: bytes) -> bytes:
    """How libFuzzer's bytes are used: by the first byte (raw, fixed frame, structured seed)."""
    if not data:
        return data
    mode, rest = data[0], data[1:]
    if worker.name in ("replay", "mission"):
        return rest if mode < 0x80 else worker.target.mutate(random.Random(rest), worker.seeds)
    if mode < 0x40:
        return rest
    if mode < 0xC0:
        return _fix_frame(rest)
    return worker.target.mutate(random.Random(rest), worker.seeds)


def run_worker(args: argparse.Namespace) -> int:
    logging.disable(logging.WARNING)  # the endpoints' own drop logs; errors still go through
    artifacts = Path(args.artifacts)
    artifacts.mkdir(parents=True, exist_ok=True)
    engine = args.engine
    atheris: Any = None
    if engine in ("auto", "atheris"):
        try:
            atheris = importlib.import_module("atheris")  # optional: pip install atheris
        except ImportError:
            if engine == "atheris":
                raise
            engine = "random"
        else:
            engine = "atheris"
    if engine == "atheris":
        # The physics is numba-compiled: it must not be instrumented (numba cannot compile the
        # coverage hooks), so it is imported first; what is imported inside the block is.
        import sitl_models.world  # noqa: F401

        with atheris.instrument_imports(include=INSTRUMENT):
            worker = Worker(args.worker, artifacts, args.input_timeout)
    else:
        worker = Worker(args.worker, artifacts, args.input_timeout)
    t0 = time.monotonic()
    deadline = t0 + args.seconds

    def done() -> None:
        out = worker.finish(engine, time.monotonic() - t0)
        Path(args.out).write_text(json.dumps(out))
        os._exit(0)

    if engine == "random":
        rng = random.Random(args.seed)
        while worker.inputs < args.inputs and time.monotonic() < deadline:
            worker.run_one(worker.target.mutate(rng, worker.seeds))
        done()
    corpus = Path(tempfile.mkdtemp(prefix=f"fuzz-corpus-{args.worker}-"))
    for i, s in enumerate(worker.seeds):
        (corpus / f"seed{i}").write_bytes(bytes((0x80,)) + s)

    def one(data: bytes) -> None:
        worker.run_one(_shaped(worker, data))
        if worker.inputs >= args.inputs or time.monotonic() >= deadline:
            done()

    atheris.Setup(
        [sys.argv[0], f"-seed={args.seed + 1}", "-max_len=1024", "-rss_limit_mb=4096",
         f"-artifact_prefix={artifacts}/", "-report_slow_units=60",
         f"-timeout={int(args.input_timeout * 6) + 1}", str(corpus)],
        one,
    )  # fmt: skip
    atheris.Fuzz()
    return 0


def run_all(args: argparse.Namespace) -> int:
    names = [n.strip() for n in args.targets.split(",")] if args.targets else list(TARGET_NAMES)
    unknown = set(names) - set(TARGET_NAMES)
    if unknown:
        print(f"fuzz: unknown targets {sorted(unknown)}; known: {', '.join(TARGET_NAMES)}", file=sys.stderr)
        return 2
    shares = [SHARE.get(n, 1.0) for n in names]
    total_share = sum(shares)
    budget = {n: max(1, round(args.inputs * s / total_share)) for n, s in zip(names, shares, strict=True)}
    seconds = {n: args.seconds * s / total_share for n, s in zip(names, shares, strict=True)}
    artifacts = Path(args.artifacts)
    results: dict[str, dict[str, Any]] = {}
    t0 = time.monotonic()
    for name in names:
        out = Path(tempfile.mkstemp(prefix=f"fuzz-{name}-", suffix=".json")[1])
        cmd = [
            sys.executable, str(Path(__file__).resolve()), "--worker", name, "--inputs", str(budget[name]),
            "--seconds", f"{seconds[name]:.1f}", "--engine", args.engine, "--seed", str(args.seed),
            "--input-timeout", str(args.input_timeout), "--artifacts", str(artifacts), "--out", str(out),
        ]  # fmt: skip
        # Start-up (instrumenting the imports, the SITL's physics compiling once: a minute or more
        # on a loaded machine) and the check come on top of the fuzzing time.
        limit_s = 1.2 * seconds[name] + 300.0
        w0 = time.monotonic()
        try:
            proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=limit_s, check=False)
            rc, err = proc.returncode, proc.stderr
        except subprocess.TimeoutExpired as exc:
            rc, err = (
                -9,
                (exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) else "",
            )
        try:
            res = json.loads(out.read_text())
        except ValueError:
            # No report: the worker died (libFuzzer's timeout or out-of-memory, a native crash).
            hang = rc == -9 or "ALARM: working on the last Unit" in err
            res = {"target": name, "inputs": 0, "crashes": 0 if hang else 1, "hangs": 1 if hang else 0,
                   "check": f"worker exited {rc}", "detail": err[-2000:]}  # fmt: skip
        out.unlink(missing_ok=True)
        res["worker_wall_s"] = round(time.monotonic() - w0, 1)
        results[name] = res
        print(json.dumps({k: v for k, v in res.items() if k != "kinds"}), file=sys.stderr, flush=True)
        for kind, info in res.get("kinds", {}).items():
            print(f"  {name}: {kind}: {info['input']}\n{info['detail']}", file=sys.stderr)
    summary = {
        "inputs": {n: r["inputs"] for n, r in results.items()},
        "inputs_total": sum(r["inputs"] for r in results.values()),
        "crashes": {n: r["crashes"] for n, r in results.items()},
        "hangs": {n: r["hangs"] for n, r in results.items()},
        "checks": {n: r["check"] for n, r in results.items()},
        "inputs_per_s": {n: r.get("inputs_per_s", 0) for n, r in results.items()},
        "engine": sorted({str(r.get("engine", "?")) for r in results.values()}),
        "wall_s": round(time.monotonic() - t0, 1),
    }
    print(json.dumps(summary))
    bad = any(r["crashes"] or r["hangs"] or r["check"] != "ok" for r in results.values())
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--inputs", type=int, default=1_000_000, help="inputs in all (1,000,000)")
    p.add_argument("--seconds", type=float, default=1800.0, help="wall-time budget in all (1800 s)")
    p.add_argument("--targets", default="", help=f"comma-separated subset of: {', '.join(TARGET_NAMES)}")
    p.add_argument("--engine", choices=("auto", "atheris", "random"), default="auto")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--input-timeout", type=float, default=10.0, help="a hang: one input longer than this [s]")
    p.add_argument("--artifacts", default=str(Path(tempfile.gettempdir()) / "shapeshifter-fuzz"))
    p.add_argument("--worker", help=argparse.SUPPRESS)
    p.add_argument("--out", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.inputs < 1 or args.seconds <= 0:
        p.error("--inputs must be >= 1 and --seconds > 0")
    return run_worker(args) if args.worker else run_all(args)


if __name__ == "__main__":
    sys.exit(main())
