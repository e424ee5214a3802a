"""The demo's child processes: started by the one launcher, logged, waited for, stopped together.

``ChildProcesses.start(name, argv, ready)`` starts ``argv`` with :func:`shapeshifter.children.spawn`
(its own session and process group, so a terminal's Ctrl-C reaches only the demo, which then stops
the children in order; gone within 2 s if the demo itself dies), merges its stdout and stderr into
``<log_dir>/<name>.log`` through a reader thread, and waits until a line satisfies ``ready`` (or
the process exits, or the timeout passes: :class:`ChildError` with the log's tail). A child is in
``children`` from the moment it is forked, also when ``start`` is interrupted while it waits.
``stop_all()`` -- call it in a ``finally`` -- stops every group on one grace period (SIGTERM, last
started first; SIGKILL for what is left, grandchildren included); it is idempotent and never raises
for a process that is already gone.
"""

from __future__ import annotations

import os
import subprocess
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from shapeshifter import children as launcher


class ChildError(RuntimeError):
    """A child did not start or died early; the message carries the tail of its output."""


@dataclass(slots=True)
class Child:
    name: str
    process: launcher.Child
    log_path: Path | None
    lines: deque[str] = field(default_factory=lambda: deque(maxlen=400))
    ready_line: str = ""
    exit_code: int | None = None  # set by stop_all

    @property
    def argv(self) -> list[str]:
        return self.process.argv

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def killed(self) -> bool:
        """It needed SIGKILL after the grace period."""
        return self.process.killed

    def tail(self, n: int = 15) -> str:
        return "".join(list(self.lines)[-n:])

    def running(self) -> bool:
        return self.process.running()

    def returncode(self) -> int | None:
        """Its exit code once it exited (negative: the signal), read without reaping it."""
        return self.process.exit_code()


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
        return self.wait_ready(self.spawn(name, argv, env), ready, timeout_s)

    def spawn(self, name: str, argv: Sequence[str], env: dict[str, str] | None = None) -> Child:
        """Start ``argv`` in a new process group (its output logged and kept); do not wait."""
        log: IO[str] | None = None
        log_path = None
        if self.log_dir is not None:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            log_path = self.log_dir / f"{name}.log"
            log = log_path.open("w", encoding="utf-8")
        started: list[Child] = []

        def on_start(process: launcher.Child) -> None:  # on the launcher thread, right after fork
            child = Child(name, process, log_path)
            self.children.append(child)
            started.append(child)
            assert process.proc.stdout is not None
            threading.Thread(
                target=_pump,
                args=(child, process.proc.stdout, log, self._cond),
                name=f"{name}-out",
                daemon=True,
            ).start()

        try:
            launcher.spawn(
                argv,
                name=name,
                cwd=self.cwd,
                env={**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})},
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
                bufsize=1,
                on_start=on_start,
            )
        except launcher.SpawnError as exc:
            if log is not None:
                log.close()
            raise ChildError(str(exc)) from exc
        return started[0]

    def wait_ready(self, child: Child, ready: Callable[[str], bool], timeout_s: float = 60.0) -> Child:
        """Wait for a line of ``child`` with ``ready(line)``; ChildError if it exits or times out."""
        name = child.name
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
                code = child.returncode()
                if code is not None:
                    self._cond.wait(0.2)  # let the reader drain the last lines
                    raise ChildError(f"{name} exited with code {code} before it was ready:\n{child.tail()}")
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
        launcher.stop_all([c.process for c in self.children], grace_s=grace_s)
        for child in self.children:
            child.exit_code = child.process.proc.returncode

    def __enter__(self) -> ChildProcesses:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
