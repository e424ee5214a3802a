"""The .tlog: MAVProxy's format (8-byte big-endian us timestamp + raw frame), read back by our
reader and pymavlink, robust to a cut last record, and flushed so that a GCS killed with SIGKILL
loses at most the last 100 ms."""

from __future__ import annotations

import os
import re
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gcs.recording.tlog import TlogError, TlogWriter, read_tlog, wall_time_us
from gcs.synthetic import TrafficSource
from mavlink_dialect.loader import mavlink_connection, new_codec

ROOT = Path(__file__).resolve().parents[2]


def _frames(n: int) -> list[bytes]:
    c = new_codec(1, 1)
    return [bytes(c.attitude_encode(i, 0.1 * i, 0, 0, 0, 0, 0).pack(c)) for i in range(n)]


def test_round_trip_in_mavproxy_format(tmp_path: Path) -> None:
    path = tmp_path / "a.tlog"
    frames = _frames(50)
    t0 = wall_time_us()
    with TlogWriter(path) as w:
        for i, f in enumerate(frames):
            w.write(t0 + 1000 * i, f)
    raw = path.read_bytes()
    assert struct.unpack(">Q", raw[:8])[0] == t0  # big-endian microseconds, then the frame
    assert raw[8 : 8 + len(frames[0])] == frames[0]
    records = list(read_tlog(path))
    assert [r.frame for r in records] == frames
    assert [r.t_us for r in records] == [t0 + 1000 * i for i in range(50)]
    conn = mavlink_connection(str(path))
    msgs = []
    while (m := conn.recv_match(type="ATTITUDE")) is not None:
        msgs.append(m)
    assert len(msgs) == 50
    assert msgs[10].roll == pytest.approx(1.0)
    assert msgs[10]._timestamp == pytest.approx((t0 + 10_000) * 1e-6)


def test_cut_last_record_is_dropped_and_garbage_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "cut.tlog"
    frames = _frames(5)
    with TlogWriter(path) as w:
        for f in frames:
            w.write(wall_time_us(), f)
    data = path.read_bytes()
    path.write_bytes(data[:-7])  # a crash mid-record
    assert len(list(read_tlog(path))) == 4
    bad = tmp_path / "bad.tlog"
    bad.write_bytes(data[: 8 + len(frames[0])] + b"\x00" * 8 + b"\x42" * 20)
    with pytest.raises(TlogError, match="no MAVLink magic at byte"):
        list(read_tlog(bad))


def test_writer_flushes_within_the_interval(tmp_path: Path) -> None:
    clock = [0.0]
    path = tmp_path / "f.tlog"
    w = TlogWriter(path, flush_interval_s=0.05, clock=lambda: clock[0])
    w.write(1, _frames(1)[0])
    assert path.stat().st_size == 0  # buffered
    clock[0] = 0.049
    w.tick()
    assert path.stat().st_size == 0
    clock[0] = 0.05
    w.tick()
    assert path.stat().st_size == w.bytes_written  # on disk for a reader (and after a crash)
    w.close()


def test_sigkill_loses_at_most_the_last_100_ms(tmp_path: Path) -> None:
    tlog = tmp_path / "crash.tlog"
    gcs = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "shapeshifter.cli",
            "gcs",
            "--connect",
            "udpin:127.0.0.1:0",
            "--save",
            str(tmp_path / "crash.rrd"),
            "--tlog",
            str(tlog),
            "--duration",
            "60",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=ROOT,
    )
    try:
        port = None
        while port is None:
            line = gcs.stdout.readline() if gcs.stdout else ""
            assert line, gcs.stderr.read() if gcs.stderr else "gcs exited"
            m = re.search(r"local [\d.]+:(\d+)", line)
            port = int(m.group(1)) if m else None
        source = TrafficSource(port)
        sent: list[tuple[float, float]] = []  # (wall time after sending, vehicle time of that state)
        t_end = time.monotonic() + 1.5
        while time.monotonic() < t_end:
            source.run(5)
            sent.append((time.monotonic(), source.t_vehicle_s))
        kill_at = time.monotonic()
        os.killpg(gcs.pid, signal.SIGKILL)
        gcs.wait(10)
        source.close()
    finally:
        if gcs.poll() is None:
            os.killpg(gcs.pid, signal.SIGKILL)
    assert gcs.returncode == -signal.SIGKILL
    newest = max(_vehicle_time(r.frame) for r in read_tlog(tlog))
    must_have = max(vt for wall, vt in sent if wall <= kill_at - 0.1)
    assert newest >= must_have - 1e-6, (newest, must_have)


def _vehicle_time(frame: bytes) -> float:
    dec = new_codec()
    m = dec.decode(bytearray(frame))
    if m.get_type() in ("ATTITUDE_QUATERNION", "LOCAL_POSITION_NED"):
        return float(m.time_boot_ms) * 1e-3
    return 0.0
