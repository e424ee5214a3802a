"""The runs of a campaign on Ray: one task per run, the rows as they come, nothing lost.

``ray.init()`` starts a local Ray with ``num_cpus=workers`` (one run a CPU: each run is a SITL, a
companion and a GCS, and lockstep ties them together), or joins ``address`` (``auto`` or
``ray://host:10001``) -- campaigns across machines, each worker machine with the project
installed. A task is :func:`gcs.campaign.isolate.run_isolated`, which itself never raises for a
failed run and kills a hung one at its wall cap; if a worker dies anyway (OOM, a node lost) the
task's error becomes a failure row with the reason, and a task that does not come back within
its wall cap plus a margin after it could have started is cancelled (``ray.cancel(force=True)``)
and recorded as hung.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .inputs import RunSpec
from .isolate import COLUMNS, run_isolated

DRIVER_MARGIN_S = 120.0  # beyond a run's own wall cap before the driver cancels its task


def _task(
    spec_json: dict[str, Any], out: str, wall_cap_s: float, world: str, overrides: tuple[str, ...]
) -> dict[str, Any]:
    return run_isolated(RunSpec.from_json(spec_json), Path(out), wall_cap_s, world, overrides)


def failure_row(spec: RunSpec, out: Path, reason: str) -> dict[str, Any]:
    row: dict[str, Any] = dict.fromkeys(COLUMNS)
    row.update(spec.to_json())
    row.pop("vehicle_timeout_s", None)
    row.pop("wall_cap_s", None)
    row.update(
        offset_m=round(spec.offset_m, 3),
        outcome="failure",
        reason=reason,
        out=str(out),
        energy_J=math.nan,
        vehicle_s=math.nan,
        dock_s=math.nan,
        startup_wall_s=math.nan,
        wall_s=math.nan,
    )
    return row


def run_on_ray(
    specs: Sequence[RunSpec],
    out: Path,
    *,
    workers: int,
    wall_cap_s: float,
    address: str | None = None,
    world: str = "titan",
    overrides: tuple[str, ...] = (),
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> list[dict[str, Any]]:
    """Every run's row (in the order they finished); ``on_row`` is called for each as it comes."""
    import ray

    started_here = not ray.is_initialized()
    if started_here:
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False, configure_logging=False)
    remote = ray.remote(num_cpus=1, max_retries=0)(_task)
    refs: dict[Any, RunSpec] = {}
    for spec in specs:
        run_dir = str(out / "runs" / f"run_{spec.run:04d}")
        refs[remote.remote(spec.to_json(), run_dir, wall_cap_s, world, overrides)] = spec
    # A task may wait for a worker: the driver's cap grows with the queue ahead of it.
    slots = max(1, workers)
    deadline = {
        ref: time.monotonic() + (i // slots + 1) * (wall_cap_s + DRIVER_MARGIN_S)
        for i, ref in enumerate(refs)
    }
    rows: list[dict[str, Any]] = []
    pending = list(refs)
    try:
        while pending:
            done, pending = ray.wait(pending, num_returns=1, timeout=1.0)
            for ref in done:
                spec = refs[ref]
                run_out = out / "runs" / f"run_{spec.run:04d}"
                try:
                    row = ray.get(ref)
                except Exception as exc:  # the worker died, the task was cancelled, ...
                    row = failure_row(spec, run_out, f"lost worker: {type(exc).__name__}: {str(exc)[:300]}")
                rows.append(row)
                if on_row is not None:
                    on_row(row)
            now = time.monotonic()
            for ref in [r for r in pending if now > deadline[r]]:
                ray.cancel(ref, force=True)
                pending.remove(ref)
                spec = refs[ref]
                row = failure_row(
                    spec,
                    out / "runs" / f"run_{spec.run:04d}",
                    f"hung: the task did not return within {wall_cap_s + DRIVER_MARGIN_S:g} s "
                    "of its wall cap (Ray task cancelled)",
                )
                rows.append(row)
                if on_row is not None:
                    on_row(row)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)
        if started_here:
            ray.shutdown()
    return rows
