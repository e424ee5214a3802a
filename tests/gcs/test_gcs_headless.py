"""A headless ``GcsSession`` (no sink) owns its fleet, hears a Cobot and imports no rerun."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

_PROBE = """
import json, socket, sys, time
from gcs.link.udp import open_link
from gcs.session.session import GcsSession
from mavlink_dialect.generated import shapeshifter as mavlink
from mavlink_dialect.loader import new_codec

session = GcsSession(open_link("udpin:127.0.0.1:0")).start()
events = []
session.on_event.append(events.append)
port = session.link.local_address[1]
cobot = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
codec = new_codec(1, 1)
hb = codec.heartbeat_encode(
    mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, 0, 0, mavlink.MAV_STATE_STANDBY)
seen = False
for _ in range(100):
    cobot.sendto(bytes(hb.pack(codec)), ("127.0.0.1", port))
    if session.wait_for_cobots((1,), timeout_s=0.1):
        seen = True
        break
session.close()
print(json.dumps({"seen": seen, "heartbeats": session.fleet.cobots[1].heartbeats if seen else 0,
                  "events": len(events), "modules": sorted(sys.modules)}))
"""


def test_headless_session_hears_a_cobot_without_rerun() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120, check=False, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.splitlines()[-1])
    assert report["seen"]
    assert report["heartbeats"] >= 1
    loaded = {name.split(".")[0] for name in report["modules"]}
    assert "gcs" in loaded
    assert "rerun" not in loaded
