"""The child's half of the launcher's parent pipe (:mod:`shapeshifter.children`): exit when the
parent is gone.

The launcher gives each child the read end of a pipe (its descriptor number in
``$SHAPESHIFTER_PARENT_FD``, or ``--parent-fd N`` on the command line) and keeps the write end.
Nothing is ever written; a read returns end-of-file once every copy of the write end is closed:
when the parent exits for any reason (a SIGKILL included), or when it has stopped the child.

:func:`watch_parent` starts a daemon thread that blocks on that read. On end-of-file it writes one
line to stderr, sends SIGTERM to its own process (so the program's own handler does its usual clean
stop: final counters, stats file, sockets closed), and if the process still runs ``grace_s``
(1.5 s) later, ends it with ``os._exit(EXIT_PARENT_GONE)``: gone within 2 s of its parent.

This is the portable guard (Linux, macOS); on Linux the launcher also sets ``PR_SET_PDEATHSIG``.
The module uses the standard library only: the companion, which flies on hardware and installs
with pymavlink and numpy alone, imports it, and so does the SITL.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import stat
import sys
import threading
import time
from collections.abc import Callable, MutableMapping

ENV = "SHAPESHIFTER_PARENT_FD"
PID_ENV = "SHAPESHIFTER_PARENT_PID"  # the launcher's pid, to tell an inherited variable apart
EXIT_PARENT_GONE = 128 + signal.SIGTERM  # as if the SIGTERM it sent itself had ended it
GRACE_S = 1.5


def fd_from_env(environ: MutableMapping[str, str] | None = None) -> int | None:
    """The parent pipe's descriptor from ``$SHAPESHIFTER_PARENT_FD``. Both variables are removed
    from the environment, so that a grandchild does not take some other descriptor of that number
    for it; and one that inherited them anyway is told apart by ``$SHAPESHIFTER_PARENT_PID``: if
    that process is alive but not our parent, the pipe is not ours (None)."""
    env = os.environ if environ is None else environ
    text = env.pop(ENV, None)
    pid_text = env.pop(PID_ENV, None)
    if text is None or not text.strip():
        return None
    try:
        fd = int(text)
        pid = int(pid_text) if pid_text else None
    except ValueError:
        _say(f"ignoring {ENV}={text!r} {PID_ENV}={pid_text!r}: not numbers")
        return None
    if pid is not None and os.getppid() != pid and _alive(pid):
        return None  # inherited from an ancestor, not handed to us by our parent
    return fd


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _say(text: str) -> None:
    with contextlib.suppress(OSError, ValueError):  # stderr may be a pipe to the dead parent
        sys.stderr.write(f"{text}\n")
        sys.stderr.flush()


def _terminate_self() -> None:
    os.kill(os.getpid(), signal.SIGTERM)


def _watch(fd: int, program: str, grace_s: float, on_gone: Callable[[], None]) -> None:
    while True:
        try:
            data = os.read(fd, 64)
        except OSError as exc:  # not a sign of the parent's death: stop watching, say so
            _say(f"{program}: reading the parent pipe (fd {fd}): {exc}; no longer watching it")
            return
        if not data:
            break  # end-of-file: no writer left (bytes written by mistake are ignored)
    with contextlib.suppress(OSError):
        os.close(fd)
    _say(f"{program}: parent process gone (its pipe closed); stopping")
    on_gone()
    time.sleep(grace_s)
    _say(f"{program}: still running {grace_s:.1f} s after its parent died; exiting now")
    os._exit(EXIT_PARENT_GONE)


def watch_parent(
    fd: int | None = None,
    *,
    program: str = "shapeshifter",
    grace_s: float = GRACE_S,
    on_gone: Callable[[], None] | None = None,
) -> threading.Thread | None:
    """Watch the parent pipe ``fd`` (default: from ``$SHAPESHIFTER_PARENT_FD``); None when there is
    none (started by hand, by systemd) or ``fd`` is not a pipe. Call it once at boot, after the
    program's SIGTERM handler is installed: ``on_gone`` defaults to SIGTERM to this process."""
    if fd is None:
        fd = fd_from_env()
    if fd is None:
        return None
    try:
        if (
            not stat.S_ISFIFO(os.fstat(fd).st_mode)
            or fcntl.fcntl(fd, fcntl.F_GETFL) & os.O_ACCMODE != os.O_RDONLY
        ):
            _say(f"{program}: parent fd {fd} is not the read end of a pipe; not watching it")
            return None
        os.set_inheritable(fd, False)  # our own children must not hold it open
    except OSError as exc:
        _say(f"{program}: parent fd {fd}: {exc}; not watching it")
        return None
    thread = threading.Thread(
        target=_watch,
        args=(fd, program, grace_s, on_gone or _terminate_self),
        name="parent-watch",
        daemon=True,
    )
    thread.start()
    return thread
