"""How a demo run ends: its state so far, the exit code and reason, and the shielded clean-up.

:func:`gcs.demo.run.run` flies the mission inside one ``try`` whose ``except BaseException`` only
stores what stopped it, and whose ``finally`` first sets ``StopSignals.shielded``; from there every
signal is recorded, never raised. :func:`outcome_of` turns what stopped the run into the exit code
and the reason (docs/demo.md): 0 all phases passed, 1 a phase failed or the watchdog stopped it (a
child exited, the wall limit), 2 a start-up failure, 128 + the signal for SIGINT (130), SIGTERM
(143), SIGHUP (129). :func:`clean_up` stops the progress bar, closes the interrupted phase, stops
the meter, the children (:class:`~gcs.demo.processes.ChildProcesses`) and the GCS session, and any
child forked while a start was interrupted; each step is guarded, so one that raises (logged in
``logs/demo_error.txt``) does not keep the next from running.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from gcs.link.udp import LinkError
from gcs.session.session import GcsSession
from shapeshifter import children as launcher
from shapeshifter.stop_signals import Stopped, StopSignals, signal_name

from .meter import PhaseMeter
from .mission import phase_info
from .processes import ChildError, ChildProcesses
from .progress import Progress
from .report import PhaseRecord


@dataclass
class RunState:
    """What one run has built so far; the clean-up and the report read it."""

    out: Path
    children: ChildProcesses
    stops: StopSignals
    session: GcsSession | None = None
    meter: PhaseMeter | None = None
    progress: Progress | None = None
    records: list[PhaseRecord] = field(default_factory=list)
    current: tuple[str, float] | None = None  # (phase key, wall time it began) while a phase runs
    failed: bool = False  # a phase failed
    cleanup_errors: list[str] = field(default_factory=list)

    def say(self, text: str, *, err: bool = False) -> None:
        """A line on stdout (stderr): never raises (after SIGHUP the terminal may be gone)."""
        with contextlib.suppress(OSError, ValueError):
            print(text, file=sys.stderr if err else sys.stdout, flush=True)

    def guarded(self, what: str, fn: Callable[[], object]) -> None:
        """One clean-up step: an error in it is logged and the next step still runs."""
        try:
            fn()
        except Exception as exc:
            self.cleanup_errors.append(f"{what}: {type(exc).__name__}: {exc}")
            write_error(self.out, f"during the clean-up, {what}:\n{traceback.format_exc()}")


def write_error(out: Path, text: str) -> None:
    with contextlib.suppress(OSError):
        (out / "logs").mkdir(parents=True, exist_ok=True)
        with (out / "logs" / "demo_error.txt").open("a", encoding="utf-8") as f:
            f.write(text + "\n")


def outcome_of(st: RunState, outcome: BaseException | None) -> tuple[int, str]:
    """The exit code and the reason the run stopped early ("" when it ran to its end)."""
    if outcome is None:
        return (1 if st.failed else 0), ""
    if isinstance(outcome, Stopped) and outcome.signum is None:  # the watchdog: a child died, wall limit
        return 1, outcome.reason
    if isinstance(outcome, KeyboardInterrupt):
        signum = outcome.signum if isinstance(outcome, Stopped) else signal.SIGINT
        name = signal_name(signum) if signum is not None else "SIGINT"
        reason = "interrupted by SIGINT (Ctrl-C)" if name == "SIGINT" else f"stopped by {name}"
        return 128 + (signum or signal.SIGINT), reason
    if isinstance(outcome, ChildError | LinkError | OSError):
        return 2, str(outcome)
    # A bug: still stop everything and write what was measured.
    write_error(st.out, "".join(traceback.format_exception(outcome)))
    return 1, f"{type(outcome).__name__}: {outcome} (traceback in logs/demo_error.txt)"


def clean_up(st: RunState, reason: str) -> None:
    """Stop everything the run started; shielded: signals are only recorded from here on."""
    if st.progress is not None:
        st.guarded("stopping the progress bar", st.progress.stop)
    meter = st.meter
    if meter is not None and st.current is not None:
        info = phase_info(st.current[0])

        def finish_phase() -> None:
            with contextlib.suppress(RuntimeError):  # interrupted inside finish: already closed
                st.records.append(meter.finish(info.title, info.kind, False, reason or "interrupted"))

        st.guarded("closing the interrupted phase", finish_phase)
    if meter is not None:
        st.guarded("stopping the meter", meter.stop)
    st.guarded("stopping the children", st.children.stop_all)
    if st.session is not None:
        st.guarded("closing the GCS session", st.session.close)
    st.guarded("stopping any other child", launcher.stop_all)  # one forked as a start was interrupted
