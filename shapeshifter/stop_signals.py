"""Stop signals for a program that owns children and files: the first signal raises, once; every
later one is recorded, never raised, so the clean-up runs to its end.

``with StopSignals() as stops:`` installs handlers for SIGINT, SIGTERM and SIGHUP in the main
thread. The first of them raises :class:`Stopped` there (a ``KeyboardInterrupt``, so code that
handles Ctrl-C handles it, and ``except Exception`` does not swallow it). Every later signal, and
every signal once ``shielded`` is set (the first statement of the clean-up), is only appended
to ``received``: a second (or third) signal 0-0.3 s after the first can no longer raise
inside a ``finally``, a thread join or a child's stop, which is how a program loses its report and
orphans its children. :meth:`StopSignals.interrupt` lets another thread (a watchdog) stop the main
thread the same way, with a reason instead of a signal.

Once everything is stopped and written, :meth:`StopSignals.ignore` ignores the stop signals for
the last milliseconds: while the interpreter shuts down, Python puts the default action back for its
own handlers, and a signal then would end the process with -15 instead of its exit code.

A process-directed signal goes to any thread that does not block it (rerun's and the session's
threads too), and then the main thread, asleep in ``time.sleep`` or ``input``, is not woken: its
handler would run only when the sleep ends. So the handlers write each signal's number to a wakeup
pipe (``signal.set_wakeup_fd``) whose reader thread sends the main thread a ``SIGURG`` (its handler
does nothing; its default action is to ignore it): the main thread's system call ends with EINTR,
and Python runs the pending stop handler there at once.

Exit codes follow the shell's convention, 128 + the first signal: 130 for SIGINT, 143 for SIGTERM,
129 for SIGHUP (:meth:`StopSignals.exit_code`).
"""

from __future__ import annotations

import _thread
import contextlib
import os
import signal
import threading
from collections.abc import Sequence
from types import FrameType, TracebackType
from typing import Any

STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
NUDGE = signal.SIGURG  # wakes the main thread; ignored by default, so a late one is harmless


def _no_op(_signum: int, _frame: FrameType | None) -> None:
    """The nudge's handler: its only effect is the EINTR of the main thread's system call."""


def signal_name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return f"signal {signum}"


class Stopped(KeyboardInterrupt):
    """The main thread was asked to stop: by ``signum`` (None: by :meth:`StopSignals.interrupt`,
    whose ``reason`` says why)."""

    def __init__(self, signum: int | None, reason: str = "") -> None:
        self.signum = signum
        self.reason = reason or (f"stopped by {signal_name(signum)}" if signum is not None else "stopped")
        super().__init__(self.reason)

    @property
    def exit_code(self) -> int | None:
        """128 + the signal (None when a watchdog, not a signal, stopped it)."""
        return 128 + self.signum if self.signum is not None else None


class StopSignals:
    """Handlers for the stop signals; use as a context manager in the main thread."""

    def __init__(self, signals: Sequence[int] = STOP_SIGNALS) -> None:
        self.signals = tuple(signals)
        self.received: list[int] = []  # every stop signal, in order of arrival
        self.raised: Stopped | None = None
        self.shielded = False  # a plain attribute: `stops.shielded = True` takes effect at once
        self._pending_reason: str | None = None
        self._watchdog_reason = ""
        self._old: dict[int, Any] = {}
        self._wakeup_w: int | None = None
        self._old_wakeup_fd = -1

    # -- life cycle ------------------------------------------------------------------------------

    def install(self) -> StopSignals:
        if threading.current_thread() is not threading.main_thread():
            raise RuntimeError("StopSignals must be installed from the main thread")
        for s in self.signals:
            self._old[s] = signal.signal(s, self._handle)
        self._old[NUDGE] = signal.signal(NUDGE, _no_op)
        self._start_nudger()
        return self

    def _start_nudger(self) -> None:
        """The wakeup pipe and its reader thread (see the module's docstring)."""
        r, w = os.pipe()
        os.set_blocking(w, False)  # the C handler must never block on a full pipe
        self._old_wakeup_fd = signal.set_wakeup_fd(w, warn_on_full_buffer=False)
        self._wakeup_w = w
        main = threading.main_thread().ident
        assert main is not None
        wanted = frozenset(int(s) for s in self.signals)

        def nudge_main() -> None:
            with contextlib.closing(os.fdopen(r, "rb", buffering=0)) as pipe:
                while data := pipe.read(512):  # b"" once restore() closed the write end
                    if wanted.intersection(data):
                        with contextlib.suppress(OSError):
                            signal.pthread_kill(main, NUDGE)

        threading.Thread(target=nudge_main, name="stop-signals-nudge", daemon=True).start()

    def _stop_nudger(self) -> None:
        w, self._wakeup_w = self._wakeup_w, None
        if w is None:
            return
        with contextlib.suppress(ValueError):  # not the main thread: leave the fd to the exit
            if signal.set_wakeup_fd(self._old_wakeup_fd) == w:
                os.close(w)

    def ignore(self) -> None:
        """Ignore the stop signals from now on: call it last, once everything is stopped and written.
        Python puts the default action back for its own handlers while the interpreter shuts down,
        and a SIGTERM in that window would end the process with -15 instead of its exit code."""
        for s in self.signals:
            signal.signal(s, signal.SIG_IGN)

    def restore(self) -> None:
        """Put the previous handlers back (after the clean-up; a signal from here on acts as before)."""
        self._stop_nudger()
        old, self._old = self._old, {}
        for s, handler in old.items():
            signal.signal(s, handler)

    def __enter__(self) -> StopSignals:
        return self.install()

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.restore()

    # -- what the program asks -------------------------------------------------------------------

    def shield(self) -> None:
        """From now on signals are recorded and never raised (the clean-up has begun). As the first
        statement of a ``finally``, write ``stops.shielded = True`` instead: a method call is a point
        where a pending signal's handler can still run (and raise) before the flag is set."""
        self.shielded = True

    @property
    def first(self) -> int | None:
        """The first stop signal received, if any."""
        return self.received[0] if self.received else None

    def exit_code(self) -> int | None:
        """128 + the first signal received (None: no signal)."""
        first = self.first
        return 128 + first if first is not None else None

    def names(self) -> list[str]:
        return [signal_name(s) for s in self.received]

    def interrupt(self, reason: str) -> None:
        """From any thread: raise ``Stopped(None, reason)`` in the main thread (unless it is already
        stopping or shielded). SIGINT must be one of ``signals``: it is the way in."""
        if self.shielded or self.raised is not None:
            return
        self._pending_reason = reason
        _thread.interrupt_main(signal.SIGINT)
        if self._wakeup_w is not None:  # a main thread asleep in a system call sees it now
            with contextlib.suppress(OSError):
                signal.pthread_kill(threading.main_thread().ident or 0, NUDGE)

    # -- the handler -----------------------------------------------------------------------------

    def _handle(self, signum: int, _frame: FrameType | None) -> None:
        # Handlers can nest (a second signal's handler runs at any call inside this one), so what
        # is raised is decided by the first signal recorded, never by the one being handled: a
        # nested handler that raises first raises the same stop, and aborts this one.
        reason, self._pending_reason = self._pending_reason, None
        if reason is not None and signum == signal.SIGINT:
            self._watchdog_reason = self._watchdog_reason or reason  # interrupt(): not a signal
        else:
            self.received.append(signum)
        if self.shielded or self.raised is not None:
            return
        stop = Stopped(self.received[0]) if self.received else Stopped(None, self._watchdog_reason)
        self.raised = stop
        raise stop
