"""End to end, the GCS SIGKILLed while recording (issue 11, item 3).

The real SITL (real time) and companion as subprocesses, and the real ``shapeshifter gcs`` with
``--tlog`` and ``--save`` flying a mission (Cobot 1 takes off and hovers). The test watches the
SITL's own GCS link to know when Cobot 1 is up, then SIGKILLs the GCS. Promised:

* the ``.tlog`` is complete to within 100 ms of the kill: its last record is stamped (on the
  tlog's own clock, microseconds since the Unix epoch, the clock the test reads at the kill) at most
  100 ms before the kill, while the GCS was receiving hundreds of frames a second, not counting the
  time its Python threads waited for a CPU in between (the kernel's ``schedstat`` run delay): a
  GCS not given the CPU receives nothing, so those frames were never its to lose;
* ``shapeshifter replay`` rebuilds an ``.rrd`` from it (a cut last record is skipped): read back
  with ``rerun.chunk.RrdReader``, Cobot 1's altitude shows the take-off, and each Cobot's rate and
  altitude series have one row per ATTITUDE / ATTITUDE_QUATERNION and LOCAL_POSITION_NED of the tlog.
"""

from __future__ import annotations

import re
import signal
import socket
import subprocess
import sys
import threading
import time
from collections import Counter
from contextlib import suppress
from pathlib import Path
from typing import Any

import pytest
from chain import ROOT, Chain, free_ports

from gcs.recording.tlog import read_tlog, wall_time_us
from gcs.viz.readback import read_recording
from mavlink_dialect import loader

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(600)]

MISSION = """
[mission]
name = "hover"
timeout_s = 600

[[step]]
until = "heard(1) and heard(2)"

[[step]]
command = "arm"
args = [1]
until = "armed(1)"
retry_s = 0.5

[[step]]
command = "takeoff"
args = [1]
kwargs = { alt_m = 3.0 }
until = "alt(1) > 2.7"

[[step]]
until = "alt(1) > 1000"
"""


def _cpu_wait_ns(pid: int) -> int:
    """How long the Python threads of ``pid`` (those named as the process, not rerun's own named
    threads) have waited for a CPU so far: the second field of each thread's ``schedstat``, ns.
    With one interpreter lock, one of them at a time does the GCS's work."""
    comm = Path(f"/proc/{pid}/comm").read_text()
    total = 0
    for task in Path(f"/proc/{pid}/task").iterdir():
        with suppress(OSError):  # a thread that ended meanwhile
            if (task / "comm").read_text() == comm:
                total += int((task / "schedstat").read_text().split()[1])
    return total


def _sample_cpu_wait(pid: int, into: list[tuple[int, int]], running: threading.Event) -> None:
    while running.is_set():
        with suppress(OSError):  # the process ended
            into.append((wall_time_us(), _cpu_wait_ns(pid)))
        time.sleep(0.005)


