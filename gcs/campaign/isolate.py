"""One run isolated: :mod:`gcs.campaign.attempt` in its own process group, under a wall cap.

Whatever happens to the attempt -- it crashes, hangs, is killed -- :func:`run_isolated` returns a
row: the run's inputs, its outcome and the reason. A hung attempt is stopped at ``wall_cap_s``
(SIGTERM to its group, SIGKILL after a grace; ``shapeshifter.children``), and the SITL and
companion it started are stopped by their process groups from its ``pids.json``, so nothing it
started outlives it. Runs in a Ray worker (:mod:`gcs.campaign.runner`) or anywhere else.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

from shapeshifter.children import group_alive, spawn

from .inputs import RunSpec

ROOT = Path(__file__).resolve().parents[2]
COLUMNS = (
    "run",
    "campaign_seed",
    "noise_seed",
    "offset_north_m",
    "offset_east_m",
    "offset_m",
    "descent_rate_m_s",
    "mission",
    "fault",
    "outcome",
    "reason",
    "energy_J",
    "vehicle_s",
    "dock_s",
    "startup_wall_s",
    "wall_s",
    "exit_code",
    "out",
)


def _kill_groups(out: Path) -> None:
    try:
        pids = json.loads((out / "pids.json").read_text())
    except (OSError, ValueError):
        return
    for pid in pids.values():
        if isinstance(pid, int) and pid > 1 and group_alive(pid):
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pid, signal.SIGKILL)


def run_isolated(
    spec: RunSpec, out: Path, wall_cap_s: float, world: str = "titan", overrides: tuple[str, ...] = ()
) -> dict[str, Any]:
    """Run ``spec`` in a child process; its row (inputs and outcome), whatever became of it.
    ``wall_cap_s``: the campaign's cap, or the run's own (``spec.wall_cap_s``) if that is lower."""
    wall0 = time.monotonic()
    if 0.0 < spec.wall_cap_s < wall_cap_s:
        wall_cap_s = spec.wall_cap_s
    out.mkdir(parents=True, exist_ok=True)
    (out / "spec.json").write_text(json.dumps(spec.to_json()))
    row: dict[str, Any] = {
        **spec.to_json(),
        "offset_m": round(spec.offset_m, 3),
        "outcome": "failure",
        "reason": "",
        "energy_J": math.nan,
        "vehicle_s": math.nan,
        "dock_s": math.nan,
        "startup_wall_s": math.nan,
        "exit_code": None,
        "out": str(out),
    }
    row.pop("vehicle_timeout_s", None)
    row.pop("wall_cap_s", None)
    log = (out / "attempt.log").open("wb")
    try:
        child = spawn(
            [
                sys.executable,
                "-m",
                "gcs.campaign.attempt",
                str(out / "spec.json"),
                str(out),
                "--world",
                world,
            ],
            name=f"run{spec.run}",
            cwd=ROOT,
            stdout=log,
            stderr=log,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
    except OSError as exc:
        log.close()
        row.update(reason=f"cannot start the attempt: {exc}", wall_s=time.monotonic() - wall0)
        return row
    try:
        code = child.wait_exit(wall_cap_s)
        timed_out = code is None
        if timed_out:
            code = child.stop(grace_s=5.0)
    finally:
        child.stop(grace_s=1.0)  # idempotent; also when this worker is interrupted
        _kill_groups(out)
        log.close()
    row["exit_code"] = code
    try:
        result = json.loads((out / "result.json").read_text())
    except (OSError, ValueError):
        result = None
    if timed_out:
        row["reason"] = f"hung: no result within the wall cap of {wall_cap_s:g} s (killed)"
    elif result is None:
        tail = (out / "attempt.log").read_text(errors="replace").strip().splitlines()[-1:] or [""]
        row["reason"] = f"crashed: the attempt exited with code {code} without a result: {tail[0][:300]}"
    if result is not None:
        for key in ("energy_J", "vehicle_s", "dock_s", "startup_wall_s"):
            row[key] = result.get(key, math.nan)
        if not timed_out:
            row["outcome"] = result.get("outcome", "failure")
            row["reason"] = result.get("reason", "")
    row["wall_s"] = time.monotonic() - wall0
    for key in ("energy_J", "vehicle_s", "dock_s", "startup_wall_s", "wall_s"):
        if isinstance(row[key], float) and math.isfinite(row[key]):
            row[key] = round(row[key], 1 if key == "energy_J" else 3)
    return {k: row.get(k) for k in COLUMNS}
