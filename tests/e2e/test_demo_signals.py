"""``shapeshifter demo`` under stop signals and SIGKILL, against the real processes.

Each test runs the real demo as a subprocess (SITL and companion as its children, the GCS in its
process), sends SIGINT / SIGTERM / SIGHUP at a moment of the run -- during the start-up, inside a
phase, at a phase boundary -- and more of them 0, 0.1 or 0.3 s later, while the first one's clean-up
runs. Every run must end with the exit code of its first signal (128 + N), a report that names the
reason and every signal received, and no process left: every process that carries the run's tag in
its environment (the demo passes its environment to its children) is gone, found through /proc, not
through the process tree, so an orphan reparented to init counts too. SIGKILL of the demo: the
children are gone on their own (death signal, parent pipe), polled with a wall cap; the time it took
is printed (``-s``), never asserted. The demos of all cases run three at a time from one module
fixture (each its own tagged process tree on free ports); each test asserts on its own case.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TAG = "SHAPESHIFTER_TEST_RUN"
CLOCK = "demo: SITL clock running"
GCS_UP = "demo: GCS on udp"
pytestmark = [pytest.mark.slow, pytest.mark.sitl, pytest.mark.timeout(900)]  # the first case waits for all


def tagged(tag: str) -> list[int]:
    """Live (not zombie) processes whose environment holds ``TAG=tag``."""
    needle = f"{TAG}={tag}".encode()
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            if needle not in (d / "environ").read_bytes().split(b"\0"):
                continue
            state = (d / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z":
            found.append(int(d.name))
    return found


def wait_gone(tag: str, cap_s: float) -> tuple[list[int], float]:
    """Poll until no tagged process is left (or ``cap_s``); (what is left, seconds it took)."""
    t0 = time.monotonic()
    left = tagged(tag)
    while left and time.monotonic() - t0 < cap_s:
        time.sleep(0.02)
        left = tagged(tag)
    return left, time.monotonic() - t0


@dataclass
class Demo:
    proc: subprocess.Popen[str]
    out: Path
    tag: str
    lines: list[str] = field(default_factory=list)
    children: dict[str, int] = field(default_factory=dict)

    def text(self) -> str:
        return "".join(self.lines)

    def wait_line(self, prefix: str, cap_s: float = 240.0) -> None:
        deadline = time.monotonic() + cap_s
        while time.monotonic() < deadline:
            if any(ln.startswith(prefix) for ln in list(self.lines)):
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.02)
        pytest.fail(f"no line {prefix!r} within {cap_s} s; output:\n{self.text()[-3000:]}")

    def report(self) -> dict[str, object]:
        data: dict[str, object] = json.loads((self.out / "mission_report.json").read_text())
        return data

    def kill_all(self) -> None:
        for pid in [self.proc.pid, *tagged(self.tag)]:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        self.proc.wait(10)


def start_demo(out: Path) -> Demo:
    tag = uuid.uuid4().hex
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "shapeshifter.cli", "demo", "--out", str(out),
            "--roll-distance-m", "10", "--no-progress", "--wall-limit-s", "300",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1", TAG: tag},
    )  # fmt: skip
    demo = Demo(proc, out, tag)

    def pump() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            demo.lines.append(line)
            if line.startswith("demo: started "):
                demo.children[line.split()[2]] = int(line.split("pid ")[1].split(",")[0])

    threading.Thread(target=pump, daemon=True).start()
    return demo


INT, TERM, HUP = signal.SIGINT, signal.SIGTERM, signal.SIGHUP

# (id, line to wait for, seconds after it, [(signal, seconds after the previous one)])
CASES = [
    ("startup-term", GCS_UP, 0.3, [(TERM, 0.0)]),
    ("startup-int-term-0.1", GCS_UP, 0.3, [(INT, 0.0), (TERM, 0.1)]),
    ("phase-term-term-at-once", CLOCK, 1.0, [(TERM, 0.0), (TERM, 0.0)]),
    ("phase-term-term-0.1", CLOCK, 1.0, [(TERM, 0.0), (TERM, 0.1)]),
    ("phase-term-term-0.3", CLOCK, 1.0, [(TERM, 0.0), (TERM, 0.3)]),
    ("phase-int-term-at-once", CLOCK, 1.0, [(INT, 0.0), (TERM, 0.0)]),
    ("phase-term-int-int-0.1", CLOCK, 1.0, [(TERM, 0.0), (INT, 0.1), (INT, 0.1)]),
    ("phase-hup", CLOCK, 1.0, [(HUP, 0.0)]),
    ("phase-hup-int-0.3", CLOCK, 1.0, [(HUP, 0.0), (INT, 0.3)]),
    ("boundary-term-x3-0.1", "phase 1/5 survey:", 0.0, [(TERM, 0.0), (TERM, 0.1), (TERM, 0.1)]),
]


@dataclass
class Outcome:
    """What became of one case's demo: its exit code, the seconds from the first signal to the
    exit, and the tagged processes left behind; or the failure that stopped the case early."""

    demo: Demo | None = None
    rc: int | None = None
    took_s: float = 0.0
    left: list[int] = field(default_factory=list)
    children: int = 0  # the SIGKILL case: how many it had
    error: BaseException | None = None


def run_case(out: Path, when: str, after_s: float, signals: list[tuple[int, float]]) -> Outcome:
    outcome = Outcome()
    try:
        demo = outcome.demo = start_demo(out)
        try:
            demo.wait_line(when)
            time.sleep(after_s)
            t0 = time.monotonic()
            for sig, gap_s in signals:
                time.sleep(gap_s)
                os.kill(demo.proc.pid, sig)
            outcome.rc = demo.proc.wait(timeout=120)
            outcome.took_s = time.monotonic() - t0
            outcome.left, _ = wait_gone(demo.tag, cap_s=10.0)
        finally:
            if demo.proc.poll() is None or tagged(demo.tag):
                demo.kill_all()
    except BaseException as exc:  # pytest.fail's Failed too: re-raised by the case's test
        outcome.error = exc
    return outcome


CONCURRENT = 3  # demos at a time: each mostly waits (start-up chain, signals, clean-up)


SIGKILL = "sigkill"  # the outcome of test_sigkill_of_the_demo_ends_its_children


@pytest.fixture(scope="module")
def outcomes(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Outcome]:
    """The selected cases' demos, run ``CONCURRENT`` at a time (each is one process tree of its
    own on free ports, tagged apart), so their waits overlap; each case's test reads its outcome
    (the SIGKILL test's under ``SIGKILL``)."""
    items = [item for item in request.session.items if item.module is request.module]
    selected = {item.callspec.id for item in items if hasattr(item, "callspec")}
    root = tmp_path_factory.mktemp("signals")
    longest_first = sorted(CASES, key=lambda c: not c[0].startswith("boundary"))  # it flies phase 1
    with ThreadPoolExecutor(CONCURRENT) as pool:
        futures = {
            cid: pool.submit(run_case, root / cid / "mission_out", when, after_s, signals)
            for cid, when, after_s, signals in longest_first
            if cid in selected
        }
        if any(item.originalname == "test_sigkill_of_the_demo_ends_its_children" for item in items):
            futures[SIGKILL] = pool.submit(sigkill_case, root / SIGKILL / "mission_out")
    return {cid: f.result() for cid, f in futures.items()}


@pytest.mark.parametrize(("when", "after_s", "signals"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_stop_signals_end_every_child_and_write_the_report(
    request: pytest.FixtureRequest,
    outcomes: dict[str, Outcome],
    when: str,
    after_s: float,
    signals: list[tuple[int, float]],
) -> None:
    outcome = outcomes[request.node.callspec.id]
    if outcome.error is not None:
        raise outcome.error
    demo, rc, took_s = outcome.demo, outcome.rc, outcome.took_s
    assert demo is not None
    assert outcome.left == [], f"processes left behind: {outcome.left}\n{demo.text()[-3000:]}"
    out = demo.text()
    sent_at = [(signal.Signals(s).name, g) for s, g in signals]
    print(f"\n{when!r}+{after_s} s {sent_at}: exit {rc} {took_s:.1f} s after the first signal")
    assert "Traceback" not in out, out[-3000:]
    report = demo.report()
    meta = report["meta"]
    assert isinstance(meta, dict)
    received = meta["signals"]
    sent = {signal.Signals(s).name for s, _ in signals}
    assert received, out[-3000:]
    assert set(received) <= sent
    first = signal.Signals[received[0]]
    assert rc == 128 + first, out[-3000:]  # 130 INT, 143 TERM, 129 HUP: the first signal's
    assert meta["exit_code"] == rc
    assert meta["interrupted"]
    assert first.name in meta["stop_reason"]
    assert f"demo: {meta['stop_reason']}" in out
    md = (demo.out / "mission_report.md").read_text()
    assert "**Interrupted**" in md
    assert first.name in md
    phases = report["phases"]
    assert isinstance(phases, list)
    assert not any(p["ok"] for p in phases[1:])  # the phase it stopped in, and the rest, are not ok
    for name, pid in demo.children.items():  # each child stopped by the demo, its exit code known
        assert meta["processes"][name]["exit_code"] is not None, name
        with pytest.raises(ProcessLookupError):
            os.killpg(pid, 0)  # nothing left in its process group


def sigkill_case(out: Path) -> Outcome:
    """The demo SIGKILLed inside phase 1; ``left``: its children still running 20 s later."""
    outcome = Outcome()
    try:
        demo = outcome.demo = start_demo(out)
        try:
            demo.wait_line(CLOCK)
            time.sleep(1.0)  # inside phase 1
            kids = set(tagged(demo.tag)) - {demo.proc.pid}
            assert set(demo.children.values()) <= kids, (demo.children, kids)
            t0 = time.monotonic()
            demo.proc.send_signal(signal.SIGKILL)
            demo.proc.wait(10)
            outcome.left, _ = wait_gone(demo.tag, cap_s=20.0)
            outcome.took_s = time.monotonic() - t0
            outcome.children = len(kids)
        finally:
            if tagged(demo.tag):
                demo.kill_all()
    except BaseException as exc:
        outcome.error = exc
    return outcome


def test_sigkill_of_the_demo_ends_its_children(outcomes: dict[str, Outcome]) -> None:
    outcome = outcomes[SIGKILL]
    if outcome.error is not None:
        raise outcome.error
    took_s = outcome.took_s
    print(f"\nSIGKILL of the demo: its {outcome.children} children gone {took_s:.2f} s after the kill")
    assert outcome.left == [], f"children still running 20 s after the demo was SIGKILLed: {outcome.left}"
