"""End to end, junk flooding the companion's GCS port while the pair rolls (issue 11, item 2).

The real SITL (lockstep) and companion as subprocesses; another process sends junk datagrams
(random bytes behind a MAVLink 2 start byte) from a real socket to the companion's GCS link at
20 000 a second for the whole roll. Promised, and checked: the Cobot links are served first in
each pass of the companion's loop and the GCS link takes at most 16 datagrams a pass, the rest of
a flood dropped unparsed and counted (``links.gcs.rx_dropped``); so the roll goes on and ends on
its goal, and the leading IMU is still forwarded to the GCS at its rate (without the cap and the
order, 3 100 junk frames/s cut that from 500 to 110 a second).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]

FLOOD = r"""
import os, socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
dest, rate = ("127.0.0.1", int(sys.argv[1])), float(sys.argv[2])
junk = [b"\xfd" + os.urandom(20 + k % 200) for k in range(256)]
t0, n = time.monotonic(), 0
while True:
    for _ in range(100):
        try:
            s.sendto(junk[n % 256], dest)
        except OSError:
            pass
        n += 1
    ahead = n / rate - (time.monotonic() - t0)
    if ahead > 0:
        time.sleep(ahead)
"""


def test_a_junk_flood_on_the_gcs_port_neither_stops_the_roll_nor_starves_the_cobots(tmp_path: Path) -> None:
    rig = PairRig(tmp_path)
    imu_times: list[int] = []
    recording = [False]

    def record(m: object) -> None:
        if recording[0] and m.get_type() == "HIGHRES_IMU" and m.get_srcSystem() == 1:  # type: ignore[attr-defined]
            imu_times.append(m.time_usec)  # type: ignore[attr-defined]

    rig.hooks.append(record)
    flood: subprocess.Popen[bytes] | None = None
    try:
        rig.wait_ready()
        rig.dock()
        (companion,) = rig.gcs.clients  # the companion's GCS link, as it sends to us
        companion_port = companion[1]
        flood = subprocess.Popen([sys.executable, "-c", FLOOD, str(companion_port), "20000"])
        rig.pump(1.0)
        recording[0] = True
        start = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance
        rig.roll(3.0, 1.5)
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 40, "the roll done under the flood")
        recording[0] = False
        rig.pump(0.3)
        rolled = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance - start
        assert rig.said(COMPANION, "roll done: 3.00 m goal")
        assert rolled == pytest.approx(3.0, rel=0.05)
        distinct = sorted(set(imu_times))
        span_s = (distinct[-1] - distinct[0]) * 1e-6
        forwarded = len(distinct) / (span_s / 0.004 + 1)
    finally:
        if flood is not None:
            flood.kill()
            flood.wait(5)
        rig.close()
    stats = json.loads((tmp_path / "companion_stats_1.json").read_text())
    gcs = stats["links"]["gcs"]
    print(
        f"flood: rolled {rolled:.3f} m of 3 under 20 000 junk datagrams/s; leading IMU forwarded "
        f"{forwarded:.1%} of {span_s:.1f} s; GCS link read {gcs['rx_packets']}, dropped {gcs['rx_dropped']}"
    )
    assert gcs["rx_dropped"] > 0
    assert forwarded > 0.9
