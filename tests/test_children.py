"""``shapeshifter.children``: the one launcher, against real processes.

Own process group, TERM then KILL, grandchildren, idempotent and re-entrant stop, exit codes read
without reaping; and both guards against a parent that dies without stopping its children: the
Linux death signal (``PR_SET_PDEATHSIG``, which must outlive the thread that called ``spawn``) and
the parent pipe that ``shapeshifter.parent_watch`` reads. Every wait is on a condition with a wall
cap; no test asserts a duration.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from shapeshifter import children
from shapeshifter.children import Child, spawn, stop_all
from shapeshifter.parent_watch import ENV, PID_ENV, fd_from_env, watch_parent

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable
linux_only = pytest.mark.skipif(not children.HAS_PDEATHSIG, reason="PR_SET_PDEATHSIG is Linux only")


def alive(pid: int) -> bool:
    """The process exists and is not a zombie."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def wait_for(cond: Callable[[], bool], cap_s: float = 20.0) -> bool:
    deadline = time.monotonic() + cap_s
    while time.monotonic() < deadline:
        if cond():
            return True
        time.sleep(0.02)
    return cond()


def read_line(proc: subprocess.Popen[str], cap_s: float = 20.0) -> str:
    assert proc.stdout is not None
    box: list[str] = []
    t = threading.Thread(target=lambda: box.append(proc.stdout.readline() if proc.stdout else ""))
    t.daemon = True
    t.start()
    t.join(cap_s)
    assert box, "no line from the helper process"
    return box[0]


SLEEPER = "import time; print('ready', flush=True); time.sleep(120)"
SPAWNER = """
import subprocess, sys, time
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])
print("grandchild", child.pid, flush=True)
time.sleep(120)
"""
STUBBORN = """
import signal, time
signal.signal(signal.SIGTERM, signal.SIG_IGN)
print("ready", flush=True)
time.sleep(120)
"""


def test_own_group_grandchildren_and_escalation() -> None:
    spawner = spawn([PY, "-c", SPAWNER], name="spawner", stdout=subprocess.PIPE, text=True)
    stubborn = spawn([PY, "-c", STUBBORN], name="stubborn", stdout=subprocess.PIPE, text=True)
    try:
        assert read_line(stubborn.proc) == "ready\n"
        grandchild = int(read_line(spawner.proc).split()[1])
        assert os.getpgid(spawner.pid) == spawner.pid != os.getpgid(0)
        assert os.getsid(spawner.pid) == spawner.pid  # own session: a terminal's Ctrl-C misses it
        assert alive(grandchild)
        stop_all([spawner, stubborn], grace_s=1.0)
        assert not alive(spawner.pid)
        assert not alive(stubborn.pid)
        assert stubborn.killed
        assert stubborn.proc.returncode == -signal.SIGKILL
        assert not spawner.killed
        assert spawner.proc.returncode == -signal.SIGTERM
        assert wait_for(lambda: not alive(grandchild))  # SIGKILLed with what was left of its group
        assert spawner.stop() == -signal.SIGTERM  # idempotent
    finally:
        stop_all([spawner, stubborn], grace_s=0.0)


def test_exit_code_is_read_without_reaping() -> None:
    child = spawn([PY, "-c", "import sys; sys.exit(3)"], name="three")
    assert wait_for(lambda: child.exit_code() is not None)
    assert child.exit_code() == 3
    assert not child.running()
    assert Path(f"/proc/{child.pid}").exists()  # a zombie: the pid (and group id) is still ours
    assert child.proc.returncode is None
    assert child.stop() == 3
    assert child.proc.returncode == 3
    assert not Path(f"/proc/{child.pid}").exists()


def test_a_missing_program_is_a_spawn_error() -> None:
    with pytest.raises(children.SpawnError, match="no-such-program"):
        spawn(["/nonexistent/no-such-program"], name="missing")


def test_stop_from_a_signal_handler_during_stop() -> None:
    """A signal arrives while stop() waits on the grace period and its handler calls stop() too."""
    child = spawn([PY, "-c", STUBBORN], name="stubborn", stdout=subprocess.PIPE, text=True)
    assert read_line(child.proc) == "ready\n"
    inner: list[int | None] = []

    def handler(_signum: int, _frame: object) -> None:
        inner.append(child.stop(grace_s=0.1))

    old = signal.signal(signal.SIGUSR1, handler)
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGUSR1))
    try:
        timer.start()
        outer = child.stop(grace_s=30.0)
    finally:
        timer.cancel()
        signal.signal(signal.SIGUSR1, old)
    assert inner == [-signal.SIGKILL]
    assert outer == -signal.SIGKILL
    assert not alive(child.pid)


def test_the_parent_pipe_is_passed_and_the_environment_cleaned() -> None:
    code = f"import os; fd = int(os.environ['{ENV}']); print(fd, os.fstat(fd).st_mode, flush=True)"
    child = spawn([PY, "-c", code], name="env", stdout=subprocess.PIPE, text=True)
    try:
        fd, mode = (int(x) for x in read_line(child.proc).split())
        assert fd > 2
        import stat

        assert stat.S_ISFIFO(mode)
    finally:
        child.stop()
    env = {ENV: "7", PID_ENV: str(os.getppid())}
    assert fd_from_env(env) == 7
    assert env == {}  # a grandchild does not inherit a descriptor number that is not its own
    # inherited from an ancestor that is alive but not our parent: not ours
    assert fd_from_env({ENV: "7", PID_ENV: str(os.getpid())}) is None
    none = spawn([PY, "-c", f"import os; print(os.environ.get('{ENV}'))"], parent_pipe=False,
                 stdout=subprocess.PIPE, text=True)  # fmt: skip
    try:
        assert read_line(none.proc) == "None\n"
    finally:
        none.stop()


