"""End to end: ``shapeshifter gcs --serve-web`` with live UDP traffic, the web viewer opened in
headless Chromium (``gcs/viz/browser.py``: websocket-client on the DevTools protocol), a screenshot, and
the 3D scene checked (Titan's ground, and the followed Cobot's shell drawn in its colour). Skips
where Chromium is missing.
"""

from __future__ import annotations

import io
import re
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from gcs.synthetic import TrafficSource
from gcs.viz.browser import CHROMIUM, Chromium

ROOT = Path(__file__).resolve().parents[2]
LOAD_BACKSTOP_S = 240.0  # bounds a hang only: the wasm viewer's first load on a loaded 2-core machine
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None, reason="Chromium not installed (Debian: apt-get install -y chromium)"
    ),
]


def _scene_checks(png: bytes) -> dict[str, float]:
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    h, w, _ = img.shape
    scene = img[int(0.07 * h) : int(0.72 * h), : int(0.6 * w)]  # the 3D view (left, above the events)
    r, g, b = scene[..., 0], scene[..., 1], scene[..., 2]
    ground = (r > 100) & (r < 210) & (g > 60) & (g < 150) & (b > 20) & (b < 100) & (r > g + 25) & (g > b + 15)
    blue = (b > 190) & (r < 130) & (g > 110) & (g < 210)  # Cobot 1's shell (70, 160, 255)
    orange = (r > 200) & (g > 80) & (g < 160) & (b < 110) & (r > g + 70)  # Cobot 2's shell (255, 120, 60)
    return {"ground": float(ground.mean()), "cobot1_px": float(blue.sum()), "cobot2_px": float(orange.sum())}


def test_web_viewer_renders_the_scene(tmp_path: Path) -> None:
    gcs = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "shapeshifter.cli",
            "gcs",
            "--connect",
            "udpin:127.0.0.1:0",
            "--serve-web",
            "--web-port",
            "0",
            "--tlog",
            str(tmp_path / "web.tlog"),
            "--duration",
            str(3 * LOAD_BACKSTOP_S),  # a backstop: the test stops it
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=ROOT,
    )
    url, port = None, None
    try:
        deadline = time.monotonic() + 60
        while url is None and time.monotonic() < deadline:
            line = gcs.stdout.readline() if gcs.stdout else ""
            if not line:
                break
            m = re.search(r"local [\d.]+:(\d+)", line)
            port = int(m.group(1)) if m else port
            if "web viewer" in line:
                url = line.split()[-1]
        assert url is not None, gcs.stderr.read() if gcs.stderr else "no output"
        assert port is not None
        assert url.startswith("http://127.0.0.1:")  # loopback only
        source = TrafficSource(port)
        source.run(250)
        with Chromium(Path(tempfile.mkdtemp(dir=tmp_path))) as cdp:
            cdp.navigate(url)
            checks: dict[str, float] = {}
            png = b""
            until = time.monotonic() + LOAD_BACKSTOP_S
            while time.monotonic() < until:
                source.run(250)  # keep the Cobots flying while the viewer loads
                png, _ = cdp.screenshot()
                checks = _scene_checks(png)
                if checks["ground"] > 0.2 and max(checks["cobot1_px"], checks["cobot2_px"]) > 15:
                    break
        (tmp_path / "web_viewer.png").write_bytes(png)
        assert checks["ground"] > 0.2, checks
        # The cameras follow the active Cobot: it is drawn; the other, 10 m away, may be out of frame.
        assert max(checks["cobot1_px"], checks["cobot2_px"]) > 15, checks
        source.close()
    finally:
        gcs.send_signal(signal.SIGTERM)
        out, _ = gcs.communicate(timeout=30)
    assert gcs.returncode == 0, out
    web_port = int(urllib.parse.urlparse(url).port or 0)
    with socket.socket() as s:  # the GCS stopped its viewer's process group: nothing listens any more
        assert s.connect_ex(("127.0.0.1", web_port)) != 0
