"""The mission report from per-phase records: headline figures, invariants, files (pure)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from gcs.demo.report import (
    CobotPhase,
    MissionMeta,
    PhaseRecord,
    build_report,
    render_markdown,
    slope_deg,
    summarise,
    write_report,
)


def _cobot(sysid: int, dist: float, energy: float, **kw: object) -> CobotPhase:
    base: dict[str, object] = {
        "sysid": sysid,
        "distance_m": dist,
        "displacement_m": dist,
        "energy_J": energy,
        "battery_start_pct": 99.0,
        "battery_end_pct": 98.5,
        "energy_remaining_J": 86_000.0,
    }
    base.update(kw)
    return CobotPhase(**base)  # type: ignore[arg-type]


def _mission(roll_end_north_m: float = 99.0, landed: bool = True) -> list[PhaseRecord]:
    fly = PhaseRecord(
        "survey",
        "survey",
        "fly",
        True,
        duration_s=30.0,
        cobots=(_cobot(1, 20.0, 120.0), _cobot(2, 30.0, 130.0)),
    )
    dock = PhaseRecord(
        "dock",
        "dock",
        "dock",
        True,
        cobots=(_cobot(1, 4.0, 70.0, docked_at_end=True), _cobot(2, 3.0, 4.0, docked_at_end=True)),
    )
    roll = PhaseRecord(
        "roll",
        "roll",
        "roll",
        True,
        duration_s=200.0,
        cobots=(_cobot(1, 100.0, 110.0, docked_at_end=True), _cobot(2, 100.0, 130.0, docked_at_end=True)),
        pair_start_ned_m=(0.0, 0.5, 0.0),
        pair_end_ned_m=(roll_end_north_m, 0.5, -roll_end_north_m * math.tan(math.radians(0.3))),
        companion_rolled_m=100.0,
        planned_distance_m=100.0,
    )
    undock = PhaseRecord(
        "undock", "undock", "undock", True, cobots=(_cobot(1, 2.0, 20.0), _cobot(2, 0.5, 2.0))
    )
    back = PhaseRecord(
        "return",
        "return",
        "fly",
        landed,
        "" if landed else "step 26 failed",
        duration_s=100.0,
        cobots=(
            _cobot(1, 100.0, 400.0, landed_at_end=landed, battery_end_pct=97.25),
            _cobot(2, 100.0, 450.0, landed_at_end=landed, armed_at_end=not landed),
        ),
    )
    return [fly, dock, roll, undock, back]


def test_headline_figures_and_invariants() -> None:
    s = summarise(_mission(), 100.0)
    assert s["ok"]
    assert s["phases_ok"] == 5
    assert s["both_landed"]
    assert s["docked"]
    assert s["undocked"]
    assert s["rolled_m"] == pytest.approx(math.hypot(99.0, 99.0 * math.tan(math.radians(0.3))))
    assert s["roll_error_fraction"] == pytest.approx(abs(s["rolled_m"] - 100.0) / 100.0)
    assert s["roll_within_tolerance"]
    # Rolling per Cobot: (110 + 130) / 2 over the pair's displacement; flying: pooled over fly phases.
    assert s["rolling_J_per_m_per_cobot"] == pytest.approx(120.0 / s["rolled_m"])
    assert s["flying_J_per_m_per_cobot"] == pytest.approx((120 + 130 + 400 + 450) / (20 + 30 + 100 + 100))
    assert s["rolling_cheaper"]
    assert s["roll_slope_deg"] == pytest.approx(0.3)
    assert s["final_battery_pct"] == {"1": 97.25, "2": 98.5}


def test_a_roll_off_the_plan_and_a_failed_landing_are_reported() -> None:
    s = summarise(_mission(roll_end_north_m=90.0, landed=False), 100.0)
    assert not s["ok"]
    assert s["phases_ok"] == 4
    assert not s["roll_within_tolerance"]
    assert not s["both_landed"]


def test_not_run_phases_and_missing_energy_give_no_figures() -> None:
    phases = [
        PhaseRecord(
            "survey", "survey", "fly", False, "step 2 arm: refused", cobots=(_cobot(1, 0.0, math.nan),)
        ),
        PhaseRecord("roll", "roll", "roll", False, "not run", ran=False),
    ]
    s = summarise(phases, 100.0)
    assert not s["ok"]
    assert not s["docked"]
    assert not s["both_landed"]
    assert s["rolled_m"] is None
    assert s["rolling_J_per_m_per_cobot"] is None
    assert s["flying_J_per_m_per_cobot"] is None
    assert not s["rolling_cheaper"]


def test_slope_of_a_displacement() -> None:
    assert slope_deg((0.0, 0.0, 0.0), (10.0, 0.0, -10.0)) == pytest.approx(45.0)
    assert slope_deg((0.0, 0.0, 0.0), (0.0, 0.0, -1.0)) != slope_deg((0.0, 0.0, 0.0), (0.0, 0.0, -1.0))  # NaN


def test_files_are_strict_json_and_markdown_with_the_reasons(tmp_path: Path) -> None:
    meta = MissionMeta(
        "titan_demo", "titan", "sotra-flank", 0, 100.0, 2.5, "2026-01-01T00:00:00Z", 110.0, 370.0
    )
    phases = _mission(landed=False)
    report = build_report(meta, phases, {"flying_J_per_m_per_cobot_best": 3.29, "nan_value": math.nan})
    j, m = write_report(tmp_path, report)
    back = json.loads(j.read_text(), parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))
    assert back["summary"]["both_landed"] is False
    assert back["model"]["nan_value"] is None
    assert back["phases"][2]["pair_displacement_m"] == pytest.approx(back["summary"]["rolled_m"])
    assert back["phases"][0]["cobots"][0]["J_per_m"] == pytest.approx(6.0)
    text = m.read_text()
    assert text == render_markdown(back)
    assert "**FAILED**" in text
    assert "step 26 failed" in text
    assert "| both Cobots landed and disarmed at the end | **no** |" in text
