"""A planned route in the demo: the planner's energy per run beside what the phase measured.

A mission such as ``gcs/missions/titan_crossing.toml`` plans a route (``route``) and carries it out
one run per phase (``go run=I``: consecutive segments of one mode). For each such phase the
planned energy is the run's segments plus the transitions it performs (a roll run's start and
stop ramps, the undock that opens a fly run and the dock that closes it: ``gcs/planner/plan.py``'s
model), the measured energy the sum of both
Cobots' power-model energy over the phase (:mod:`gcs.demo.meter`). The totals set the plan against
the planner's always-roll and always-fly figures for the same leg.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from gcs.operator.mission_file import Step

from .mission import go_run
from .report import PhaseRecord

if TYPE_CHECKING:
    from gcs.planner.plan import Plan

TOLERANCE = 0.15  # planned against measured energy per run (issue 15's goal)


def _nan_none(x: float | None) -> float | None:
    return x if x is not None and math.isfinite(x) else None


def route_figures(
    plan: Plan, phases: Sequence[tuple[str, tuple[Step, ...]]], records: Sequence[PhaseRecord]
) -> dict[str, Any]:
    """Per run: mode, ends, distance, planned and measured energy (J, the pair), their error."""
    from gcs.planner.replan import mode_runs, run_timelines

    runs = mode_runs(plan)
    ends = [line[-1] for line in run_timelines(plan)]  # each run's planned (time, energy)
    planned = [e for _, e in ends]
    planned_s = [t for t, _ in ends]
    by_key = {r.key: r for r in records}
    phase_of_run = {go_run(s): key for key, steps in phases for s in steps if go_run(s) > 0}
    rows: list[dict[str, Any]] = []
    for i, run in enumerate(runs, 1):
        key = phase_of_run.get(i)
        rec = by_key.get(key) if key is not None else None
        measured = math.nan
        if rec is not None and rec.ran and rec.cobots:
            measured = sum(c.energy_J for c in rec.cobots)
        p = planned[i - 1]
        distance = sum(s.distance_m for s in run)
        err = (measured - p) / p if p > 0 and math.isfinite(measured) else math.nan
        rows.append(
            {
                "run": i,
                "phase": key,
                "mode": run[0].mode,
                "start_ne": run[0].start_ne,
                "end_ne": run[-1].end_ne,
                "distance_m": distance,
                "speed_m_s": sum(s.speed_m_s * s.distance_m for s in run) / max(distance, 1e-9),
                "planned_J": p,
                "measured_J": _nan_none(measured),
                "vehicle_s": rec.duration_s if rec is not None and rec.ran else None,
                "planned_s": planned_s[i - 1],
                "error_fraction": _nan_none(err),
                "within_tolerance": bool(math.isfinite(err) and abs(err) <= TOLERANCE),
            }
        )
    measured_total = sum(r["measured_J"] for r in rows if r["measured_J"] is not None)

    def saved(other: float | None) -> float | None:
        if other is None or not math.isfinite(other) or other <= 0:
            return None
        return (other - plan.total_energy_J) / other

    return {
        "modes": [r["mode"] for r in rows],
        "runs": rows,
        "planned_J": plan.total_energy_J,
        "planned_s": plan.total_time_s,
        "measured_J": measured_total if all(r["measured_J"] is not None for r in rows) else None,
        "always_roll_J": _nan_none(plan.always_roll_J),
        "always_fly_J": _nan_none(plan.always_fly_J),
        "saved_vs_always_roll_fraction": saved(plan.always_roll_J),
        "saved_vs_always_fly_fraction": saved(plan.always_fly_J),
        "tolerance": TOLERANCE,
        "all_within_tolerance": bool(rows) and all(r["within_tolerance"] for r in rows),
    }