def test_only_the_read_end_of_a_pipe_is_watched(tmp_path: Path) -> None:
    read_fd, write_fd = os.pipe()
    with (tmp_path / "file").open("w") as f:
        try:
            assert watch_parent(f.fileno(), program="test") is None  # a file
            assert watch_parent(write_fd, program="test") is None  # the write end
        finally:
            os.close(read_fd)
            os.close(write_fd)


# -- the parent dies: a middle process spawns the child, the test SIGKILLs the middle one --------

MIDDLE = """
import subprocess, sys, threading, time
sys.path.insert(0, {root!r})
from shapeshifter.children import spawn
argv, death = {argv!r}, {death}
box = []
# spawn from a thread that ends at once: the death signal must follow the launcher thread, not it
t = threading.Thread(target=lambda: box.append(spawn(argv, name="grand", death_signal=death,
                                                      stdout=subprocess.DEVNULL)))
t.start(); t.join()
print(box[0].pid, flush=True)
time.sleep(120)
"""

WATCHER = """
import os, signal, sys, time
sys.path.insert(0, {root!r})
from shapeshifter.parent_watch import watch_parent
def on_term(signum, frame):
    open({marker!r}, "w").write("clean stop")
    sys.exit(0)
signal.signal(signal.SIGTERM, {term_handler})
watch_parent(program="watcher")
time.sleep(120)
"""


def _middle(tmp_path: Path, argv: list[str], death: int) -> tuple[subprocess.Popen[str], int]:
    code = MIDDLE.format(root=str(ROOT), argv=argv, death=int(death))
    middle = subprocess.Popen([PY, "-c", code], stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    grand = int(read_line(middle))
    return middle, grand


def _kill_middle_and_wait(middle: subprocess.Popen[str], grand: int) -> bool:
    try:
        time.sleep(0.5)  # the thread that called spawn() is long gone by now
        assert alive(grand), "the child died with the thread that spawned it"
        t0 = time.monotonic()
        middle.send_signal(signal.SIGKILL)
        middle.wait(10)
        gone = wait_for(lambda: not alive(grand), cap_s=20.0)
        print(f"\nchild gone {time.monotonic() - t0:.2f} s after its parent's SIGKILL")
        return gone
    finally:
        if alive(grand):
            os.kill(grand, signal.SIGKILL)


@linux_only
def test_death_signal_ends_a_child_that_does_not_watch_the_pipe(tmp_path: Path) -> None:
    middle, grand = _middle(tmp_path, ["sleep", "120"], signal.SIGKILL)
    assert _kill_middle_and_wait(middle, grand)


def test_parent_pipe_alone_ends_a_watching_child_cleanly(tmp_path: Path) -> None:
    marker = tmp_path / "stopped"
    code = WATCHER.format(root=str(ROOT), marker=str(marker), term_handler="on_term")
    middle, grand = _middle(tmp_path, [PY, "-c", code], 0)  # no death signal: the pipe only
    assert _kill_middle_and_wait(middle, grand)
    assert marker.read_text() == "clean stop"  # through its own SIGTERM handler


def test_parent_pipe_ends_a_child_that_ignores_sigterm(tmp_path: Path) -> None:
    code = WATCHER.format(root=str(ROOT), marker="", term_handler="signal.SIG_IGN")
    middle, grand = _middle(tmp_path, [PY, "-c", code], 0)
    assert _kill_middle_and_wait(middle, grand)  # os._exit after the grace period


def test_stop_all_without_arguments_stops_every_live_child() -> None:
    a = spawn([PY, "-c", SLEEPER], name="a", stdout=subprocess.DEVNULL)
    b = spawn([PY, "-c", SLEEPER], name="b", stdout=subprocess.DEVNULL)
    stop_all(grace_s=5.0)
    assert a.stopped
    assert b.stopped
    assert not alive(a.pid)
    assert not alive(b.pid)


def test_child_repr_and_pid() -> None:
    c: Child = spawn([PY, "-c", "pass"], name="quick")
    c.stop()
    assert "quick" in repr(c)
    assert c.pgid == c.pid


@linux_only
def test_why_the_launcher_thread_the_death_signal_follows_the_forking_thread() -> None:
    """Forked straight from a thread that then ends, a child with PR_SET_PDEATHSIG dies with that
    thread although its parent process lives on: the reason spawn() forks on its own thread."""
    box: list[subprocess.Popen[bytes]] = []

    def fork_here() -> None:
        box.append(
            subprocess.Popen(
                ["sleep", "120"],
                start_new_session=True,
                preexec_fn=children._child_setup(os.getpid(), signal.SIGKILL),  # noqa: PLW1509
            )
        )

    t = threading.Thread(target=fork_here)
    t.start()
    t.join()
    proc = box[0]
    try:
        assert wait_for(lambda: proc.poll() is not None, cap_s=20.0)
        assert proc.returncode == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(10)
