"""The one child-process launcher: every process Shapeshifter starts is started by :func:`spawn`.

A child runs in its own session and process group (``start_new_session``): a terminal's Ctrl-C
reaches only its parent, which then stops its children in order, and :meth:`Child.stop` reaches
whatever the child started in turn. Two guards end a child whose parent died without stopping it
(a SIGKILL, a crash), instead of a ``--duration`` backstop half an hour later:

* Linux: ``PR_SET_PDEATHSIG`` (``death_signal``, SIGTERM by default), set by ``prctl`` in the
  child between fork and exec; if the parent died before that, the child exits at once. The kernel
  sends the signal when the *thread* that forked the child ends, not the process, so ``spawn``
  forks on one long-lived launcher thread of this module (a daemon thread that lives as long as
  the process), whichever thread calls it.
* Everywhere: a pipe. The child inherits its read end (the descriptor number in
  ``$SHAPESHIFTER_PARENT_FD``, this process's pid in ``$SHAPESHIFTER_PARENT_PID``), the parent
  keeps the write end, and the kernel closes that when the
  parent dies. Our own programs (``sitl``, ``companion``) watch it with
  :func:`shapeshifter.parent_watch.watch_parent` and are gone within 2 s; other programs (the rerun
  viewer) ignore it and rely on the first guard.

:meth:`Child.stop` sends SIGTERM to the group, waits up to ``grace_s`` for the leader to exit,
SIGKILLs the group and waits again, SIGKILLs what is left in the group (grandchildren) while the
leader's unreaped zombie still holds the group's id, closes the pipe and reaps the leader. It is
idempotent and re-entrant (a second call from a signal handler's path or another thread finishes
the work or returns the exit code), never raises for a process that is already gone, and never
blocks without a timeout. :func:`stop_all` stops several children on one shared grace period.

Standard library only (the companion's install and every test can use it).
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import IO, Any

from .parent_watch import ENV as PARENT_FD_ENV
from .parent_watch import PID_ENV as PARENT_PID_ENV

__all__ = ["PARENT_FD_ENV", "Child", "SpawnError", "group_alive", "spawn", "stop_all"]

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


class SpawnError(OSError):
    """The program could not be started (not found, not executable); the message names it."""


def _load_prctl() -> Callable[..., int] | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
        prctl = libc.prctl
    except (OSError, AttributeError):
        return None
    prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong]
    prctl.restype = ctypes.c_int
    fn: Callable[..., int] = prctl
    return fn


_PRCTL = _load_prctl()  # resolved here, in the parent: the child only calls it
HAS_PDEATHSIG = _PRCTL is not None


def _child_setup(parent_pid: int, death_signal: int) -> Callable[[], None]:
    """Runs in the child after fork, before exec: no imports, no locks, no allocation to speak of."""
    prctl = _PRCTL

    def setup() -> None:
        if prctl is not None and death_signal:
            prctl(_PR_SET_PDEATHSIG, death_signal, 0, 0, 0)
        if os.getppid() != parent_pid:  # the parent died before the guard was in place
            os._exit(1)

    return setup


def group_alive(pgid: int) -> bool:
    """Whether any process of group ``pgid`` exists (zombies included)."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class Child:
    """A started child: the leader of its own process group (``pgid == pid``)."""

    def __init__(self, name: str, argv: Sequence[str], proc: subprocess.Popen[Any], watch_fd: int | None):
        self.name = name
        self.argv = list(argv)
        self.proc = proc
        self.killed = False  # needed SIGKILL after the grace period
        self._watch_fd = watch_fd  # our write end of the parent pipe; closed when stopped
        self._lock = threading.RLock()  # re-entrant: a signal handler on the same thread gets in
        self._stopped = False

    def __repr__(self) -> str:
        return f"Child({self.name!r}, pid={self.pid}, exit_code={self.exit_code()})"

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def pgid(self) -> int:
        return self.proc.pid

    @property
    def stopped(self) -> bool:
        return self._stopped

    def exit_code(self) -> int | None:
        """None while it runs; else its exit code (negative: the signal that ended it). Does not
        reap the leader, so its pid and group id stay ours until :meth:`stop`."""
        if self.proc.returncode is not None:
            return self.proc.returncode
        waitid = getattr(os, "waitid", None)
        if waitid is None:  # no waitid on this platform: poll (and reap)
            return self.proc.poll()
        try:
            info = waitid(os.P_PID, self.pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
        except ChildProcessError:  # reaped by someone else
            return self.proc.poll()
        except InterruptedError:
            return None
        if info is None:
            return None
        if info.si_code in (os.CLD_KILLED, os.CLD_DUMPED):
            return -int(info.si_status)
        return int(info.si_status)

    def running(self) -> bool:
        return self.exit_code() is None

    def signal_group(self, sig: int) -> bool:
        """Send ``sig`` to the child's group; False when nothing of it is left to signal."""
        if self.proc.returncode is not None and not group_alive(self.pgid):
            return False  # leader reaped and the group empty: its id may be someone else's now
        try:
            os.killpg(self.pgid, sig)
        except (ProcessLookupError, PermissionError):
            return False
        return True

    def wait_exit(self, timeout_s: float) -> int | None:
        """Wait up to ``timeout_s`` for the leader to exit, without reaping it; its exit code or None."""
        deadline = time.monotonic() + max(0.0, timeout_s)
        delay = 0.002
        while True:
            code = self.exit_code()
            if code is not None:
                return code
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                return None
            time.sleep(min(delay, remaining))
            delay = min(delay * 2.0, 0.05)

    def stop(self, grace_s: float = 8.0, kill_wait_s: float = 5.0) -> int | None:
        """SIGTERM the group, wait ``grace_s``, SIGKILL, reap; returns the exit code (negative:
        the signal). Idempotent; returns None only if the leader survived SIGKILL ``kill_wait_s``."""
        with self._lock:
            if self._stopped:
                return self.proc.returncode
            if self.exit_code() is None:
                self.signal_group(signal.SIGTERM)
            if self.wait_exit(grace_s) is None:
                self.killed = True
                self.signal_group(signal.SIGKILL)
                self.wait_exit(kill_wait_s)
            # Whatever the leader left behind in its group (its zombie still holds the group's id).
            if group_alive(self.pgid):
                self.signal_group(signal.SIGKILL)
            self._close_watch()
            code = self._reap(kill_wait_s)
            if code is not None:
                self._stopped = True
                _LIVE.pop(self, None)
            return code

    def _close_watch(self) -> None:
        fd, self._watch_fd = self._watch_fd, None
        if fd is not None:
            with contextlib.suppress(OSError):
                os.close(fd)

    def _reap(self, timeout_s: float) -> int | None:
        deadline = time.monotonic() + timeout_s
        while True:
            code = self.proc.poll()  # Popen's own lock is only tried, never waited on
            if code is not None:
                return code
            if time.monotonic() >= deadline:
                return None
            time.sleep(0.01)


# Every child started and not yet stopped, oldest first, for stop_all() at the end of a program.
_LIVE: dict[Child, None] = {}


class _Launcher:
    """The long-lived thread every child is forked from (PR_SET_PDEATHSIG follows that thread)."""

    def __init__(self) -> None:
        self._jobs: queue.SimpleQueue[tuple[Callable[[], Any], dict[str, Any], threading.Event]]
        self._jobs = queue.SimpleQueue()
        self._thread: threading.Thread | None = None
        self._guard = threading.Lock()

    def call(self, fn: Callable[[], Any]) -> Any:
        if threading.current_thread() is self._thread:  # spawn() from an on_start callback
            return fn()
        with self._guard:
            if self._thread is None or not self._thread.is_alive():
                self._thread = threading.Thread(target=self._serve, name="shapeshifter-launcher", daemon=True)
                self._thread.start()
        box: dict[str, Any] = {}
        done = threading.Event()
        self._jobs.put((fn, box, done))
        try:
            done.wait()
        except BaseException:  # interrupted (a stop signal): do not fork after the caller gave up
            with self._guard:
                box.setdefault("cancelled", True)
            if not box["cancelled"]:
                done.wait(10.0)  # the fork is under way: let on_start record the child
            raise
        if "error" in box:
            raise box["error"]
        return box["value"]

    def _serve(self) -> None:
        while True:
            fn, box, done = self._jobs.get()
            with self._guard:
                cancelled = box.setdefault("cancelled", False)
            try:
                if not cancelled:
                    box["value"] = fn()
            except BaseException as exc:  # handed back to the caller
                box["error"] = exc
            finally:
                done.set()


_LAUNCHER = _Launcher()


def spawn(
    argv: Sequence[str],
    *,
    name: str = "",
    cwd: str | Path | None = None,
    env: Mapping[str, str] | None = None,
    stdin: int | IO[Any] | None = subprocess.DEVNULL,
    stdout: int | IO[Any] | None = None,
    stderr: int | IO[Any] | None = None,
    text: bool = False,
    bufsize: int = -1,
    death_signal: int = signal.SIGTERM,
    parent_pipe: bool = True,
    on_start: Callable[[Child], None] | None = None,
) -> Child:
    """Start ``argv`` in its own process group, guarded against the death of this process.

    ``env``: the whole environment (default: this process's). ``death_signal``: what the child gets
    when this process dies (Linux; 0: none). ``parent_pipe``: pass the parent pipe's read end
    (``$SHAPESHIFTER_PARENT_FD``). ``on_start`` runs on the launcher thread right after the fork,
    so a caller interrupted while it waits still has the child recorded. Raises :class:`SpawnError`.
    """
    argv = [str(a) for a in argv]
    label = name or Path(argv[0]).name
    child_env = dict(os.environ if env is None else env)
    child_env.pop(PARENT_FD_ENV, None)
    child_env.pop(PARENT_PID_ENV, None)

    def start() -> Child:
        read_fd = write_fd = -1
        pass_fds: tuple[int, ...] = ()
        if parent_pipe:
            read_fd, write_fd = os.pipe()  # both non-inheritable; the read end goes through pass_fds
            child_env[PARENT_FD_ENV] = str(read_fd)
            child_env[PARENT_PID_ENV] = str(os.getpid())
            pass_fds = (read_fd,)
        try:
            proc = subprocess.Popen(
                argv,
                cwd=cwd,
                env=child_env,
                stdin=stdin,
                stdout=stdout,
                stderr=stderr,
                text=text,
                bufsize=bufsize,
                start_new_session=True,
                pass_fds=pass_fds,
                preexec_fn=_child_setup(os.getpid(), death_signal),  # noqa: PLW1509 (see _child_setup)
            )
        except (OSError, subprocess.SubprocessError) as exc:
            for fd in (read_fd, write_fd):
                if fd >= 0:
                    os.close(fd)
            raise SpawnError(f"{label}: cannot start {argv[0]}: {exc}") from exc
        if read_fd >= 0:
            os.close(read_fd)
        child = Child(label, argv, proc, write_fd if write_fd >= 0 else None)
        _LIVE[child] = None
        if on_start is not None:
            on_start(child)
        return child

    result: Child = _LAUNCHER.call(start)
    return result


def stop_all(children: Iterable[Child] | None = None, grace_s: float = 8.0, kill_wait_s: float = 5.0) -> None:
    """Stop ``children`` (default: every child this process started and has not stopped), newest
    first, on one shared grace period: SIGTERM to every group first, then each :meth:`Child.stop`."""
    todo = list(_LIVE if children is None else children)
    todo.reverse()
    for child in todo:
        if not child.stopped and child.exit_code() is None:
            child.signal_group(signal.SIGTERM)
    deadline = time.monotonic() + grace_s
    for child in todo:
        child.stop(grace_s=max(0.0, deadline - time.monotonic()), kill_wait_s=kill_wait_s)
