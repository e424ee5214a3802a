"""The demo's child processes: each in its own process group, all stopped together.

``ChildProcesses.start(name, argv, ready)`` runs ``argv`` with ``start_new_session=True`` (its own
session and process group, so a terminal's Ctrl-C reaches only the demo, which then stops the
children in order), merges its stdout and stderr into ``<log_dir>/<name>.log`` through a reader
thread, and waits until a line satisfies ``ready`` (or the process exits, or the timeout passes:
:class:`ChildError` with the log's tail). ``stop_all()`` -- call it in a ``finally`` -- sends
SIGTERM to every group (last started first), waits, then SIGKILLs what is left of each group,
including grandchildren; it is idempotent and never raises for a process that is already gone.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO


class ChildError(RuntimeError):
    """A child did not start or died early; the message carries the tail of its output."""


@dataclass(slots=True)
class Child:
    name: str
    argv: list[str]
    proc: subprocess.Popen[str]
    log_path: Path | None
    lines: deque[str] = field(default_factory=lambda: deque(maxlen=400))
    ready_line: str = ""
    exit_code: int | None = None
    killed: bool = False  # needed SIGKILL after the grace period

    @property
    def pid(self) -> int:
        return self.proc.pid

    def tail(self, n: int = 15) -> str:
        return "".join(list(self.lines)[-n:])

    def running(self) -> bool:
        return self.proc.poll() is None


def _pump(child: Child, stream: IO[str], log: IO[str] | None, cond: threading.Condition) -> None:
    try:
        for line in stream:
            with cond:
                child.lines.append(line)
                cond.notify_all()
            if log is not None:
                log.write(line)
                log.flush()
    except (OSError, ValueError):  # the pipe closed under us at shutdown
        pass
    finally:
        with cond:
            cond.notify_all()
        if log is not None:
            log.close()


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class ChildProcesses:
    """The set of children of one demo run (use as a context manager or call ``stop_all``)."""

    def __init__(self, log_dir: Path | None = None, cwd: Path | None = None) -> None:
        self.log_dir = log_dir
        self.cwd = cwd
        self.children: list[Child] = []
        self._cond = threading.Condition()

    def start(
        self,
        name: str,
        argv: Sequence[str],
        ready: Callable[[str], bool],
        timeout_s: float = 60.0,
        env: dict[str, str] | None = None,
    ) -> Child:
        """Start ``argv`` in a new process group and wait for a line with ``ready(line)``."""
        log: IO[str] | None = None
        log_path = None
        if self.log_dir is not None:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            log_path = self.log_dir / f"{name}.log"
            log = log_path.open("w", encoding="utf-8")
        try:
            proc = subprocess.Popen(
                list(argv),
                cwd=self.cwd,
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
                bufsize=1,
                start_new_session=True,
                env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
            )
        except OSError as exc:
            if log is not None:
                log.close()
            raise ChildError(f"{name}: cannot start {argv[0]}: {exc}") from exc
        child = Child(name, list(argv), proc, log_path)
        self.children.append(child)
        assert proc.stdout is not None
        threading.Thread(
            target=_pump, args=(child, proc.stdout, log, self._cond), name=f"{name}-out", daemon=True
        ).start()
        deadline = time.monotonic() + timeout_s
        seen = 0
        with self._cond:
            while True:
                lines = list(child.lines)
                for line in lines[seen:]:
                    if ready(line):
                        child.ready_line = line
                        return child
                seen = len(lines)
                if proc.poll() is not None:
                    self._cond.wait(0.2)  # let the reader drain the last lines
                    raise ChildError(
                        f"{name} exited with code {proc.returncode} before it was ready:\n{child.tail()}"
                    )
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise ChildError(f"{name} not ready after {timeout_s:.0f} s:\n{child.tail()}")
                self._cond.wait(min(remaining, 0.2))

    def check_alive(self) -> Child | None:
        """The first child that has exited (None while all run)."""
        for child in self.children:
            if not child.running():
                return child
        return None

    def stop_all(self, grace_s: float = 8.0) -> None:
        """SIGTERM each group (newest first), wait up to ``grace_s``, SIGKILL the rest; reap all."""
        for child in reversed(self.children):
            if child.exit_code is not None:
                continue
            if child.running():
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(child.pid, signal.SIGTERM)
        deadline = time.monotonic() + grace_s
        for child in reversed(self.children):
            if child.exit_code is not None:
                continue
            try:
                child.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                child.killed = True
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(child.pid, signal.SIGKILL)
                child.proc.wait(timeout=5.0)
            # Whatever the leader left behind in its group goes too.
            if _group_alive(child.pid):
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(child.pid, signal.SIGKILL)
            child.exit_code = child.proc.returncode

    def __enter__(self) -> ChildProcesses:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
