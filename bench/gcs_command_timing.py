"""The GCS's wall-clock timing against a vehicle that answers late or never: what the tests leave
to a bench (a test asserts what was sent, never how long it took; docs/benchmarks.md).

    .venv/bin/python bench/gcs_command_timing.py

A peer process-side thread plays Cobot 1 (HEARTBEAT at 10 Hz) and acks nothing but DO_SET_MODE
and ARM. Measured: the gaps between the four COMMAND_LONG attempts of an unanswered NAV_LAND
(MAVSDK: 0.5 s each), and the rate of the offboard velocity setpoint stream (20 Hz) over 3 s.
Prints one JSON object last: ``retry_gap_s_min`` / ``_max``, ``attempts``, ``stream_hz``.
"""

from __future__ import annotations

import itertools
import json
import os
import socket
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from mavlink_dialect import px4_modes
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec


class Peer(threading.Thread):
    def __init__(self, gcs_port: int) -> None:
        super().__init__(daemon=True)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.01)
        self.gcs = ("127.0.0.1", gcs_port)
        self.mav: Any = new_codec(1, 1)
        self.dec: Any = new_codec()
        self.running = True
        self.mode = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
        self.got: list[tuple[float, Any]] = []

    def run(self) -> None:
        next_hb = 0.0
        while self.running:
            now = time.monotonic()
            if now >= next_hb:
                next_hb = now + 0.1
                hb = self.mav.heartbeat_encode(
                    mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4,
                    mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, self.mode, 4,
                )  # fmt: skip
                self.sock.sendto(hb.pack(self.mav), self.gcs)
            try:
                data, _ = self.sock.recvfrom(65535)
            except TimeoutError:
                continue
            for m in self.dec.parse_buffer(data) or []:
                self.got.append((time.monotonic(), m))
                if m.get_type() == "COMMAND_LONG" and m.command in (
                    mavlink.MAV_CMD_DO_SET_MODE,
                    mavlink.MAV_CMD_COMPONENT_ARM_DISARM,
                ):
                    if m.command == mavlink.MAV_CMD_DO_SET_MODE:
                        self.mode = px4_modes.custom_mode(int(m.param2), int(m.param3))
                    ack = self.mav.command_ack_encode(
                        m.command, 0, 0, 0, m.get_srcSystem(), m.get_srcComponent()
                    )
                    self.sock.sendto(ack.pack(self.mav), self.gcs)

    def of(self, kind: str) -> list[tuple[float, Any]]:
        return [(t, m) for t, m in list(self.got) if m.get_type() == kind]


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        opts = GcsOptions(
            connect="udpin:127.0.0.1:0", save_rrd=Path(tmp) / "b.rrd", tlog=Path(tmp) / "b.tlog"
        )
        session = open_gcs(load_airframe("titan"), opts)
        peer = Peer(session.link.local_address[1])
        peer.start()
        try:
            assert session.wait_until(lambda f: 1 in f.cobots, 5.0, wall_timeout_s=10)
            res = session.command("land", 1)
            times = [t for t, m in peer.of("COMMAND_LONG") if m.command == mavlink.MAV_CMD_NAV_LAND]
            gaps = [b - a for a, b in itertools.pairwise(times)]
            assert session.command("arm", 1).accepted
            assert session.command("velocity", 1, 0.5, 0.0, 0.0).accepted
            n0, t0 = len(peer.of("SET_POSITION_TARGET_LOCAL_NED")), time.monotonic()
            time.sleep(3.0)
            hz = (len(peer.of("SET_POSITION_TARGET_LOCAL_NED")) - n0) / (time.monotonic() - t0)
        finally:
            peer.running = False
            peer.join(2)
            session.close()
    print(
        json.dumps(
            {
                "attempts": res.attempts,
                "retry_gap_s_min": round(min(gaps), 3),
                "retry_gap_s_max": round(max(gaps), 3),
                "stream_hz": round(hz, 1),
                "load_avg_1min": round(os.getloadavg()[0], 2),
            }
        )
    )


if __name__ == "__main__":
    main()
