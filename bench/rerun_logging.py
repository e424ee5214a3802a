"""How many Cobot state updates a second the GCS logs into rerun, MAVLink decoding included.

A state update is what one Cobot sends per control tick: ATTITUDE_QUATERNION (pose, rates),
LOCAL_POSITION_NED, ACTUATOR_OUTPUT_STATUS (rotor speeds) and SHAPESHIFTER_ENERGY_STATUS (power),
each in its own UDP datagram, plus heartbeats and 10 Hz housekeeping; two Cobots alternate.

* ``updates_per_s``: the highest rate the live GCS sustains over real UDP without falling behind.
  A sender process paces two Cobots' traffic at a rung of the ladder for ``--rung-s`` seconds; the
  rung passes when every datagram was received, decoded, written to the tlog and logged into the
  ``.rrd`` within 0.5 s of the sender's end (the GCS's own I/O thread, as in ``shapeshifter gcs``).
* ``offline_updates_per_s``: the same code path (``GcsSession.ingest``) fed from memory, no socket.
* ``bare_rr_log_updates_per_s``: the peer, a bare loop of four ``rr.log`` calls per state (pose,
  rates, motors, power) into an ``.rrd``, measured in the same run; ``ratio_vs_bare_rr_log``.

Bounded: about 30 s. Prints one JSON object as its last line.

    .venv/bin/python bench/rerun_logging.py
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import rerun as rr

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from companion.airframe import load_airframe  # noqa: E402
from gcs.app import GcsOptions, new_recorder, open_gcs  # noqa: E402
from gcs.fleet.fleet import Fleet  # noqa: E402
from gcs.link.decode import DecodeCounters  # noqa: E402
from gcs.link.udp import open_link  # noqa: E402
from gcs.recording.tlog import TlogWriter  # noqa: E402
from gcs.session.session import GcsSession  # noqa: E402
from gcs.synthetic import SyntheticCobot  # noqa: E402
from gcs.viz.recorder import TelemetryRecorder  # noqa: E402

TARGET = 2000.0
LADDER = (1000.0, 2000.0, 3000.0, 4000.0, 6000.0, 8000.0, 10000.0, 12000.0, 14000.0, 16000.0, 20000.0)


def frames_for(states: int, rate_hz_per_cobot: float = 250.0) -> list[bytes]:
    """Datagrams of ``states`` state updates (two Cobots alternating) with their housekeeping."""
    cobots = [SyntheticCobot(1), SyntheticCobot(2)]
    out: list[bytes] = []
    per_s = round(rate_hz_per_cobot)
    for k in range(states // 2):
        t = 10.0 + k / rate_hz_per_cobot
        for cb in cobots:
            if k % per_s == 0:
                out.append(cb.heartbeat())
            if k % (per_s // 10) == 0:
                out.extend(cb.housekeeping(t))
            out.extend(bytes(f) for f in cb.state(t))
    return out


def bare_rr_log(states: int, path: Path) -> float:
    """The peer: four rr.log calls per state into an .rrd, times set per state."""
    rec = rr.RecordingStream("bench_bare")
    rec.save(str(path))
    q = rr.Quaternion(xyzw=[0.0, 0.0, 0.0, 1.0])
    t0 = time.perf_counter()
    for i in range(states):
        s = 1 + (i & 1)
        rec.set_time("vehicle_time", duration=10.0 + i * 0.002)
        rec.log(f"world/cobot/{s}", rr.Transform3D(translation=[i * 1e-3, 0.0, -3.0], quaternion=q))
        rec.log(f"cobot/{s}/rates", rr.Scalars([0.01, -0.02, 0.3]))
        rec.log(f"cobot/{s}/motors", rr.Scalars([700.0, 701.0, 699.0, 700.0]))
        rec.log(f"cobot/{s}/power_W", rr.Scalars(60.0))
    rec.flush(timeout_sec=60.0)
    dt = time.perf_counter() - t0
    rec.disconnect()
    return states / dt


def offline(states: int, d: Path) -> float:
    """GcsSession.ingest fed from memory: decode + tlog + fleet + rerun columns into an .rrd."""
    cfg = load_airframe("titan")
    frames = frames_for(states)
    recorders: list[TelemetryRecorder] = []

    def recorder_of(fleet: Fleet, counters: DecodeCounters) -> TelemetryRecorder:
        recorders.append(new_recorder(cfg, GcsOptions(save_rrd=d / "offline.rrd"), None, fleet, counters))
        return recorders[-1]

    session = GcsSession(open_link("udpin:127.0.0.1:0"), recorder_of, tlog=TlogWriter(d / "offline.tlog"))
    recorder = recorders[0]
    t_us = time.time_ns() // 1000
    t0 = time.perf_counter()
    for i, f in enumerate(frames):
        session.ingest(f, t_us + i)
        if i % 256 == 0:
            recorder.tick((t_us + i) * 1e-6 + i * 2e-5)
    recorder.flush()
    recorder.rec.flush(timeout_sec=60.0)
    dt = time.perf_counter() - t0
    session.close()
    return states / dt


def sender_main(port: int, rate: float, seconds: float) -> None:
    """Child process: pace ``rate`` state updates/s to ``port`` for ``seconds``; print the count."""
    states = int(rate * seconds)
    frames = frames_for(states)
    per_state = len(frames) / states
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 22)
    addr = ("127.0.0.1", port)
    print("ready", flush=True)
    sys.stdin.readline()
    sent = 0
    t0 = time.perf_counter()
    n = len(frames)
    while sent < n:
        due = min(n, int((time.perf_counter() - t0) * rate * per_state) + 1)
        while sent < due:
            sock.sendto(frames[sent], addr)
            sent += 1
        if sent < n:
            time.sleep(0.0005)
    dt = time.perf_counter() - t0
    print(json.dumps({"datagrams": sent, "states": states, "seconds": dt}), flush=True)


def paced_rung(rate: float, seconds: float, d: Path) -> dict[str, float | bool]:
    cfg = load_airframe("titan")
    session = open_gcs(
        cfg,
        GcsOptions(
            connect="udpin:127.0.0.1:0",
            save_rrd=d / f"paced_{int(rate)}.rrd",
            tlog=d / f"paced_{int(rate)}.tlog",
        ),
    )
    port = session.link.local_address[1]
    child = subprocess.Popen(
        [sys.executable, __file__, "--sender", str(port), str(rate), str(seconds)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout is not None
        assert child.stdin is not None
        assert child.stdout.readline().strip() == "ready"
        child.stdin.write("go\n")
        child.stdin.flush()
        report = json.loads(child.stdout.readline())
        child.wait(30)
        end = time.monotonic()
        while session.decoder.counters.datagrams < report["datagrams"] and time.monotonic() - end < 0.5:
            time.sleep(0.01)
        lag_s = time.monotonic() - end
        got = session.decoder.counters.datagrams
    finally:
        if child.poll() is None:
            child.kill()
        session.close()
    achieved = report["states"] / report["seconds"]
    ok = got == report["datagrams"] and lag_s < 0.5 and achieved > 0.95 * rate
    return {
        "rate": rate,
        "achieved_states_s": achieved,
        "received": got,
        "sent": report["datagrams"],
        "lag_s": lag_s,
        "ok": ok,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sender", nargs=3, metavar=("PORT", "RATE", "SECONDS"), help=argparse.SUPPRESS)
    ap.add_argument("--rung-s", type=float, default=2.0, help="seconds per ladder rung (2)")
    ap.add_argument("--states", type=int, default=20000, help="states for the offline and peer loops")
    args = ap.parse_args()
    if args.sender:
        sender_main(int(args.sender[0]), float(args.sender[1]), float(args.sender[2]))
        return
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        peer = bare_rr_log(args.states // 4, d / "bare.rrd")
        ours_offline = offline(args.states, d)
        ladder: list[dict[str, float | bool]] = []
        best = 0.0
        for rate in LADDER:
            if rate > 1.2 * ours_offline:
                break
            rung = paced_rung(rate, args.rung_s, d)
            ladder.append(rung)
            if not rung["ok"]:
                break
            best = float(rung["achieved_states_s"])
    print(
        json.dumps(
            {
                "updates_per_s": round(best, 1),
                "offline_updates_per_s": round(ours_offline, 1),
                "bare_rr_log_updates_per_s": round(peer, 1),
                "ratio_vs_bare_rr_log": round(best / peer, 2),
                "target_updates_per_s": TARGET,
                "messages_per_update": 4,
                "ladder": [
                    {k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()} for r in ladder
                ],
                "load_avg_1m_at_end": round(os.getloadavg()[0], 2),
                "cpus": os.cpu_count(),
                "numpy": np.__version__,
                "rerun": rr.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
