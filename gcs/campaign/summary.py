"""A campaign's outputs: the table (one row per run), the summary, the plot and the ``.rrd``.

``runs.csv`` always; ``runs.parquet`` too when pyarrow is installed. ``summary.json``: runs,
successes, the success rate, wall time, and the success rate per bin of approach offset (the top's
horizontal distance from the base when it is sent to dock). ``success_vs_offset.png``: that rate
per bin with every run as a dot (1 success, 0 failure). ``campaign.rrd``: the same on the timeline
``offset_cm`` (``/campaign/success_rate`` per bin, ``/campaign/run_outcome`` per run).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .isolate import COLUMNS

OFFSET_TIMELINE = "offset_cm"


def write_table(rows: Sequence[dict[str, Any]], out: Path) -> list[Path]:
    """``runs.csv`` (and ``runs.parquet`` with pyarrow), rows ordered by run index."""
    ordered = sorted(rows, key=lambda r: int(r["run"]))
    paths = [out / "runs.csv"]
    with paths[0].open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(COLUMNS))
        w.writeheader()
        for r in ordered:
            w.writerow({k: r.get(k) for k in COLUMNS})
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return paths
    table = pa.Table.from_pylist([{k: _plain(r.get(k)) for k in COLUMNS} for r in ordered])
    pq.write_table(table, out / "runs.parquet")
    paths.append(out / "runs.parquet")
    return paths


def _plain(v: Any) -> Any:
    return str(v) if v is not None and not isinstance(v, int | float | str) else v


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def offset_bins(rows: Sequence[dict[str, Any]], width_m: float) -> list[dict[str, Any]]:
    """Success rate per offset bin ``[k w, (k+1) w)``; bins without a run are left out."""
    bins: dict[int, list[bool]] = {}
    for r in rows:
        off = float(r["offset_m"])
        if math.isfinite(off):
            bins.setdefault(int(off // width_m), []).append(r["outcome"] == "success")
    return [
        {
            "offset_from_m": round(k * width_m, 3),
            "offset_to_m": round((k + 1) * width_m, 3),
            "runs": len(v),
            "successes": sum(v),
            "success_rate": sum(v) / len(v),
        }
        for k, v in sorted(bins.items())
    ]


def summarise(rows: Sequence[dict[str, Any]], wall_s: float, workers: int, bin_m: float) -> dict[str, Any]:
    ok = [r for r in rows if r["outcome"] == "success"]
    reasons: dict[str, int] = {}
    for r in rows:
        if r["outcome"] != "success":
            key = str(r["reason"]).split(" -- ")[-1][:120]
            reasons[key] = reasons.get(key, 0) + 1
    return {
        "runs": len(rows),
        "successes": len(ok),
        "success_rate": len(ok) / len(rows) if rows else math.nan,
        "wall_s": round(wall_s, 1),
        "workers": workers,
        "run_wall_s_mean": _mean([float(r["wall_s"]) for r in rows]),
        "dock_s_mean": _mean([float(r["dock_s"]) for r in ok]),
        "energy_J_mean": _mean([float(r["energy_J"]) for r in ok]),
        "by_offset": offset_bins(rows, bin_m),
        "failure_reasons": reasons,
    }


def _mean(xs: Sequence[float]) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return round(sum(xs) / len(xs), 3) if xs else math.nan


def plot(rows: Sequence[dict[str, Any]], summary: dict[str, Any], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    bins = summary["by_offset"]
    if bins:
        width = bins[0]["offset_to_m"] - bins[0]["offset_from_m"]
        ax.bar(
            [b["offset_from_m"] for b in bins],
            [b["success_rate"] for b in bins],
            width=width * 0.9,
            align="edge",
            alpha=0.4,
            label="success rate per bin",
        )
        for b in bins:
            ax.text(b["offset_from_m"] + width / 2, 1.04, f"n={b['runs']}", ha="center", fontsize=8)
    ax.scatter(
        [float(r["offset_m"]) for r in rows],
        [1.0 if r["outcome"] == "success" else 0.0 for r in rows],
        marker="o",
        color="k",
        s=14,
        label="runs (1 docked, 0 failed)",
    )
    ax.set_xlabel("approach offset: top's horizontal distance from the base at the dock command [m]")
    ax.set_ylabel("docking success rate")
    ax.set_ylim(-0.1, 1.15)
    ax.set_title(f"{summary['runs']} runs, {summary['successes']} docked ({summary['success_rate']:.0%})")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_rrd(rows: Sequence[dict[str, Any]], summary: dict[str, Any], path: Path) -> Path:
    import rerun as rr

    rec = rr.RecordingStream("shapeshifter_campaign")
    rec.set_sinks(rr.FileSink(str(path)))
    for b in summary["by_offset"]:
        rec.set_time(OFFSET_TIMELINE, sequence=round(b["offset_from_m"] * 100))
        rec.log("/campaign/success_rate", rr.Scalars(float(b["success_rate"])))
        rec.log("/campaign/runs_in_bin", rr.Scalars(float(b["runs"])))
    for r in sorted(rows, key=lambda r: float(r["offset_m"])):
        rec.set_time(OFFSET_TIMELINE, sequence=round(float(r["offset_m"]) * 100))
        rec.log("/campaign/run_outcome", rr.Scalars(1.0 if r["outcome"] == "success" else 0.0))
    rec.flush()
    rec.disconnect()
    return path


def read_rrd_series(path: Path, entity: str) -> list[tuple[int, float]]:
    """(offset_cm, value) rows of one of :func:`write_rrd`'s entities, read back with rerun."""
    from rerun.chunk import RrdReader

    out: list[tuple[int, float]] = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path != entity or chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        col = next(n for n in names if n.endswith("Scalars:scalars"))
        for t, v in zip(
            batch.column(OFFSET_TIMELINE).to_pylist(), batch.column(col).to_pylist(), strict=True
        ):
            if v is not None:
                out.append((int(t), float(v[0])))
    return sorted(out)
