"""``shapeshifter campaign`` for real on a local Ray: docking attempts on free ports, read back.

Kept small for a shared 2-core machine: 4 docking attempts on 2 workers, lockstep; a second
campaign where one run crashes (the companion refuses an impossible descent rate) and one hangs
(the run's process stops itself with SIGSTOP with its SITL and companion up, so only the per-run
wall cap ends it, and its children are stopped by their process groups), both recorded as
failures with their reasons while the others finish. The hung run gets its own 30 s wall cap
(``--fault 1=hang:30``), the others the campaign's 240 s, so the test does not wait 240 s.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from gcs.campaign.inputs import Ranges, draw
from gcs.campaign.summary import read_csv, read_rrd_series

pytest.importorskip("ray")
pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(1200)]
ROOT = Path(__file__).resolve().parents[2]


def _campaign(out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [
            sys.executable,
            "-m",
            "shapeshifter.cli",
            "campaign",
            "docking",
            "--workers",
            "2",
            "--out",
            str(out),
            "--no-progress",
            "--max-offset-m",
            "1.0",
            "--vehicle-timeout-s",
            "120",
            *extra,
        ],
        check=False,
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1100,
    )


def test_draw_is_per_run_and_reproducible() -> None:
    a = draw(4, 7, Ranges(1.5, (0.1, 0.3)))
    b = draw(8, 7, Ranges(1.5, (0.1, 0.3)))
    assert a == b[:4]  # run k's inputs do not depend on how many runs there are
    assert len({s.noise_seed for s in b}) == 8
    assert all(s.offset_m <= 1.5 + 1e-9 and 0.1 <= s.descent_rate_m_s <= 0.3 for s in b)


def test_a_hang_fault_may_carry_its_own_wall_cap() -> None:
    specs = draw(3, 5, Ranges(1.0, (0.1, 0.4)), faults={0: "crash", 1: "hang:30"})
    assert [(s.fault, s.wall_cap_s) for s in specs] == [("crash", 0.0), ("hang", 30.0), ("", 0.0)]
    assert specs[1].offset_m == draw(3, 5, Ranges(1.0, (0.1, 0.4)))[1].offset_m  # inputs unchanged


def test_small_campaign_docks_and_reads_back(tmp_path: Path) -> None:
    out = tmp_path / "c"
    proc = _campaign(out, "--runs", "4", "--seed", "3")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rows = read_csv(out / "runs.csv")
    assert [int(r["run"]) for r in rows] == [0, 1, 2, 3]
    specs = draw(4, 3, Ranges(1.0, (0.1, 0.4)))
    for row, spec in zip(rows, specs, strict=True):
        assert int(row["noise_seed"]) == spec.noise_seed
        assert float(row["descent_rate_m_s"]) == pytest.approx(spec.descent_rate_m_s)
        assert row["outcome"] == "success", row["reason"]
        assert 0.0 < float(row["dock_s"]) < 90.0
        assert float(row["energy_J"]) > 0.0
        assert float(row["vehicle_s"]) > float(row["dock_s"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["runs"] == 4
    assert summary["success_rate"] == 1.0
    assert sum(b["runs"] for b in summary["by_offset"]) == 4
    assert (out / "success_vs_offset.png").stat().st_size > 1000
    rates = read_rrd_series(out / "campaign.rrd", "/campaign/success_rate")
    assert [v for _t, v in rates] == [b["success_rate"] for b in summary["by_offset"]]
    assert len(read_rrd_series(out / "campaign.rrd", "/campaign/run_outcome")) == 4


def test_crashed_and_hung_runs_are_failures_with_reasons(tmp_path: Path) -> None:
    out = tmp_path / "c"
    proc = _campaign(
        out, "--runs", "3", "--seed", "5", "--fault", "0=crash", "--fault", "1=hang:30", "--wall-cap-s", "240"
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rows = {int(r["run"]): r for r in read_csv(out / "runs.csv")}
    assert sorted(rows) == [0, 1, 2]
    assert rows[0]["outcome"] == "failure"
    assert "dock-descent-rate" in rows[0]["reason"]  # the companion's own refusal, passed on
    assert rows[1]["outcome"] == "failure"
    assert rows[1]["reason"].startswith("hung: no result within the wall cap of 30 s")
    assert rows[2]["outcome"] == "success", rows[2]["reason"]
