"""``shapeshifter gcs`` and ``shapeshifter replay`` as an operator runs them: the console on a pipe
(help, completion targets, status, refusals with reasons), and clear errors for bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from gcs.operator.console import Console, split_args
from gcs.viz.readback import read_recording

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent


def _shapeshifter(*args: str, stdin: str = "", timeout: float = 120) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "shapeshifter.cli", *args],
        input=stdin,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=ROOT,
        check=False,
    )


def test_console_on_a_pipe(tmp_path: Path) -> None:
    script = "\n".join(
        [
            "help",
            "help takeoff",
            "help conditions",
            "status",
            "arm 1",
            "goto 1 1",
            "roll rate 0.5",
            'wait "heard(1)" 0.3',
            "bogus",
            "quit",
        ]
    )
    rrd, tlog = tmp_path / "c.rrd", tmp_path / "c.tlog"
    res = _shapeshifter(
        "gcs", "--connect", "udpin:127.0.0.1:0", "--save", str(rrd), "--tlog", str(tlog), stdin=script + "\n"
    )
    out = res.stdout
    assert res.returncode == 0, res.stderr
    for expected in (
        "Documented commands",
        "takeoff <sysid|all> [alt_m=nan]",  # help takeoff: usage and summary
        "dist(s, n, e[, d])",  # help conditions
        "nothing heard yet",  # status
        "arm -> 1/1: REFUSED_LOCALLY (no Cobot 1 heard (heard: none yet))",
        "goto: missing east_m",
        "roll -> companion: REFUSED_LOCALLY (no companion heard",
        "wait: TIMED OUT: heard(1)",
        "unknown command 'bogus'",
        "0 rejected",
    ):
        assert expected in out, (expected, out)
    assert rrd.stat().st_size > 0
    assert "/world/terrain" in read_recording(rrd).static
    verify = subprocess.run(
        [str(VENV_BIN / "rerun"), "rrd", "verify", str(rrd)],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert verify.returncode == 0, verify.stderr


def test_console_completes_targets_modes_and_parameters() -> None:
    from gcs.fleet.fleet import Fleet
    from gcs.fleet.tracks import CobotTrack
    from gcs.operator.commands import COMMANDS

    class _Session:  # only what completion reads: the fleet and its lock
        def __init__(self) -> None:
            self.fleet = Fleet()
            self.fleet.cobots = {1: CobotTrack(1), 2: CobotTrack(2)}
            import threading

            self._lock = threading.RLock()
            self.on_event: list[object] = []

        def locked(self) -> object:
            return self._lock

    console = Console(_Session())  # type: ignore[arg-type]
    assert console.complete_operator(COMMANDS["arm"], "", "arm ") == ["1", "2", "all"]
    assert console.complete_operator(COMMANDS["mode"], "AUTO.L", "mode 1 AUTO.L") == [
        "AUTO.LAND",
        "AUTO.LOITER",
    ]
    assert console.complete_operator(COMMANDS["roll"], "d", "roll d") == ["distance"]
    assert console.complete_operator(COMMANDS["takeoff"], "", "takeoff 1 ") == ["alt_m="]
    assert "do_return" in dir(console)
    assert "complete_goto" in dir(console)
    assert split_args('1 alt_m=5 "a b"') == (["1", "a b"], {"alt_m": "5"})


def test_bad_invocations_say_why(tmp_path: Path) -> None:
    res = _shapeshifter(
        "gcs", "--connect", "tcp:1.2.3.4:5", "--save", str(tmp_path / "x.rrd"), "--tlog", "none"
    )
    assert res.returncode == 1
    assert "expected udpin:HOST:PORT" in res.stderr
    res = _shapeshifter("gcs", "--mission", str(tmp_path / "none.toml"), "--save", str(tmp_path / "x.rrd"))
    assert res.returncode == 2
    assert "No such file" in res.stderr
    res = _shapeshifter("replay", str(tmp_path / "none.tlog"), "--save", str(tmp_path / "y.rrd"))
    assert res.returncode == 2
    assert "no such file" in res.stderr
    junk = tmp_path / "junk.tlog"
    junk.write_bytes(b"\x00" * 8 + b"garbage that is not mavlink at all")
    res = _shapeshifter("replay", str(junk), "--save", str(tmp_path / "z.rrd"))
    assert res.returncode == 1
    assert "no MAVLink magic at byte 8" in res.stderr
    res = _shapeshifter("gcs", "--set", "cobot.mass_kg=heavy", "--save", str(tmp_path / "x.rrd"))
    assert res.returncode == 2