def test_a_gcs_killed_while_recording_leaves_a_tlog_complete_to_100_ms_that_replays(
    tmp_path: Path, chain: Chain
) -> None:
    c0, c1, gcs_port = free_ports(3)
    watch = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    watch.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    watch.bind(("127.0.0.1", 0))
    watch.settimeout(0.1)
    (tmp_path / "hover.toml").write_text(MISSION)
    tlog, rrd, replayed = tmp_path / "hover.tlog", tmp_path / "live.rrd", tmp_path / "replayed.rrd"
    cpu_wait: list[tuple[int, int]] = []  # (wall_time_us, ns the GCS had waited for a CPU)
    sampling = threading.Event()
    sampling.set()
    try:
        chain.companion((c0, c1), gcs_port, lockstep=False)
        gcs = chain.spawn(
            [sys.executable, "-m", "shapeshifter.cli", "gcs", "--connect", f"udpin:127.0.0.1:{gcs_port}",
             "--tlog", str(tlog), "--save", str(rrd), "--mission", str(tmp_path / "hover.toml"),
             "--wait-cobots", "60"],
            "gcs",
        )  # fmt: skip
        watch_port = watch.getsockname()[1]
        chain.sitl(api_remote_ports=[c0, c1], lockstep=False, speed=1.0, gcs_remote_port=watch_port)
        # Watch the SITL's own GCS link: Cobot 1 up, then 2 s more of recording; meanwhile, how
        # long the GCS has waited for a CPU, every 5 ms, stamped on the tlog's clock.
        sampler = threading.Thread(target=_sample_cpu_wait, args=(gcs.pid, cpu_wait, sampling), daemon=True)
        sampler.start()
        codec = loader.new_codec(0, 0)
        up_at: float | None = None
        t_vehicle = 0.0
        end = time.monotonic() + 300
        while up_at is None or t_vehicle < up_at + 2.0:
            assert time.monotonic() < end, "Cobot 1 never got up"
            assert gcs.running(), chain.log("gcs")
            try:
                data = watch.recv(65535)
            except TimeoutError:
                continue
            for m in codec.parse_buffer(data) or []:
                if m.get_type() == "LOCAL_POSITION_NED" and m.get_srcSystem() == 1:
                    t_vehicle = m.time_boot_ms * 1e-3
                    if up_at is None and -m.z > 2.5:
                        up_at = t_vehicle
        # Stop it, then kill it: it writes nothing after ``stopped_us``; ``kill_us`` is when it
        # was last known to run.
        kill_us = wall_time_us()  # the tlog's clock
        gcs.signal_group(signal.SIGSTOP)
        stopped_us = wall_time_us()
        sampling.clear()
        sampler.join()
        cpu_wait.append((stopped_us, _cpu_wait_ns(gcs.pid)))
        gcs.signal_group(signal.SIGKILL)
        assert gcs.wait_exit(10) == -signal.SIGKILL
    finally:
        sampling.clear()
        chain.close()
        watch.close()

    records = list(read_tlog(tlog))
    last_us = records[-1].t_us
    assert last_us <= stopped_us
    lost_ms = (kill_us - last_us) * 1e-3
    # The CPU wait from the first sample at or after the last record (it counts less than the
    # whole interval at most by the ~5 ms between samples) to the stop.
    since = next((ns for t_us, ns in cpu_wait if t_us >= last_us), cpu_wait[-1][1])
    waited_ms = (cpu_wait[-1][1] - since) * 1e-6
    last_second = sum(r.t_us > kill_us - 1_000_000 for r in records)
    print(
        f"gcs kill: last tlog record {lost_ms:.1f} ms before the kill, the GCS waiting {waited_ms:.1f} ms "
        f"for a CPU in between; {last_second} records in its last second"
    )
    assert last_second > 200  # it was recording at full flow up to the kill
    assert lost_ms - waited_ms <= 100.0

    # Replay rebuilds the recording.
    proc = subprocess.run(
        [sys.executable, "-m", "shapeshifter.cli", "replay", str(tlog), "--save", str(replayed)],
        capture_output=True, text=True, timeout=300, cwd=ROOT, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    said = re.search(r"replayed (\d+) records", proc.stdout)
    assert said is not None, proc.stdout
    assert int(said.group(1)) == len(records)
    rec = read_recording(replayed)
    counts: Counter[tuple[str, int]] = Counter()
    newest_lpn_s = 0.0
    dec = loader.new_codec(0, 0)
    for r in records:
        m: Any = dec.decode(bytearray(r.frame))
        counts[(m.get_type(), m.get_srcSystem())] += 1
        if m.get_type() == "LOCAL_POSITION_NED" and m.get_srcSystem() == 1:
            newest_lpn_s = max(newest_lpn_s, m.time_boot_ms * 1e-3)
    alt = rec.series("/cobot/1/altitude_m", "Scalars:scalars")
    assert float(alt.array()[:, 0].max()) > 2.5
    assert float(alt.t_vehicle_s.max()) == pytest.approx(newest_lpn_s, abs=0.25)
    for s in (1, 2):  # one row per message of the tlog that feeds the series
        attitudes = counts[("ATTITUDE_QUATERNION", s)] + counts[("ATTITUDE", s)]
        assert attitudes > 0
        assert len(rec.series(f"/cobot/{s}/rates", "Scalars:scalars")) == attitudes
        assert (
            len(rec.series(f"/cobot/{s}/altitude_m", "Scalars:scalars")) == counts[("LOCAL_POSITION_NED", s)]
        )
