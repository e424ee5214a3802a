"""Against the real Python SITL (``shapeshifter sitl``, two Cobots, 4x real time): the GCS CLI runs
a mission file headless (--save, --tlog); then the recording is read back and checked against the
tlog, the tlog through mavlogdump.py, and ``shapeshifter replay`` against the live recording."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from chain import ROOT, Chain, free_ports

from companion.airframe import load_airframe
from gcs.viz.readback import Recording, read_recording
from mavlink_dialect.loader import mavlink_connection

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
VENV_BIN = Path(sys.executable).parent
CFG = load_airframe("titan")

MISSION = """
[mission]
name = "sitl hop"
timeout_s = 40

[[step]]
command = "arm"
args = [1]
until = "armed(1)"

[[step]]
command = "takeoff"
args = [1]
kwargs = { alt_m = 3.0 }
until = "alt(1) > 2.7"

[[step]]
command = "goto"
args = [1, 4.0, 2.0, -3.0]
until = "dist(1, 4.0, 2.0) < 0.4"

[[step]]
command = "hold"
args = [1]
until = "mode(1) == 'AUTO.LOITER' and speed(1) < 0.3"

[[step]]
command = "land"
args = [1]
until = "landed(1) and disarmed(1)"
timeout_s = 60
"""


@pytest.fixture(scope="module")
def flight(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path, str]:
    d = tmp_path_factory.mktemp("gcs_sitl")
    (gcs_port,) = free_ports(1)
    with Chain(d) as chain:
        chain.sitl(lockstep=False, speed=4.0, gcs_remote_port=gcs_port)
        (d / "hop.toml").write_text(MISSION)
        gcs = subprocess.run(
            [
                sys.executable,
                "-m",
                "shapeshifter.cli",
                "gcs",
                "--connect",
                f"udpin:127.0.0.1:{gcs_port}",
                "--save",
                str(d / "live.rrd"),
                "--tlog",
                str(d / "live.tlog"),
                "--mission",
                str(d / "hop.toml"),
            ],
            check=False,
            capture_output=True,
            text=True,
            timeout=240,
            cwd=ROOT,
        )
    assert gcs.returncode == 0, gcs.stdout + gcs.stderr
    replay = subprocess.run(
        [
            sys.executable,
            "-m",
            "shapeshifter.cli",
            "replay",
            str(d / "live.tlog"),
            "--save",
            str(d / "replay.rrd"),
        ],
        check=False,
        capture_output=True,
        text=True,
        timeout=240,
        cwd=ROOT,
    )
    assert replay.returncode == 0, replay.stdout + replay.stderr
    return d / "live.rrd", d / "live.tlog", d / "replay.rrd", gcs.stdout


def _counts(tlog: Path) -> Counter[tuple[str, int]]:
    conn = mavlink_connection(str(tlog))
    out: Counter[tuple[str, int]] = Counter()
    while (m := conn.recv_match()) is not None:
        out[(m.get_type(), m.get_srcSystem())] += 1
    conn.close()
    return out


def test_mission_completed_every_step(flight: tuple[Path, Path, Path, str]) -> None:
    out = flight[3]
    assert "mission sitl hop: completed" in out
    assert out.count(": ok") == 5


def test_recording_agrees_with_the_tlog(flight: tuple[Path, Path, Path, str]) -> None:
    rrd, tlog, _, _ = flight
    rec, tl = read_recording(rrd), _counts(tlog)
    for s in (1, 2):
        assert tl[("HEARTBEAT", s)] > 5
        assert (
            len(rec.series(f"/cobot/{s}/motors/measured", "Scalars:scalars"))
            == tl[("ACTUATOR_OUTPUT_STATUS", s)]
        )
        assert (
            len(rec.series(f"/cobot/{s}/power_W", "Scalars:scalars")) == tl[("SHAPESHIFTER_ENERGY_STATUS", s)]
        )
        rates = tl[("ATTITUDE", s)] + tl[("ATTITUDE_QUATERNION", s)]
        assert len(rec.series(f"/cobot/{s}/rates", "Scalars:scalars")) == rates
        assert len(rec.series(f"/cobot/{s}/battery/voltage_V", "Scalars:scalars")) == tl[("SYS_STATUS", s)]
    assert tl[("COMMAND_LONG", 255)] >= 4  # arm, takeoff, hold, land
    assert tl[("COMMAND_INT", 255)] >= 1  # goto: MAV_CMD_DO_REPOSITION
    assert tl[("SET_POSITION_TARGET_LOCAL_NED", 255)] == 0  # nothing streamed


def _values(rec: Recording, entity: str) -> np.ndarray:
    return rec.series(entity, "Scalars:scalars").array()


def test_flight_values_are_physical(flight: tuple[Path, Path, Path, str]) -> None:
    rec = read_recording(flight[0])
    alt = _values(rec, "/cobot/1/altitude_m")[:, 0]
    assert 2.7 < alt.max() < 3.6
    assert abs(alt[-1]) < 0.3  # landed again
    assert np.abs(_values(rec, "/cobot/2/altitude_m")).max() < 0.3  # Cobot 2 stayed on the ground
    pose = rec.series("/world/cobot/1", "Transform3D:translation").array()[:, 0, :]
    assert np.min(np.hypot(pose[:, 0] - 4.0, pose[:, 1] - 2.0)) < 0.4
    n_max = CFG.cobot.max_rotor_speed_rad_s(CFG.world)
    motors = _values(rec, "/cobot/1/motors/measured")
    assert motors.min() >= 0.0
    assert motors.max() <= n_max * 1.001
    assert motors.max() > 0.5 * CFG.cobot.hover_rotor_speed_rad_s(CFG.world)  # it flew
    power = _values(rec, "/cobot/1/power_W")[:, 0]
    assert power.max() > 1.0
    model = _values(rec, "/cobot/1/energy/model_J")[:, 0]
    measured = _values(rec, "/cobot/1/energy/measured_J")[:, 0]
    assert np.all(np.diff(model) >= -1e-6)
    assert np.all(np.diff(measured) >= -1e-6)
    assert model[-1] - model[0] > 10.0
    # The steady-state model has no take-off transient and no climb: below the measurement, but
    # the same order (46 J vs 65 J measured for this hop).
    assert 0.4 < (model[-1] - model[0]) / (measured[-1] - measured[0]) < 1.1
    battery = _values(rec, "/cobot/1/battery/remaining_pct")[:, 0]
    assert battery[-1] <= battery[0]
    texts = " | ".join(rec.event_texts())
    for expected in (
        "AUTO.TAKEOFF",
        "sent DO_REPOSITION",
        "AUTO.LOITER",
        "AUTO.LAND",
        "ack: COMPONENT_ARM_DISARM: ACCEPTED",
        "armed",
        "disarmed",
    ):
        assert expected in texts, expected


def test_tlog_reads_in_mavlogdump(flight: tuple[Path, Path, Path, str]) -> None:
    tlog = flight[1]
    out = subprocess.run(
        [str(VENV_BIN / "mavlogdump.py"), "--types", "HEARTBEAT,COMMAND_ACK", str(tlog)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    tl = _counts(tlog)
    heartbeats = sum(v for (t, _), v in tl.items() if t == "HEARTBEAT")
    assert sum("HEARTBEAT" in ln for ln in out.stdout.splitlines()) == heartbeats
    assert sum("COMMAND_ACK" in ln for ln in out.stdout.splitlines()) == tl[("COMMAND_ACK", 1)]


def test_replay_reproduces_the_live_series(flight: tuple[Path, Path, Path, str]) -> None:
    live, again = read_recording(flight[0]), read_recording(flight[2])
    for entity, comps in live.temporal.items():
        if entity.startswith(("/link", "/events", "/status", "/state/mission", "/world/marks")):  # live only
            continue
        for comp, series in comps.items():
            other = again.series(entity, comp)
            assert list(series.t_vehicle_s) == list(other.t_vehicle_s), entity
            assert series.values == other.values, entity
