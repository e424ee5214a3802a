"""What the demo shows while it runs, and its watchdog.

:class:`Progress` keeps one tqdm bar on vehicle time (the SITL runs faster than real time, so the
bar's rate is the real-time factor) with the current phase as its postfix, and prints one line per
phase above the bar (``line``). Its thread also watches the run: when a child process exits or the
wall-time limit passes it records why (``abort_reason``) and calls ``on_abort(reason)`` (the demo's
:meth:`shapeshifter.stop_signals.StopSignals.interrupt`: a ``Stopped`` raised in the main thread;
default ``_thread.interrupt_main``), so a mission never waits out its step timeouts against a dead
SITL.
"""

from __future__ import annotations

import _thread
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

from tqdm import tqdm

from gcs.session.session import GcsSession


class Progress:
    def __init__(
        self,
        session: GcsSession,
        total_vehicle_s: float,
        enabled: bool = True,
        check: Callable[[], str | None] | None = None,
        wall_limit_s: float | None = None,
        period_s: float = 0.25,
        on_abort: Callable[[str], None] | None = None,
    ) -> None:
        self.session = session
        self.check = check
        self.on_abort = on_abort or (lambda _reason: _thread.interrupt_main())
        self.wall_limit_s = wall_limit_s
        self.period_s = period_s
        self.phase = "starting"
        self.finished = False  # set by the caller when the mission ran to its end
        self.abort_reason = ""
        self._t0 = time.monotonic()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._bar: Any = None
        self._history: deque[tuple[float, float]] = deque(maxlen=40)  # (wall, vehicle) ~10 s
        if enabled:
            self._bar = tqdm(
                total=round(total_vehicle_s),
                unit="s",
                desc="vehicle time",
                file=sys.stderr,
                dynamic_ncols=True,
                mininterval=0.5,
                bar_format="{desc}: {n:.0f}/{total_fmt} s |{bar}| {elapsed} wall{postfix}",
            )

    def start(self) -> Progress:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="demo-progress", daemon=True)
            self._thread.start()
        return self

    def line(self, text: str) -> None:
        """A line above the bar (stdout)."""
        if self._bar is not None:
            self._bar.write(text, file=sys.stdout)
        else:
            print(text, flush=True)

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            reason = self.check() if self.check is not None else None
            elapsed = time.monotonic() - self._t0
            if reason is None and self.wall_limit_s is not None and elapsed > self.wall_limit_s:
                reason = f"wall-time limit of {self.wall_limit_s:.0f} s reached"
            if reason is not None:
                self.abort_reason = reason
                self.on_abort(reason)
                return
            self._update(elapsed)

    def _update(self, elapsed_s: float) -> None:
        if self._bar is None:
            return
        with self.session.locked():
            t = self.session.fleet.t_vehicle_s
        self._history.append((elapsed_s, t))
        w0, t0 = self._history[0]
        rtf = (t - t0) / (elapsed_s - w0) if elapsed_s > w0 else 0.0
        self._bar.n = min(t, float(self._bar.total)) if self._bar.total else t
        self._bar.set_postfix_str(f"{self.phase}, x{rtf:.1f} real time", refresh=False)
        self._bar.refresh()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        self._thread = None
        if self._bar is not None:
            self._update(time.monotonic() - self._t0)
            if self.finished:
                self._bar.total = max(1, round(self._bar.n))  # the estimate was only an estimate
                self._bar.refresh()
            self._bar.close()
            self._bar = None
