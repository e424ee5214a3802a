"""Inputs the fuzzer (bench/fuzz.py) found crashing the GCS, each now refused or counted.

* Mission files: not UTF-8, ``mission`` not a table, durations that are text, arrays, NaN or
  infinite, ``optional`` not a boolean, a command that is not a name, an integer argument that is
  infinite: MissionError naming the step (they raised UnicodeDecodeError, AttributeError,
  ValueError, TypeError and OverflowError out of ``load_mission``).
* A ``.tlog`` record whose timestamp is not a wall time (a flipped high byte): the record is
  skipped and counted, the rest replays (rerun raised OverflowError and replay stopped).
* A frame with a vehicle time past any clock (SHAPESHIFTER_ENERGY_STATUS time_usec = 2^64 - 1, CRC
  valid): the fleet does not take it, so the recorder's timeline keeps working (the fleet's
  vehicle time became 1.8e13 s and every later tick of the live GCS raised OverflowError).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from companion.airframe.loader import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.operator.mission_file import MissionError, load_mission, parse_mission
from gcs.recording.replay import replay_tlog
from mavlink_dialect import forge
from mavlink_dialect.loader import new_codec

CFG = load_airframe("titan")
STEP = '[[step]]\ncommand = "arm"\nargs = [1]\n'


def test_a_mission_file_that_is_not_utf8_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "m.toml"
    p.write_bytes(b'[[step]]\ncommand = "arm"\nargs = [1]\nname = "\xfe\xff"\n')
    with pytest.raises(MissionError, match="not UTF-8 text"):
        load_mission(p)


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ('mission = "x"\n' + STEP, "must be a table"),
        ('[mission]\ntimeout_s = "soon"\n' + STEP, r"timeout_s must be > 0 \(a number of seconds\)"),
        (STEP + "timeout_s = [1]\n", r"timeout_s must be > 0 \(a number of seconds\)"),
        (STEP + "timeout_s = nan\n", r"timeout_s must be > 0 \(a number of seconds\)"),
        (STEP + "timeout_s = inf\n", r"timeout_s must be > 0 \(a number of seconds\)"),
        (STEP + 'retry_s = "alt(1) >"\n', r"retry_s must be >= 0 \(a number of seconds\)"),
        (STEP + "retry_s = -1\n", r"retry_s must be >= 0 \(a number of seconds\)"),
        (STEP + 'optional = "yes"\n', "optional must be true or false"),
        ('[[step]]\ncommand = ["arm"]\n', "command must be a name"),
        ('[[step]]\ncommand = "arm"\nargs = [inf]\n', "target must be a sysid"),
        ('[[step]]\ncommand = "arm"\nargs = [[1]]\n', "target must be a sysid"),
    ],
)
def test_bad_mission_values_are_refused_with_the_step(text: str, says: str) -> None:
    with pytest.raises(MissionError, match=says):
        parse_mission(text)


def _record(t_us: int, frame: bytes) -> bytes:
    return t_us.to_bytes(8, "big") + frame


def _heartbeat(seq: int) -> bytes:
    hb = new_codec(1, 1).heartbeat_encode(2, 12, 0, 0, 0)
    return forge.message_frame(hb, seq, 1, 1)


def test_tlog_records_with_a_timestamp_that_is_not_a_time_are_skipped(tmp_path: Path) -> None:
    t0 = 1_700_000_000_000_000
    data = b"".join(
        _record(t, _heartbeat(i)) for i, t in enumerate([t0, 2**64 - 1, t0 + 1000, 0, t0 + 2000, 10**16])
    )
    path = tmp_path / "bad_time.tlog"
    path.write_bytes(data)
    stats = replay_tlog(path, new_recorder(CFG, GcsOptions()))
    assert (stats.records, stats.messages, stats.bad_time) == (3, 3, 3)
    assert stats.last_wall_s - stats.first_wall_s == pytest.approx(0.002, abs=1e-5)


def test_a_vehicle_time_past_any_clock_is_not_taken() -> None:
    recorder = new_recorder(CFG, GcsOptions())
    mav = new_codec(1, 1)
    wall = 1_700_000_000.0
    good = mav.highres_imu_encode(5_000_000, 0, 0, -1.35, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    bad = mav.shapeshifter_energy_status_encode(2**64 - 1, 10.0, 1.0, 100.0, 5.0, 1.0)
    hb = mav.heartbeat_encode(2, 12, 0, 0, 0)
    for i, m in enumerate((hb, good, bad)):
        dec = new_codec(0, 0).decode(bytearray(forge.message_frame(m, i, 1, 1)))
        recorder.handle(dec, wall + i)
        recorder.tick(wall + i)
    assert recorder.fleet.t_vehicle_s == pytest.approx(5.0)
    assert recorder.fleet.bad_vehicle_times == 1
    assert math.isfinite(recorder.fleet.cobot(1).t_vehicle_s)
