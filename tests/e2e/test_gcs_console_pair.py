"""The console as an operator meets it, against the real processes: the SITL (two Cobots,
lockstep) and the companion (lockstep) on free ports, and ``shapeshifter gcs`` on a
pseudo-terminal (its controlling terminal, readline on). Typed as an operator types:

* a command to a sysid nothing was heard from is refused at once with the sysids heard;
* ``roll rate 100``, ``goto 1 10000 0 -3`` and ``takeoff 1 alt_m=5000`` are refused locally, the
  roll against the limit the companion itself reports; ``limits`` changes them;
* take-off is followed by its progress until "reached";
* Ctrl-C during a ``wait`` cancels it and the console stays; ``quit`` while armed asks first;
* docked (a mission file, as an operator would run it), ``roll rate 100 force`` goes out, the
  companion acks ROLLING and refuses every setpoint: the console says DENIED with the
  companion's reason and the stream stops;
* undocked, the companion hands the top Cobot back in AUTO.LOITER: a mode change "by the
  companion", no failsafe.

Every wait is on a condition the console prints (vehicle time inside the console's own ``wait``
and mission steps); the wall-clock limits only bound a hang.
"""

from __future__ import annotations

import contextlib
import os
import pty
import re
import select
import signal
import sys
import time
from collections.abc import Iterator

import pytest
from chain import ROOT, Chain, free_ports

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(600)]

DOCK = """
[mission]
name = "dock"
timeout_s = 60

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
"""


UNDOCK = """
[mission]
name = "undock"
timeout_s = 60

[[step]]
until = "config() == 'DOCKED'"

[[step]]
command = "undock"
until = "config() == 'SINGLE_FLIGHT' and not docked(1) and not docked(2)"
timeout_s = 90
retry_s = 1.0

[[step]]
until = "mode(1) == 'AUTO.LOITER'"
timeout_s = 10
"""


class Terminal:
    """A child on a pseudo-terminal; ``read_until`` collects its output (the cap bounds a hang)."""

    def __init__(self, argv: list[str], env: dict[str, str]) -> None:
        pid, fd = pty.fork()
        if pid == 0:  # the child: the pty is its controlling terminal
            os.chdir(ROOT)
            os.execve(argv[0], argv, env)
        self.pid, self.fd = pid, fd
        self.out = ""

    def read_until(self, pattern: str, since: int = 0, cap_s: float = 240.0) -> re.Match[str]:
        end = time.monotonic() + cap_s
        while (m := re.search(pattern, self.out[since:])) is None:
            left = end - time.monotonic()
            assert left > 0, f"no {pattern!r} in:\n{self.out[since:][-3000:]}"
            ready, _, _ = select.select([self.fd], [], [], min(left, 0.2))
            if ready:
                try:
                    self.out += os.read(self.fd, 65536).decode(errors="replace")
                except OSError:  # the child closed the terminal
                    tail = self.out[since:][-3000:]
                    raise AssertionError(f"no {pattern!r}; the GCS ended:\n{tail}") from None
        return m

    def type(self, line: str) -> int:
        """Type ``line`` and Enter; returns where its output starts."""
        mark = len(self.out)
        os.write(self.fd, (line + "\r").encode())
        return mark

    def exit_code(self, cap_s: float = 60.0) -> int:
        end = time.monotonic() + cap_s
        while time.monotonic() < end:
            pid, status = os.waitpid(self.pid, os.WNOHANG)
            if pid:
                return os.waitstatus_to_exitcode(status)
            with contextlib.suppress(AssertionError):
                self.read_until(r"$^", cap_s=0.1)  # drain what it still writes
        raise AssertionError(f"the GCS did not exit:\n{self.out[-2000:]}")


