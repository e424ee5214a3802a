"""``shapeshifter.stop_signals``: the first stop signal raises once, the rest are recorded.

Real signals sent to this process (``os.kill``); the handlers are restored after each test.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from shapeshifter import stop_signals
from shapeshifter.stop_signals import Stopped, StopSignals, signal_name

ROOT = Path(__file__).resolve().parents[1]


def _deliver() -> None:
    """Give pending Python-level handlers a chance to run (they run between bytecodes)."""
    for _ in range(50):
        time.sleep(0.001)


def _send(*signals: int) -> None:
    """Send ``signals`` to this process, then let their handlers run."""
    for s in signals:
        os.kill(os.getpid(), s)
    _deliver()


def _interrupt_from_a_thread(stops: StopSignals, reason: str) -> None:
    t = threading.Thread(target=stops.interrupt, args=(reason,))
    t.start()
    t.join()
    _deliver()


def test_the_first_signal_raises_and_later_ones_are_recorded() -> None:
    with StopSignals() as stops:
        with pytest.raises(Stopped) as caught:
            _send(signal.SIGTERM)
        assert caught.value.signum == signal.SIGTERM
        assert caught.value.exit_code == 143
        assert "SIGTERM" in caught.value.reason
        assert isinstance(caught.value, KeyboardInterrupt)  # `except Exception` does not swallow it
        os.kill(os.getpid(), signal.SIGINT)  # during the clean-up: recorded, not raised
        _deliver()
        os.kill(os.getpid(), signal.SIGHUP)
        _deliver()
        assert stops.names() == ["SIGTERM", "SIGINT", "SIGHUP"]
        assert stops.exit_code() == 143


def test_shielded_before_any_signal_records_only() -> None:
    with StopSignals() as stops:
        stops.shielded = True
        os.kill(os.getpid(), signal.SIGHUP)
        _deliver()
        assert stops.raised is None
        assert stops.received == [signal.SIGHUP]
        assert stops.exit_code() == 129


def test_signals_at_once_raise_the_first_recorded_one() -> None:
    """Whatever the order of delivery and nesting, the stop raised is the first one recorded."""
    for order in ((signal.SIGTERM, signal.SIGINT), (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)):
        for _ in range(10):
            with StopSignals() as stops:
                with pytest.raises(Stopped) as caught:
                    _send(*order)
                _deliver()
                assert caught.value.signum == stops.received[0]
                assert stops.exit_code() == 128 + caught.value.signum
                assert set(stops.received) <= set(order)


def test_a_signal_that_arrives_inside_the_first_ones_handler(monkeypatch: pytest.MonkeyPatch) -> None:
    """Handlers nest: a SIGTERM while the SIGINT handler runs gets its own handler call inside it.
    Whichever raises, the stop is the first signal's (so the exit code and the reason agree)."""

    class SlowStopped(Stopped):
        sent = False

        def __init__(self, signum: int | None, reason: str = "") -> None:
            if not SlowStopped.sent:  # inside the first handler: the second signal arrives
                SlowStopped.sent = True
                os.kill(os.getpid(), signal.SIGTERM)
                _deliver()
            super().__init__(signum, reason)

    monkeypatch.setattr(stop_signals, "Stopped", SlowStopped)
    with StopSignals() as stops:
        with pytest.raises(Stopped) as caught:
            _send(signal.SIGINT)
        assert stops.received == [signal.SIGINT, signal.SIGTERM]
        assert caught.value.signum == signal.SIGINT
        assert stops.raised is caught.value


def test_interrupt_from_a_thread_raises_with_the_reason_and_no_signal() -> None:
    with StopSignals() as stops:
        with pytest.raises(Stopped) as caught:
            _interrupt_from_a_thread(stops, "sitl exited with code -9")
        assert caught.value.signum is None
        assert caught.value.exit_code is None
        assert caught.value.reason == "sitl exited with code -9"
        assert stops.received == []
        stops.interrupt("again")  # already stopping: nothing
        _deliver()


def test_restore_puts_the_old_handlers_back() -> None:
    before = signal.getsignal(signal.SIGTERM)
    with StopSignals():
        assert signal.getsignal(signal.SIGTERM) is not before
    assert signal.getsignal(signal.SIGTERM) is before


def test_ignore_keeps_the_exit_code_of_a_process_signalled_while_it_exits() -> None:
    code = (
        "import os, signal, sys, atexit\n"
        f"sys.path.insert(0, {str(ROOT)!r})\n"
        "from shapeshifter.stop_signals import StopSignals\n"
        "stops = StopSignals().install()\n"
        "stops.ignore()\n"
        "os.kill(os.getpid(), signal.SIGTERM)\n"
        "sys.exit(7)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], timeout=60, check=False)
    assert done.returncode == 7


def test_signal_names() -> None:
    assert signal_name(signal.SIGHUP) == "SIGHUP"
    assert signal_name(999) == "signal 999"


_ASLEEP = (
    "import signal, sys, threading, time\n"
    f"sys.path.insert(0, {str(ROOT)!r})\n"
    "from shapeshifter.stop_signals import Stopped, StopSignals\n"
    "stops = StopSignals().install()\n"
    "def other():\n"
    "    time.sleep(0.2)\n"
    "    {action}\n"
    "threading.Thread(target=other, daemon=True).start()\n"
    "try:\n"
    "    time.sleep(600)\n"
    "except Stopped as exc:\n"
    "    print('stopped:', exc.reason, flush=True)\n"
    "    sys.exit(3)\n"
    "sys.exit(0)\n"
)


@pytest.mark.parametrize(
    "action",
    [
        # the kernel may hand a process-directed signal to any thread: here, to the other one
        "signal.pthread_kill(threading.get_ident(), signal.SIGTERM)",
        "signal.pthread_kill(threading.get_ident(), signal.SIGHUP); "
        "signal.pthread_kill(threading.get_ident(), signal.SIGINT)",
        "stops.interrupt('watchdog: no progress')",
    ],
    ids=["term-to-a-thread", "hup-int-to-a-thread", "interrupt"],
)
def test_a_main_thread_asleep_is_woken_whichever_thread_took_the_signal(action: str) -> None:
    """Without the wakeup pipe's nudge the main thread sleeps on (here for 600 s, past the cap)."""
    done = subprocess.run(
        [sys.executable, "-c", _ASLEEP.replace("{action}", action)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 3, done.stderr
    reason = "watchdog: no progress" if "interrupt" in action else "stopped by SIG"
    assert done.stdout.startswith(f"stopped: {reason}"), done.stdout


def test_restore_gives_back_the_wakeup_fd_and_the_nudge_handler() -> None:
    before_urg = signal.getsignal(stop_signals.NUDGE)
    with StopSignals():
        assert signal.getsignal(stop_signals.NUDGE) is not before_urg
    assert signal.getsignal(stop_signals.NUDGE) is before_urg
    assert signal.set_wakeup_fd(-1) == -1  # none left behind
