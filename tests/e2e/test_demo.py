"""``shapeshifter demo``: the mission it flies, the processes it owns, and the whole run end to end.

The end-to-end tests run the real demo as a subprocess (SITL + companion subprocesses on free
ports, the GCS in the demo's process) with a 10 m roll, then check the report's invariants, read
``mission.rrd`` back with rerun's RrdReader and ``mission.tlog`` with mavlogdump.py, and check that
no process the demo started survives it -- also when it is interrupted with SIGINT mid-mission.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
from rerun.chunk import RrdReader

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.demo.launch import SYSIDS, TERRAIN
from gcs.demo.mission import (
    PHASES,
    estimate_vehicle_s,
    fit_mission,
    load_demo_mission,
    phases,
    planned_roll_m,
    roll_step,
)
from gcs.demo.processes import ChildError, ChildProcesses
from gcs.operator.mission_file import MissionError, parse_mission
from gcs.recording.replay import replay_tlog
from gcs.viz.batching import LIVE
from gcs.viz.readback import chunk_stats, read_recording

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent
ROLL_M = 10.0
# Live-only entities: link health sampled on the loop's ticks, the demo's operator events, the
# status panels refreshed on the ticks, and the mission phases (the demo's, not in the tlog).
_LIVE_ONLY = ("/link", "/events", "/status", "/state/mission", "/world/marks")  # marks: phases too

# -- the mission -----------------------------------------------------------------------------


def test_shipped_mission_has_the_five_phases_in_order() -> None:
    mission = load_demo_mission(None)
    groups = phases(mission)
    assert [key for key, _ in groups] == ["survey", "dock", "roll", "undock", "return"]
    assert set(PHASES) == {key for key, _ in groups}
    assert sum(len(steps) for _, steps in groups) == len(mission.steps)
    assert planned_roll_m(mission) == 100.0
    commands = [s.command for _, steps in groups for s in steps]
    assert commands.count("dock") == 1
    assert commands.count("undock") == 1
    assert "hold" in commands  # the GCS's offboard streams stop before the companion docks


def test_fit_mission_sets_distance_and_rate_and_scales_timeouts() -> None:
    mission = load_demo_mission(None)
    short = fit_mission(mission, 10.0, 1.5)
    step = roll_step(short)
    assert step.args == ("distance", 10.0)
    assert step.kwargs["rate_rad_s"] == 1.5
    assert "10 m" in step.name
    assert [s.timeout_s for s in short.steps] == [s.timeout_s for s in mission.steps]  # not shortened
    long = fit_mission(mission, 300.0, 2.5)
    for (key, old), (_, new) in zip(phases(mission), phases(long), strict=True):
        for a, b in zip(old, new, strict=True):
            assert b.timeout_s == pytest.approx(a.timeout_s * (3.0 if key in ("roll", "return") else 1.0))
    assert estimate_vehicle_s(300.0, 2.5, 0.2) > estimate_vehicle_s(10.0, 2.5, 0.2)


@pytest.mark.parametrize(("distance", "rate"), [(0.0, 2.5), (-5.0, 2.5), (float("nan"), 2.5), (10.0, 9.0)])
def test_fit_mission_refuses_bad_values(distance: float, rate: float) -> None:
    with pytest.raises(ValueError, match="--roll"):
        fit_mission(load_demo_mission(None), distance, rate)


def test_a_mission_without_a_roll_step_is_run_as_written() -> None:
    mission = parse_mission('[[step]]\nname = "survey: wait"\nuntil = "elapsed() > 1"\n')
    assert fit_mission(mission, 10.0, 2.5) == mission  # a planned route rolls its own runs
    with pytest.raises(MissionError, match="roll distance"):
        roll_step(mission)


def test_demo_refuses_bad_options_before_starting_anything(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "shapeshifter.cli", "demo", "--out", str(tmp_path), "--roll-distance-m", "-1"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
        cwd=ROOT,
    )
    assert out.returncode == 2
    assert "--roll-distance-m" in out.stderr


# -- process groups --------------------------------------------------------------------------

_SPAWNER = """
import subprocess, sys, time
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
print("grandchild", child.pid, flush=True)
print("ready", flush=True)
time.sleep(120)
"""
_STUBBORN = """
import signal, time
signal.signal(signal.SIGTERM, signal.SIG_IGN)
print("ready", flush=True)
time.sleep(120)
"""


def _alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def test_stop_all_ends_the_whole_group_and_escalates(tmp_path: Path) -> None:
    with ChildProcesses(log_dir=tmp_path) as children:
        ready = "ready\n".__eq__
        spawner = children.start("spawner", [sys.executable, "-c", _SPAWNER], ready)
        stubborn = children.start("stubborn", [sys.executable, "-c", _STUBBORN], ready)
        grandchild = int(next(ln for ln in spawner.lines if ln.startswith("grandchild")).split()[1])
        assert os.getpgid(spawner.pid) == spawner.pid != os.getpgid(0)  # own process group
        assert _alive(grandchild)
        t0 = time.monotonic()
        children.stop_all(grace_s=1.0)
        assert time.monotonic() - t0 < 5.0
    assert not _alive(spawner.pid)
    assert not _alive(stubborn.pid)
    assert stubborn.killed
    assert not spawner.killed
    deadline = time.monotonic() + 5.0  # the grandchild is reparented and reaped by init
    while _alive(grandchild) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _alive(grandchild)
    assert "ready" in (tmp_path / "spawner.log").read_text()


def test_a_child_that_dies_before_ready_is_an_error_with_its_output(tmp_path: Path) -> None:
    children = ChildProcesses(log_dir=tmp_path)
    code = "import sys; print('cannot bind udp 127.0.0.1:9', flush=True); sys.exit(3)"
    with pytest.raises(ChildError, match=r"(?s)exited with code 3.*cannot bind"):
        children.start("broken", [sys.executable, "-c", code], lambda line: False)
    with pytest.raises(ChildError, match="not ready after"):
        children.start("silent", [sys.executable, "-c", "import time; time.sleep(30)"], lambda _: False, 0.5)
    children.stop_all()
    assert all(not _alive(c.pid) for c in children.children)


# -- end to end ------------------------------------------------------------------------------


@dataclass
class DemoRun:
    proc: subprocess.Popen[str]
    out: Path
    lines: list[str] = field(default_factory=list)
    children: dict[str, int] = field(default_factory=dict)

    def wait_line(self, prefix: str, timeout_s: float) -> str:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for line in list(self.lines):
                if line.startswith(prefix):
                    return line
            if self.proc.poll() is not None and not any(ln.startswith(prefix) for ln in self.lines):
                break
            time.sleep(0.1)
        pytest.fail(f"no line {prefix!r} within {timeout_s} s; output:\n{''.join(self.lines)[-3000:]}")


def _start_demo(out: Path, *extra: str) -> DemoRun:
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "shapeshifter.cli", "demo", "--out", str(out),
            "--roll-distance-m", str(ROLL_M), "--no-progress", "--wall-limit-s", "420", *extra,
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    run = DemoRun(proc, out)

    def pump() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            run.lines.append(line)
            if line.startswith("demo: started "):
                name, pid = line.split()[2], int(line.split("pid ")[1].split(",")[0])
                run.children[name] = pid

    threading.Thread(target=pump, daemon=True).start()
    return run


def _descendants(pid: int) -> set[tuple[int, str]]:
    """(pid, start time) of every process below ``pid`` (from /proc)."""
    parent: dict[int, int] = {}
    start: dict[int, str] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            fields = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parent[int(d.name)] = int(fields[1])
        start[int(d.name)] = fields[19]
    out: set[tuple[int, str]] = set()
    todo = [pid]
    while todo:
        p = todo.pop()
        for child, ppid in parent.items():
            if ppid == p:
                out.add((child, start[child]))
                todo.append(child)
    return out


def _gone(procs: set[tuple[int, str]]) -> list[int]:
    """The ones that still exist (same pid and start time, not a zombie)."""
    left = []
    for pid, started in procs:
        try:
            fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[19] == started and fields[0] != "Z":
            left.append(pid)
    return left


@dataclass
class Ended:
    """A demo run that was stopped on purpose: its exit code and what it left behind, or the
    failure that stopped the run early (re-raised by its test)."""

    run: DemoRun | None = None
    rc: int | None = None
    left: list[int] = field(default_factory=list)
    error: BaseException | None = None


def _signed_demo(d: Path) -> DemoRun:
    """The short demo with MAVLink 2 signing on every link (``--key``), run to its end."""
    d.mkdir(parents=True, exist_ok=True)
    key = d / "demo.key"
    assert (
        subprocess.run([sys.executable, "-m", "shapeshifter.cli", "keygen", str(key)], check=False).returncode
        == 0
    )
    run = _start_demo(d / "mission_out", "--key", str(key))
    try:
        run.wait_line("demo: started sitl", 200)
        kids = _descendants(run.proc.pid)
        run.proc.wait(timeout=480)  # a backstop: the demo's own wall limit is 420 s
        time.sleep(0.3)
        assert _gone(kids) == [], f"processes left behind: {_gone(kids)}"
        return run
    finally:
        if run.proc.poll() is None:
            os.killpg(run.proc.pid, signal.SIGKILL)
            run.proc.wait(10)


def _ended(out: Path, stop: str) -> Ended:
    """The short demo, stopped inside phase 2: ``stop`` = ``sigint`` (the demo gets SIGINT) or
    ``sitl-killed`` (its SITL gets SIGKILL)."""
    ended = Ended()
    try:
        run = ended.run = _start_demo(out)
        try:
            run.wait_line("phase 1/5 survey", 200)  # SITL and companion up, the mission under way
            time.sleep(1.0)  # well inside phase 2 (docking takes ~8 s of wall time)
            kids = _descendants(run.proc.pid)
            assert {pid for pid, _ in kids} >= set(run.children.values())
            if stop == "sigint":
                os.kill(run.proc.pid, signal.SIGINT)
            else:
                os.kill(run.children["sitl"], signal.SIGKILL)
            ended.rc = run.proc.wait(timeout=60)
            time.sleep(0.3)
            ended.left = _gone(kids)
        finally:
            if run.proc.poll() is None:
                os.killpg(run.proc.pid, signal.SIGKILL)
                run.proc.wait(10)
    except BaseException as exc:  # pytest.fail's Failed too
        ended.error = exc
    return ended


_ENDED_TESTS = {
    "sigint": "test_sigint_mid_mission_stops_every_child",
    "sitl-killed": "test_a_dying_sitl_ends_the_mission_with_the_reason_and_no_process_left",
}


@pytest.fixture(scope="module")
def demos(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[dict[str, Future[Any]]]:
    """The module's demo runs that the selected tests need, started together on threads (each its
    own process tree on free ports), so their start-up chains and waits overlap: the signed one
    run to its end, one stopped by SIGINT and one whose SITL is killed, both inside phase 2."""
    items = [item for item in request.session.items if item.module is request.module]
    d = tmp_path_factory.mktemp("demo")
    with ThreadPoolExecutor(3) as pool:
        runs: dict[str, Future[Any]] = {}
        if any("finished" in item.fixturenames for item in items):
            runs["finished"] = pool.submit(_signed_demo, d / "signed")
        for stop, test in _ENDED_TESTS.items():
            if any(item.originalname == test for item in items):
                runs[stop] = pool.submit(_ended, d / stop / "mission_out", stop)
        yield runs


@pytest.fixture(scope="module")
def finished(demos: dict[str, Future[Any]]) -> DemoRun:
    run: DemoRun = demos["finished"].result()
    return run


def _ended_of(demos: dict[str, Future[Any]], name: str) -> tuple[DemoRun, int | None]:
    ended: Ended = demos[name].result()
    if ended.error is not None:
        raise ended.error
    assert ended.run is not None
    assert ended.left == [], f"processes left behind: {ended.left}"
    return ended.run, ended.rc


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(600)  # its set-up flies the demo, beside the two stopped ones
def test_demo_mission_report_invariants(finished: DemoRun) -> None:
    out = "".join(finished.lines)
    assert finished.proc.returncode == 0, out[-4000:]
    assert {"sitl", "companion"} <= set(finished.children)
    for key in PHASES:
        assert f" {key}: ok in " in out  # one progress line per phase
    report = json.loads((finished.out / "mission_report.json").read_text())
    s = report["summary"]
    assert s["ok"], report["phases"]
    assert s["both_landed"]
    assert s["docked"]
    assert s["undocked"]
    assert s["roll_plan_m"] == ROLL_M
    assert abs(s["rolled_m"] - ROLL_M) <= 0.05 * ROLL_M
    assert abs(s["companion_rolled_m"] - ROLL_M) <= 0.05 * ROLL_M
    assert s["rolling_J_per_m_per_cobot"] < s["flying_J_per_m_per_cobot"]
    assert 0.0 < s["roll_slope_deg"] < 1.0  # the gentle flank
    for phase in report["phases"]:
        assert phase["ok"]
        assert phase["ran"]
        assert phase["duration_s"] > 0.0
        for cobot in phase["cobots"]:
            assert cobot["energy_J"] >= 0.0
            assert 90.0 < cobot["battery_end_pct"] <= 100.0
    survey = report["phases"][0]
    assert all(c["distance_m"] > 15.0 for c in survey["cobots"])  # two 6 x 3 m strips
    back = report["phases"][-1]
    for c in back["cobots"]:  # home again, landed, next to where they took off
        assert c["landed_at_end"]
        assert not c["armed_at_end"]
        north, east = c["end_ned_m"][0], c["end_ned_m"][1]
        assert abs(north) < 0.6
        assert abs(east - (c["sysid"] - 1)) < 0.6
    assert report["meta"]["processes"]["sitl"]["exit_code"] == 0
    loop = report["meta"]["processes"]["sitl"]["loop"]  # how fast in wall time: bench/, not here
    assert loop["sim_s"] > 100.0
    assert loop["ticks"] == pytest.approx(loop["sim_s"] / 0.004, abs=1)
    md = (finished.out / "mission_report.md").read_text()
    assert "**Completed**: 5 of 5 phases ok." in md


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(300)
def test_demo_signed_every_link_and_rejected_nothing(finished: DemoRun) -> None:
    stats = json.loads((finished.out / "logs" / "companion_stats.json").read_text())
    assert set(stats["signing"]) == {"cobot0", "cobot1", "gcs"}
    for name, s in stats["signing"].items():
        assert s["accepted"] > 10, (name, s)
        assert s["unsigned_rejected"] + s["bad_signature"] + s["replayed"] + s["stale"] == 0, (name, s)
    for program in ("gcs", "companion", "sitl"):
        state = json.loads((finished.out / f"{program}.signing.state").read_text())
        assert state["streams"], program  # each persisted the streams it accepted


def test_demo_recording_reads_back_with_rrd_reader(finished: DemoRun) -> None:
    rrd = finished.out / "mission.rrd"
    entities = {chunk.entity_path for chunk in RrdReader(rrd).stream()}
    for sysid in (1, 2):
        for e in (f"/world/cobot/{sysid}", f"/cobot/{sysid}/power_W", f"/cobot/{sysid}/energy/model_J"):
            assert e in entities
    assert {"/world/terrain", "/world/cobot/2/cylinder", "/pair/rolled_distance_m"} <= entities
    assert "/events/INFO" in entities
    rec = read_recording(rrd)
    rolled = rec.series("/pair/rolled_distance_m", "Scalars:scalars").array()
    assert abs(float(rolled.max()) - ROLL_M) <= 0.05 * ROLL_M
    events = rec.event_texts()
    assert any("demo phase 3/5 roll: ok" in t for t in events)
    for sysid in (1, 2):  # the analytic model's estimate beside the measurement, not a copy of it
        model = rec.series(f"/cobot/{sysid}/energy/model_J", "Scalars:scalars").array()[:, 0]
        measured = rec.series(f"/cobot/{sysid}/energy/measured_J", "Scalars:scalars").array()[:, 0]
        assert (model[1:] >= model[:-1] - 1e-9).all()
        used_model, used_measured = model[-1] - model[0], measured[-1] - measured[0]
        assert 0.5 < used_model / used_measured < 1.1  # no take-off transients, climbs or turns in it
        assert abs(used_model - used_measured) > 5.0


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(300)
def test_demo_recording_is_cut_in_large_chunks_with_the_live_series(
    finished: DemoRun, tmp_path: Path
) -> None:
    """The demo records without a viewer: large chunks (``gcs.viz.batching.FILE``). Its tlog
    replayed with the live viewer's 0.1 s flushes (how every recording was cut before) gives the
    same series. How much heavier that replay is depends on the mission's wall time (its flushes
    are 0.1 s of wall time; a faster SITL gives fewer): printed here, not asserted."""
    rrd = finished.out / "mission.rrd"
    lean = chunk_stats(rrd)
    assert lean.blueprints == 1
    assert lean.rows_per_chunk > 100, lean.rows_per_chunk  # ~5 rows a chunk with 0.1 s flushes
    heavy_rrd = tmp_path / "flushed_every_0_1_s.rrd"
    recorder = new_recorder(
        load_airframe("titan"),
        GcsOptions(save_rrd=heavy_rrd, batching=LIVE, terrain=TERRAIN, cobots=SYSIDS),
    )
    replay_tlog(finished.out / "mission.tlog", recorder)
    recorder.close()
    heavy = chunk_stats(heavy_rrd)
    ratio = heavy_rrd.stat().st_size / rrd.stat().st_size
    print(
        f"demo .rrd {rrd.stat().st_size / 1e6:.1f} MB in {lean.total_chunks} chunks "
        f"({lean.rows_per_chunk:.0f} rows each); flushed every 0.1 s: "
        f"{heavy_rrd.stat().st_size / 1e6:.1f} MB in {heavy.total_chunks} chunks ({ratio:.1f}x)"
    )
    mine, theirs = read_recording(rrd), read_recording(heavy_rrd)
    series = {e for e in mine.temporal if not e.startswith(_LIVE_ONLY)}
    assert series == {e for e in theirs.temporal if not e.startswith(_LIVE_ONLY)}
    for entity in series:
        for comp, a in mine.temporal[entity].items():
            b = theirs.temporal[entity][comp]
            assert list(a.t_vehicle_s) == list(b.t_vehicle_s), (entity, comp)
            assert a.values == b.values, (entity, comp)


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(300)
def test_demo_tlog_reads_in_mavlogdump(finished: DemoRun) -> None:
    code = (
        "import runpy, sys; from mavlink_dialect.loader import install_into_pymavlink; "
        "install_into_pymavlink(); sys.argv = sys.argv[1:]; runpy.run_path(sys.argv[0], run_name='__main__')"
    )
    dump = subprocess.run(
        [sys.executable, "-c", code, str(VENV_BIN / "mavlogdump.py"), "--dialect", "shapeshifter",
         "--types", "SHAPESHIFTER_CONFIGURATION", str(finished.out / "mission.tlog")],
        capture_output=True, text=True, timeout=120, check=True, cwd=ROOT,
    )  # fmt: skip
    lines = [ln for ln in dump.stdout.splitlines() if "configuration :" in ln]
    configs = [ln.split("configuration : ")[1].split(",")[0] for ln in lines]
    seen = [c for i, c in enumerate(configs) if i == 0 or configs[i - 1] != c]
    # SINGLE_FLIGHT, DOCKING, DOCKED, ROLLING, DOCKED, UNDOCKING, SINGLE_FLIGHT
    assert seen == ["0", "1", "2", "3", "2", "4", "0"]
    plain = subprocess.run(
        [str(VENV_BIN / "mavlogdump.py"), "--types", "HEARTBEAT", str(finished.out / "mission.tlog")],
        capture_output=True, text=True, timeout=120, check=True,
    )  # fmt: skip
    assert sum("HEARTBEAT" in ln for ln in plain.stdout.splitlines()) > 100


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(300)
def test_sigint_mid_mission_stops_every_child(demos: dict[str, Future[Any]]) -> None:
    run, rc = _ended_of(demos, "sigint")
    assert rc == 130, "".join(run.lines)[-3000:]
    report = json.loads((run.out / "mission_report.json").read_text())
    assert report["meta"]["interrupted"]
    assert not report["summary"]["ok"]
    stopped = [p for p in report["phases"] if p["ran"] and not p["ok"]]
    assert len(stopped) == 1
    assert "SIGINT" in stopped[0]["reason"]
    assert [p["ran"] for p in report["phases"]].count(False) >= 2  # the phases after it never ran
    for name in ("sitl", "companion"):
        assert report["meta"]["processes"][name]["exit_code"] is not None


@pytest.mark.slow
@pytest.mark.sitl
@pytest.mark.timeout(300)
def test_a_dying_sitl_ends_the_mission_with_the_reason_and_no_process_left(
    demos: dict[str, Future[Any]],
) -> None:
    run, rc = _ended_of(demos, "sitl-killed")
    assert rc == 1, "".join(run.lines)[-3000:]
    report = json.loads((run.out / "mission_report.json").read_text())
    failed = [p for p in report["phases"] if p["ran"] and not p["ok"]]
    assert len(failed) == 1
    assert "sitl exited with code -9" in failed[0]["reason"]
    assert report["meta"]["processes"]["sitl"]["exit_code"] == -9
    assert report["meta"]["processes"]["companion"]["exit_code"] == 0  # stopped by SIGTERM, cleanly
