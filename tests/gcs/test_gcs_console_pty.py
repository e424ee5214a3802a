"""The console as an operator meets it: ``shapeshifter gcs`` on a pseudo-terminal (its controlling
terminal, readline on), fed by two synthetic Cobots over UDP. Ctrl-C during a ``wait`` cancels the
wait and the console stays; a command to a sysid nothing was heard from is refused at once with
the sysids heard; ``status N``; mode aliases; ``quit`` while a Cobot is armed asks first; the
history is kept across restarts."""

from __future__ import annotations

import contextlib
import os
import pty
import re
import select
import signal
import sys
import time
from pathlib import Path

import pytest

from gcs.synthetic import TrafficSource

ROOT = Path(__file__).resolve().parents[2]
pytestmark = [pytest.mark.timeout(180)]


class Terminal:
    def __init__(self, argv: list[str], env: dict[str, str]) -> None:
        pid, fd = pty.fork()
        if pid == 0:  # the child: the pty is its controlling terminal
            os.chdir(ROOT)
            os.execve(argv[0], argv, env)
        self.pid, self.fd = pid, fd
        self.out = ""

    def read_until(self, pattern: str, timeout_s: float = 30.0) -> str:
        end = time.monotonic() + timeout_s
        while not re.search(pattern, self.out):
            left = end - time.monotonic()
            assert left > 0, f"no {pattern!r} in:\n{self.out[-2000:]}"
            ready, _, _ = select.select([self.fd], [], [], min(left, 0.2))
            if ready:
                try:
                    self.out += os.read(self.fd, 65536).decode(errors="replace")
                except OSError:
                    break
        return self.out

    def send(self, text: str) -> None:
        os.write(self.fd, text.encode())

    def wait(self, timeout_s: float = 30.0) -> int:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with_status = os.waitpid(self.pid, os.WNOHANG)
            if with_status[0]:
                return os.waitstatus_to_exitcode(with_status[1])
            with contextlib.suppress(AssertionError):
                self.read_until(r"$^", 0.1)
        os.kill(self.pid, signal.SIGKILL)
        raise AssertionError(f"the GCS did not exit:\n{self.out[-2000:]}")


def _start(tmp_path: Path) -> Terminal:
    env = {**os.environ, "SHAPESHIFTER_GCS_HISTORY": str(tmp_path / "history"), "PYTHONUNBUFFERED": "1"}
    argv = [
        sys.executable,
        "-m",
        "shapeshifter.cli",
        "gcs",
        "--connect",
        "udpin:127.0.0.1:0",
        "--tlog",
        "none",
        "--save",  # headless: no viewer to start
        str(tmp_path / "console.rrd"),
    ]
    return Terminal(argv, env)


def test_the_console_on_a_terminal(tmp_path: Path) -> None:
    term = _start(tmp_path)
    try:
        out = term.read_until(r"gcs> ")
        port = int(re.search(r"local 127\.0\.0\.1:(\d+)", out).group(1))  # type: ignore[union-attr]
        source = TrafficSource(port)
        source.run(100)  # both Cobots heard (armed, OFFBOARD)

        term.send("arm 9\r")
        term.read_until(r"no Cobot 9 heard \(heard: 1, 2\)")
        term.send("status 1\r")
        term.read_until(r"Cobot 1: OFFBOARD, ARMED.*\n.*battery.*\n.*heartbeat [\d.]+ s ago")

        mark = len(term.out)
        term.send('wait "alt(1) > 1000" 600\r')
        time.sleep(1.0)
        term.send("\x03")  # Ctrl-C: the wait is given up, the console stays
        term.read_until(r"interrupted")
        assert "Traceback" not in term.out[mark:]
        term.send("status\r")
        term.read_until(r"companion|link: \d+ messages")

        term.send("quit\r")
        term.read_until(r"Cobot 1, Cobot 2 are armed; leave the GCS anyway\? \[y/N\]")
        term.send("n\r")
        term.read_until(r"staying")
        term.send("quit\r")
        term.read_until(r"leave the GCS anyway")
        term.send("y\r")
        code = term.wait()
        assert code == 0, term.out[-1500:]
        source.close()
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(term.pid, signal.SIGKILL)
    history = (tmp_path / "history").read_text()
    assert "status 1" in history
    assert "arm 9" in history

    again = _start(tmp_path)  # the history is there after a restart (Up arrow = previous line)
    try:
        again.read_until(r"gcs> ")
        again.send("\x1b[A")
        again.read_until(r"gcs> quit")
        again.send("\x15quit\r")  # Ctrl-U clears the line; nothing heard, nothing armed: no question
        assert again.wait() == 0
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.kill(again.pid, signal.SIGKILL)


@pytest.mark.parametrize(
    ("typed", "mode"),
    [("loiter", "AUTO.LOITER"), ("Hold", "AUTO.LOITER"), ("rtl", "AUTO.RTL"), ("RETURN", "AUTO.RTL"),
     ("land", "AUTO.LAND"), ("posctl", "POSCTL"), ("position", "POSCTL"), ("auto.mission", "AUTO.MISSION")],
)  # fmt: skip
def test_mode_names_as_mavproxy_and_qgc_take_them(typed: str, mode: str) -> None:
    from mavlink_dialect import px4_modes

    assert px4_modes.parse_mode(typed) == px4_modes.MODES[mode]
    with pytest.raises(ValueError, match="or loiter, hold"):
        px4_modes.parse_mode("hover")


def test_a_second_tab_after_a_name_does_not_repeat_it() -> None:
    import io

    from gcs.link.udp import open_link
    from gcs.operator.commands import COMMANDS
    from gcs.operator.console import Console
    from gcs.session.session import GcsSession

    session = GcsSession(open_link("udpin:127.0.0.1:0"))
    try:
        console = Console(session, stdin=io.StringIO(), stdout=io.StringIO())
        takeoff = COMMANDS["takeoff"]
        assert console.complete_operator(takeoff, "al", "takeoff 1 al") == ["alt_m="]
        assert console.complete_operator(takeoff, "", "takeoff 1 alt_m=") == []  # readline splits at "="
        assert console.complete_operator(takeoff, "", "takeoff 1 alt_m=5 ") == []
    finally:
        session.close()