@pytest.fixture(scope="module")
def console(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Terminal]:
    d = tmp_path_factory.mktemp("console_pair")
    (d / "dock.toml").write_text(DOCK)
    (d / "undock.toml").write_text(UNDOCK)
    gcs_port, c0, c1 = free_ports(3)
    with Chain(d) as processes:
        processes.companion((c0, c1), gcs_port)
        processes.sitl(api_remote_ports=[c0, c1])
        env = {**os.environ, "SHAPESHIFTER_GCS_HISTORY": str(d / "history"), "PYTHONUNBUFFERED": "1"}
        term = Terminal(
            [sys.executable, "-m", "shapeshifter.cli", "gcs", "--connect", f"udpin:127.0.0.1:{gcs_port}",
             "--tlog", str(d / "console.tlog"), "--save", str(d / "console.rrd")],
            env,
        )  # fmt: skip
        term.dock_file = d / "dock.toml"  # type: ignore[attr-defined]
        try:
            term.read_until(r"gcs> ")
            at = term.type(
                "wait \"heard(1) and heard(2) and config() == 'SINGLE_FLIGHT' and alt(1) > -1\" 60"
            )
            term.read_until(r"wait: met", at)
            yield term
        finally:
            (d / "transcript.txt").write_text(term.out)  # what the operator saw, for a failure's reader
            with contextlib.suppress(ProcessLookupError):
                os.kill(term.pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(term.pid, 0)


def test_refused_locally_before_anything_is_sent(console: Terminal) -> None:
    at = console.type("arm 9")
    console.read_until(r"arm -> 9/1: REFUSED_LOCALLY \(no Cobot 9 heard \(heard: 1, 2\)\)", at)
    at = console.type("roll rate 100")
    console.read_until(
        r"REFUSED_LOCALLY \(100\.00 rad/s is above the companion's 4\.00 rad/s roll limit; "
        r"add 'force' to send it anyway\)",
        at,
    )
    at = console.type("goto 1 10000 0 -3")
    far = r"goto -> 1/1: REFUSED_LOCALLY \(the target is \d+ m from Cobot 1, beyond the 1000 m goto limit"
    console.read_until(far, at)
    at = console.type("takeoff 1 alt_m=5000")
    console.read_until(r"REFUSED_LOCALLY \(take-off altitude 5000 m is above the 20 m limit", at)
    at = console.type("status")
    console.read_until(r"limits: goto <= 1000 m away, altitude <= 20 m, roll rate <= 4\.00 rad/s", at)
    at = console.type("limits max_alt_m=30")
    console.read_until(r"limits: goto <= 1000 m away, altitude <= 30 m", at)
    at = console.type("takeoff 1 alt_m=25")  # within the new limit: sent, PX4 refuses it (disarmed)
    console.read_until(r"takeoff -> 1/1: (DENIED|TEMPORARILY_REJECTED|FAILED)", at)
    at = console.type("limits max_alt_m=20")
    console.read_until(r"altitude <= 20 m", at)
    at = console.type("stop 7")
    console.read_until(r"stop -> 7/1: REFUSED_LOCALLY \(no Cobot 7 heard \(heard: 1, 2\)\)", at)


def test_take_off_progress_ctrl_c_and_quit_while_armed(console: Terminal) -> None:
    at = console.type("arm 1")
    console.read_until(r"arm -> 1/1: ACCEPTED", at)
    at = console.type("takeoff 1 alt_m=3")
    console.read_until(r"takeoff -> 1/1: ACCEPTED", at)
    at = console.type("status 1")
    console.read_until(r"flying: takeoff, since", at)
    console.read_until(r"progress\s+takeoff: reached [23]\.\d m after", at)

    at = console.type('wait "alt(1) > 1000" 600')
    console.read_until(r"waiting up to 600 s \(vehicle time\) for alt\(1\) > 1000", at)
    os.write(console.fd, b"\x03")  # Ctrl-C: the wait is given up, the console stays
    console.read_until(r"interrupted", at)
    assert "wait: TIMED OUT" not in console.out[at:]
    assert "Traceback" not in console.out[at:]

    at = console.type("quit")
    console.read_until(r"Cobot 1 is armed; leave the GCS anyway\? \[y/N\]", at)
    at = console.type("n")
    console.read_until(r"staying", at)
    at = console.type("status 1")
    console.read_until(r"Cobot 1: \S+, ARMED", at)


def test_a_refused_setpoint_stream_is_denied_and_stopped(console: Terminal) -> None:
    at = console.type(f"mission {console.dock_file}")  # type: ignore[attr-defined]
    console.read_until(r"mission dock: (completed|FAILED)", at)
    assert "mission dock: completed" in console.out[at:], console.out[at:][-3000:]
    at = console.type("status 1")
    console.read_until(r"pair: DOCKED[\s\S]*?companion \(docking phase\): [^\n]*docking done", at)
    at = console.type("roll rate 100 force")
    m = console.read_until(r"roll rate 100 rad/s -> 191/191: (\S+) \((.*)\)", at)
    assert m.group(1) == "DENIED", m.group(0)
    assert "roll setpoint refused: 100.00 rad/s above the 4.00 limit" in m.group(2)
    assert "setpoint stream stopped; asked DOCKED again: ACCEPTED" in m.group(2)


def test_the_companions_hand_back_after_undocking_is_no_failsafe(console: Terminal) -> None:
    at = console.type(f"mission {console.dock_file.with_name('undock.toml')}")  # type: ignore[attr-defined]
    console.read_until(r"mission undock: (completed|FAILED)", at)
    out = console.out[at:]
    assert "mission undock: completed" in out, out[-3000:]
    assert re.search(r"sys1 mode\s+mode \S+ -> AUTO\.LOITER \(by the companion\)", out), out[-3000:]
    assert not re.search(r"sys\d+ failsafe", out), out[-3000:]
    at = console.type("quit force")
    assert console.exit_code() == 0, console.out[at:][-2000:]
