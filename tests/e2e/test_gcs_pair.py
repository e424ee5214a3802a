"""The whole chain on free ports: the SITL (lockstep), the companion (lockstep) and the GCS CLI
with a mission file that takes off, docks, rolls 3 m by distance, undocks and lands, with MAVLink 2
signing on every link (one key for the SITL, the companion and the GCS: no frame is rejected on
the way). The recording shows the pair: configuration transitions, the docked cylinder while
docked, the pair's body rate in P following the setpoint, the rolled distance, the PEM states."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from chain import ROOT, Chain, free_ports

from gcs.viz.readback import read_recording

pytestmark = [pytest.mark.sitl, pytest.mark.slow]

MISSION = """
[mission]
name = "pair"
timeout_s = 60

[[step]]
until = "heard(1) and heard(2) and config() == 'SINGLE_FLIGHT'"

[[step]]
command = "arm"
args = [1]
until = "armed(1)"
retry_s = 0.5

[[step]]
command = "takeoff"
args = [1]
kwargs = { alt_m = 3.0 }
until = "alt(1) > 2.7"

[[step]]
command = "hold"
args = [1]
until = "mode(1) == 'AUTO.LOITER' and speed(1) < 0.3"

[[step]]
command = "dock"
kwargs = { base = 2, top = 1, imu = 1 }
until = "config() == 'DOCKED' and docked(1) and docked(2)"
timeout_s = 120
retry_s = 1.0

[[step]]
command = "roll"
args = ["distance", 3.0]
kwargs = { rate_rad_s = 2.0 }
until = "config() == 'ROLLING'"
timeout_s = 10

[[step]]
until = "config() == 'DOCKED'"

[[step]]
command = "undock"
until = "config() == 'SINGLE_FLIGHT' and not docked(1) and not docked(2)"
timeout_s = 90
retry_s = 1.0

[[step]]
command = "land"
args = [1]
until = "landed(1) and disarmed(1)"
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, dict[str, Any], dict[str, Any]]:
    d = tmp_path_factory.mktemp("gcs_pair")
    gcs_port, c0, c1 = free_ports(3)
    (d / "pair.toml").write_text(MISSION)
    key = d / "link.key"
    assert (
        subprocess.run([sys.executable, "-m", "shapeshifter.cli", "keygen", str(key)], check=False).returncode
        == 0
    )
    signed = ["--key", str(key)]
    with Chain(d) as chain:
        chain.companion((c0, c1), gcs_port, args=["--stats", str(d / "companion.json"), *signed])
        sitl = chain.sitl(api_remote_ports=[c0, c1], args=signed)
        gcs = subprocess.run(
            [sys.executable, "-m", "shapeshifter.cli", "gcs", "--connect", f"udpin:127.0.0.1:{gcs_port}",
             "--save", str(d / "pair.rrd"), "--tlog", str(d / "pair.tlog"), "--mission", str(d / "pair.toml"),
             "--wait-cobots", "30", *signed],
            capture_output=True, text=True, timeout=400, cwd=ROOT, check=False,
        )  # fmt: skip
    assert gcs.returncode == 0, gcs.stdout + gcs.stderr
    return d / "pair.rrd", gcs.stdout, json.loads((d / "companion.json").read_text()), sitl.stopped


def test_the_mission_completed(run: tuple[Path, str, dict[str, Any], dict[str, Any]]) -> None:
    assert "mission pair: completed" in run[1]


def test_every_link_was_signed_and_nothing_was_rejected(
    run: tuple[Path, str, dict[str, Any], dict[str, Any]],
) -> None:
    _, gcs_out, companion, sitl = run
    line = next(x for x in gcs_out.splitlines() if x.startswith("gcs: signing:"))
    assert "rejected: 0 unsigned, 0 bad signature, 0 replayed, 0 stale" in line, line
    for name, s in companion["signing"].items():
        assert s["accepted"] > 10, (name, s)
        assert s["signed_out"] > 10, (name, s)
        assert s["unsigned_rejected"] + s["bad_signature"] + s["replayed"] + s["stale"] == 0, (name, s)
    for v in sitl["vehicles"]:
        s = v["signing"][f"cobot{v['sysid'] - 1}-api"]
        assert s["accepted"] > 100, s
        assert s["signed_out"] > 100, s
        assert s["unsigned_rejected"] + s["bad_signature"] + s["replayed"] + s["stale"] == 0, s


def test_the_pair_is_in_the_recording(run: tuple[Path, str, dict[str, Any], dict[str, Any]]) -> None:
    rec = read_recording(run[0])
    config = rec.series("/pair/configuration", "Scalars:scalars")
    codes = config.array()[:, 0]
    seen = [int(c) for i, c in enumerate(codes) if i == 0 or c != codes[i - 1]]
    assert seen == [0, 1, 2, 3, 2, 4, 0]  # SINGLE, DOCKING, DOCKED, ROLLING, DOCKED, UNDOCKING, SINGLE
    rolling = config.t_vehicle_s[codes == 3]
    rolled = rec.series("/pair/rolled_distance_m", "Scalars:scalars").array()[:, 0]
    assert rolled.max() == pytest.approx(3.0, rel=0.05)
    sp = rec.series("/pair/omega_setpoint_P_rad_s", "Scalars:scalars")
    assert sp.array()[0, 1] == pytest.approx(2.0)  # sign(d) * rate of the ROLL_DISTANCE sent
    assert sp.array()[-1, 1] == 0.0  # back to zero when the roll ended
    omega = rec.series("/pair/omega_P_rad_s", "Scalars:scalars")
    t, w = omega.t_vehicle_s, omega.array()[:, 1]
    mid = (t > rolling.min() + 0.3 * (rolling.max() - rolling.min())) & (t < rolling.max() - 1.0)
    assert mid.sum() > 50
    assert float(np.mean(w[mid])) == pytest.approx(2.0, rel=0.15)  # measured rate follows the setpoint
    cyl = rec.temporal["/world/cobot/2/cylinder"]
    assert len(cyl["Cylinders3D:radii"]) >= 2  # docked, then rolling (colour changes)
    assert len(cyl["Clear:is_recursive"]) == 1  # gone after undocking
    for s in (1, 2):
        assert (
            len(rec.temporal[f"/world/cobot/{s}/pem"]["Boxes3D:colors"]) >= 3
        )  # released, engaged, released
    texts = " | ".join(rec.event_texts())
    assert "configuration DOCKED -> ROLLING" in texts
    assert "PEMs engaged/engaged, docked to 1" in texts
