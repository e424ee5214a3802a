"""The GCS records what arrives: real UDP traffic (dialect frames from two synthetic Cobots, plus
garbage) into a live session with --save and --tlog; then the .rrd read back with rerun's
RrdReader agrees with the tlog read by pymavlink (and by mavlogdump.py), and a replay of the tlog
reproduces the same series."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder, open_gcs
from gcs.recording.replay import replay_tlog
from gcs.session.session import GcsSession
from gcs.synthetic import TrafficSource
from gcs.viz.batching import FILE, LIVE, LIVE_AND_FILE, Batching
from gcs.viz.readback import Recording, chunk_stats, read_recording
from mavlink_dialect.loader import mavlink_connection, new_codec
from sitl_models.energy.model import build_model, fly_power_W

VENV_BIN = Path(sys.executable).parent
TICKS = 500  # 2 s of 250 Hz state per Cobot
CFG = load_airframe("titan")


@dataclass
class Run:
    rrd: Path
    tlog: Path
    session: GcsSession
    source: TrafficSource
    garbage: int
    unknown: int


def _unknown_id_frame() -> bytes:
    c = new_codec(1, 1)
    frame = bytearray(c.heartbeat_encode(2, 12, 0, 0, 0).pack(c))
    frame[7], frame[8], frame[9] = 0x39, 0x30, 0x00  # msgid 12345: no such message
    return bytes(frame)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Run:
    d = tmp_path_factory.mktemp("gcsrec")
    opts = GcsOptions(
        connect="udpin:127.0.0.1:0", save_rrd=d / "live.rrd", tlog=d / "live.tlog", cobots=(1, 2)
    )
    session = open_gcs(CFG, opts)
    source = TrafficSource(session.link.local_address[1])
    try:
        source.run(TICKS // 2)
        garbage = [b"\x00not mavlink\xff", b"\xfd\x09", bytes(range(40))]
        for g in garbage:
            source.send_raw(g)
        source.send_raw(_unknown_id_frame())
        source.run(TICKS - TICKS // 2)
        last = source.t_vehicle_s
        assert session.wait_until(lambda f: all(f.cobots[s].t_vehicle_s >= last - 1e-3 for s in (1, 2)), 5.0)
    finally:
        session.close()
        source.close()
    return Run(d / "live.rrd", d / "live.tlog", session, source, len(garbage), 1)


def _tlog_counts(path: Path) -> Counter[tuple[str, int]]:
    conn = mavlink_connection(str(path))
    counts: Counter[tuple[str, int]] = Counter()
    while (m := conn.recv_match()) is not None:
        key = (m.get_type(), m.get_srcSystem())
        counts[key] += 1
        # A pose row (translation + rotation) for every position, and for every attitude once a
        # position is known; the global position places the Cobot until a local one arrives.
        has_local = counts[("LOCAL_POSITION_NED", key[1])] > 0
        placed = counts[("POSE", key[1])] > 0
        pose_row = {
            "LOCAL_POSITION_NED": True,
            "GLOBAL_POSITION_INT": not has_local,
            "ATTITUDE_QUATERNION": placed,
        }.get(key[0], False)
        counts[("POSE", key[1])] += int(pose_row)
    conn.close()
    return counts


def test_session_survived_bad_input_and_counted_it(run: Run) -> None:
    c = run.session.decoder.counters
    assert run.session.loop_errors == 0, run.session.last_error
    assert c.unknown_id == run.unknown
    assert c.unknown_ids[12345] == 1
    assert c.malformed + c.truncated >= run.garbage
    assert c.messages == sum(v for k, v in run.source.sent.items() if k != "other")  # every valid frame


def test_rrd_has_the_scene_series_and_events(run: Run) -> None:
    rec = read_recording(run.rrd)
    for s in (1, 2):
        for e in (
            f"/world/cobot/{s}",
            f"/world/cobot/{s}/shell",
            f"/world/cobot/{s}/thrust",
            f"/world/trail/{s}",
            f"/cobot/{s}/rates",
            f"/cobot/{s}/motors/measured",
            f"/cobot/{s}/power_W",
            f"/cobot/{s}/energy/model_J",
            f"/cobot/{s}/energy/measured_J",
            f"/cobot/{s}/energy/battery_J",
            f"/cobot/{s}/model_power_W",
            f"/cobot/{s}/battery/remaining_pct",
            f"/link/{s}/rate_hz",
            f"/link/{s}/heartbeat_age_s",
        ):
            assert e in rec.entities, e
    assert "/world/terrain" in rec.static
    assert "/world" in rec.static
    texts = rec.event_texts()
    assert any("Cobot 1 found" in t for t in texts)
    assert any("Cobot 2 found" in t for t in texts)


def test_rrd_counts_agree_with_the_tlog(run: Run) -> None:
    rec = read_recording(run.rrd)
    tl = _tlog_counts(run.tlog)
    for s in (1, 2):
        assert tl[("ATTITUDE_QUATERNION", s)] == TICKS
        assert len(rec.series(f"/cobot/{s}/rates", "Scalars:scalars")) == tl[("ATTITUDE_QUATERNION", s)]
        assert len(rec.series(f"/world/cobot/{s}", "Transform3D:quaternion")) == tl[("POSE", s)]
        assert len(rec.series(f"/world/cobot/{s}", "Transform3D:translation")) == tl[("POSE", s)]
        motors = tl[("ACTUATOR_OUTPUT_STATUS", s)]
        assert len(rec.series(f"/cobot/{s}/motors/measured", "Scalars:scalars")) == motors
        assert len(rec.series(f"/world/cobot/{s}/thrust", "Arrows3D:vectors")) == motors
        assert (
            len(rec.series(f"/cobot/{s}/power_W", "Scalars:scalars")) == tl[("SHAPESHIFTER_ENERGY_STATUS", s)]
        )
        assert len(rec.series(f"/cobot/{s}/energy/battery_J", "Scalars:scalars")) == tl[("BATTERY_STATUS", s)]
        measured = len(rec.series(f"/cobot/{s}/energy/measured_J", "Scalars:scalars"))
        assert measured == tl[("SHAPESHIFTER_ENERGY_STATUS", s)]
    # The GCS's own heartbeats are in the tlog too (both directions are recorded).
    assert tl[("HEARTBEAT", 255)] >= 1


def test_rrd_values_match_what_was_sent(run: Run) -> None:
    rec = read_recording(run.rrd)
    src = run.source
    for cobot in src.cobots:
        s = cobot.sysid
        pose = rec.series(f"/world/cobot/{s}", "Transform3D:translation")
        p = pose.array()[:, 0, :]
        assert len(p) == 2 * TICKS + 1  # attitudes, positions, and a first GLOBAL_POSITION_INT
        centre = np.array([0.0, 10.0 * (s - 1)])
        r = np.linalg.norm(p[:, :2] - centre, axis=1)
        assert np.allclose(r, cobot.radius_m, atol=0.02)  # the world position (local + learned offset)
        assert np.allclose(p[:, 2], -cobot.alt_m, atol=0.01)
        assert pose.t_vehicle_s[0] == pytest.approx(src.t0_s)
        assert pose.t_vehicle_s[-1] == pytest.approx(src.t_vehicle_s)
        power = rec.series(f"/cobot/{s}/power_W", "Scalars:scalars").array()
        assert np.allclose(power, cobot.power_W)
        # The analytic model at the circle's speed on flat ground, not the vehicle's 60 W.
        model_W = rec.series(f"/cobot/{s}/model_power_W", "Scalars:scalars").array()[:, 0]
        speed = cobot.radius_m * cobot.omega_rad_s
        assert len(model_W) >= 8  # every 0.2 s of vehicle time (2 s of traffic)
        assert np.allclose(model_W, float(fly_power_W(build_model(CFG), speed, 0.0)), rtol=1e-6)
        assert np.all(model_W < 0.5 * cobot.power_W)
        motors = rec.series(f"/cobot/{s}/motors/measured", "Scalars:scalars").array()
        assert motors.shape[1] == 4
        assert np.all(np.abs(motors / cobot.hover_rad_s - 1.0) < 0.031)
        thrust = rec.series(f"/world/cobot/{s}/thrust", "Arrows3D:vectors").array()
        assert thrust.shape[1:] == (4, 3)
        assert np.all(thrust[:, :, 2] < 0)  # along -z_B
        rates = rec.series(f"/cobot/{s}/rates", "Scalars:scalars").array()
        assert np.allclose(rates[:, 2], cobot.omega_rad_s, rtol=1e-6)


def test_tlog_reads_in_mavlogdump(run: Run) -> None:
    plain = subprocess.run(
        [str(VENV_BIN / "mavlogdump.py"), "--types", "ATTITUDE_QUATERNION", str(run.tlog)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert sum("ATTITUDE_QUATERNION" in line for line in plain.stdout.splitlines()) == 2 * TICKS
    # mavlogdump with our dialect: pymavlink finds it once the loader registered it.
    code = (
        "import runpy, sys; from mavlink_dialect.loader import install_into_pymavlink; "
        "install_into_pymavlink(); sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    dialect = subprocess.run(
        [
            sys.executable,
            "-c",
            code,
            str(VENV_BIN / "mavlogdump.py"),
            "--dialect",
            "shapeshifter",
            "--types",
            "SHAPESHIFTER_ENERGY_STATUS",
            str(run.tlog),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
        env=env,
    )
    lines = [ln for ln in dialect.stdout.splitlines() if "SHAPESHIFTER_ENERGY_STATUS" in ln]
    assert len(lines) == 2 * TICKS
    assert "electrical_power : 60.0" in lines[0]


def _comparable(rec: Recording) -> dict[str, list[object]]:
    out: dict[str, list[object]] = {}
    for entity, comps in rec.temporal.items():
        if entity.startswith(("/link", "/events", "/status")):
            continue  # link health and status panels on the loop's ticks; operator events are live-only
        for comp, series in comps.items():
            out[f"{entity} {comp}"] = [list(series.t_vehicle_s), list(series.t_wall_s), series.values]
    return out


def test_replay_reproduces_the_series(run: Run, tmp_path: Path) -> None:
    out = tmp_path / "replay.rrd"
    recorder = new_recorder(CFG, GcsOptions(save_rrd=out))
    stats = replay_tlog(run.tlog, recorder)
    recorder.rec.flush(timeout_sec=30)
    recorder.rec.disconnect()
    assert stats.counters.rejected == 0
    assert stats.messages == stats.records
    live, again = _comparable(read_recording(run.rrd)), _comparable(read_recording(out))
    assert live.keys() == again.keys()
    for key in live:
        assert live[key] == again[key], key
    live_events = read_recording(run.rrd).event_texts()
    replay_events = read_recording(out).event_texts()
    assert [e for e in live_events if "operator:" not in e] == replay_events


def _replay(tlog: Path, out: Path, batching: Batching) -> Path:
    recorder = new_recorder(CFG, GcsOptions(save_rrd=out, batching=batching))
    replay_tlog(tlog, recorder)
    recorder.close()
    return out


def test_a_file_recording_is_cut_in_large_chunks(run: Run) -> None:
    """No viewer: buffers leave every 10 s of wall time, so 2 s of 250 Hz state is one chunk per
    series (not one per 0.1 s flush), and the blueprint travels with the data."""
    stats = chunk_stats(run.rrd)
    assert stats.blueprints == 1
    for s in (1, 2):
        for entity in (f"/cobot/{s}/rates", f"/world/cobot/{s}", f"/cobot/{s}/motors/measured"):
            assert stats.chunks[entity] == 1, (entity, stats.chunks[entity])
        assert stats.rows[f"/cobot/{s}/rates"] == TICKS
    assert max(stats.chunks.values()) <= 2, stats.chunks


def test_live_batching_is_compacted_when_the_recording_closes(run: Run, tmp_path: Path) -> None:
    """A viewer wants rows every 0.1 s: small chunks on the way, one rewrite at the end. The rows
    are the same as the file batching's, in a file the same size, in far fewer chunks than were
    sent."""
    file_rrd = _replay(run.tlog, tmp_path / "file.rrd", FILE)
    live_rrd = _replay(run.tlog, tmp_path / "live.rrd", LIVE)  # as sent to a viewer: not compacted
    compacted = _replay(run.tlog, tmp_path / "compacted.rrd", LIVE_AND_FILE)
    sent, compact, filed = chunk_stats(live_rrd), chunk_stats(compacted), chunk_stats(file_rrd)
    assert sent.chunks["/cobot/1/rates"] >= 5  # the traffic spans ~1 s of wall time, flushed every 0.1 s
    assert compact.chunks["/cobot/1/rates"] == 1
    assert compact.blueprints == 1
    assert compact.total_chunks <= filed.total_chunks
    assert compacted.stat().st_size < 1.2 * file_rrd.stat().st_size
    print(f"chunks sent {sent.total_chunks}, filed {filed.total_chunks}, compacted {compact.total_chunks}")
    assert sent.total_chunks > 5 * filed.total_chunks, (sent.total_chunks, filed.total_chunks)
    assert live_rrd.stat().st_size > 1.5 * file_rrd.stat().st_size  # 2 s: mostly the static scene
    reference = _comparable(read_recording(file_rrd))
    for path in (live_rrd, compacted):
        again = _comparable(read_recording(path))
        assert again.keys() == reference.keys()
        for key in reference:
            assert again[key] == reference[key], (path.name, key)
