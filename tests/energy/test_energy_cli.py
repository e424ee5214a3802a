"""``shapeshifter energy``: what it prints and what it writes, read back (CSV, JSON, PNG, .rrd)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk as rrc
from matplotlib.image import imread

from companion.airframe import load_airframe
from shapeshifter.cli import main
from sitl_models.energy.model import build_model
from sitl_models.energy.optimum import optimum
from sitl_models.energy.sweep import heatmap

CFG = load_airframe("titan")


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = main(["energy", *argv])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_optimum_json_prints_result_and_inputs(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = _run(capsys, "optimum", "--mode", "roll", "--slope-deg", "0.5", "--crr", "0.05", "--json")
    assert rc == 0
    doc = json.loads(out)
    ref = optimum(build_model(CFG), "roll", 0.5, 0.05)
    assert doc["optimal_speed_m_s"] == pytest.approx(ref.speed_m_s)
    assert doc["power_W"] == pytest.approx(ref.power_W)
    assert doc["max_range_km"] == pytest.approx(ref.range_km)
    assert doc["max_range_km_with_paper_energy"] == pytest.approx(ref.range_km * 870000.0 / 87120.0)
    assert doc["inputs"]["slope_deg"] == 0.5
    assert doc["inputs"]["crr"] == 0.05
    assert doc["inputs"]["world"] == "titan"
    assert doc["inputs"]["battery"]["capacity_energy_J"] == pytest.approx(87120.0)
    assert doc["inputs"]["options"]["roll_inflow"] == "kinematic"


def test_optimum_takes_set_overrides_and_model_options(capsys: pytest.CaptureFixture[str]) -> None:
    _, base, _ = _run(capsys, "optimum", "--mode", "fly", "--json")
    _, heavy, _ = _run(capsys, "optimum", "--mode", "fly", "--json", "--set", "cobot.mass_kg=1.2")
    _, paper, _ = _run(capsys, "optimum", "--mode", "fly", "--json", "--battery-energy", "paper")
    b, h, p = json.loads(base), json.loads(heavy), json.loads(paper)
    assert h["power_W"] > b["power_W"]
    assert h["inputs"]["overrides"] == ["cobot.mass_kg=1.2"]
    assert p["max_range_km"] == pytest.approx(b["max_range_km"] * 870000.0 / 87120.0)
    rc, text, _ = _run(capsys, "optimum", "--mode", "roll", "--world", "earth")
    assert rc == 0
    assert "roll on earth" in text
    assert "km" in text


@pytest.mark.parametrize(
    ("argv", "word"),
    [(["optimum", "--mode", "roll", "--slope-deg", "nan"], "slope"),
     (["optimum", "--mode", "roll", "--crr", "-1"], "crr"),
     (["optimum", "--mode", "fly", "--set", "cobot.nope=1"], "nope"),
     (["optimum", "--mode", "fly", "--phi-samples", "1"], "phi_samples"),
     ([], "usage")],
)  # fmt: skip
def test_bad_input_is_a_message_and_exit_2(
    capsys: pytest.CaptureFixture[str], argv: list[str], word: str
) -> None:
    rc, out, err = _run(capsys, *argv)
    assert rc == 2
    assert word in err
    assert out == ""


def test_sweep_writes_figures_numbers_and_a_recording(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out_dir = tmp_path / "energy"
    rc, text, _ = _run(capsys, "sweep", "--out", str(out_dir), "--n-slope", "24", "--n-crr", "18",
                       "--transition-points", "3")  # fmt: skip
    assert rc == 0
    assert "written to" in text
    doc = json.loads((out_dir / "energy.json").read_text())
    ref = optimum(build_model(CFG), "roll", 0.0, 0.01)
    assert doc["range_vs_velocity"]["roll"]["max_range_km"] == pytest.approx(ref.range_km, rel=1e-9)
    assert doc["heatmap"]["n_slope"] == 24
    assert doc["zero_contour_slope_deg_crr"], "the paper's window holds a zero contour"

    with (out_dir / "heatmap.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 24 * 18
    hm = heatmap(build_model(CFG), np.linspace(-0.5, 2.0, 24), np.linspace(0.01, 0.2, 18))
    last = rows[-1]
    assert float(last["slope_deg"]) == pytest.approx(2.0)
    assert float(last["crr"]) == pytest.approx(0.2)
    assert float(last["diff_km"]) == pytest.approx(hm.diff_m[-1, -1] / 1e3, rel=1e-7)
    with (out_dir / "range_vs_velocity.csv").open() as fh:
        curve = list(csv.DictReader(fh))
    best = max(float(r["roll_range_km"]) for r in curve if r["roll_range_km"])
    assert best <= ref.range_km * (1 + 1e-12)
    assert best == pytest.approx(ref.range_km, rel=2e-3)

    for name in ("range_vs_velocity.png", "heatmap.png", "transition.png"):
        img = imread(out_dir / name)
        assert img.ndim == 3
        assert img.shape[0] > 300
        assert float(img[..., :3].std()) > 0.05  # not a blank canvas

    chunks = list(rrc.RrdReader(out_dir / "energy.rrd").stream())
    paths = {c.entity_path for c in chunks}
    assert {"/range_vs_speed/roll_km", "/range_vs_speed/fly_km", "/heatmap/range_diff_km",
            "/heatmap/zero_contour", "/figures/heatmap", "/summary"} <= paths  # fmt: skip
    optimum_path = "/range_vs_speed/roll_optimum_km"
    roll_series = [
        c.to_record_batch()
        for c in chunks
        if c.entity_path == optimum_path and "speed_um_s" in c.timeline_names
    ]
    assert len(roll_series) == 1
    batch = roll_series[0]
    speed = batch.column("speed_um_s").to_pylist()[0] / 1e6
    value = batch.column("Scalars:scalars").to_pylist()[0][0]
    assert speed == pytest.approx(ref.speed_m_s, abs=1e-6)
    assert value == pytest.approx(ref.range_km, rel=1e-9)
    tensor = next(c.to_record_batch() for c in chunks if c.entity_path == "/heatmap/range_diff_km")
    data = tensor.column("Tensor:data").to_pylist()[0][0]
    assert list(data["shape"]) == [18, 24]
    assert math.isfinite(doc["heatmap"]["seconds"])
