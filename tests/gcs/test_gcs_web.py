"""End to end: ``shapeshifter gcs --serve-web`` with live UDP traffic, the web viewer opened in
headless Chromium, a screenshot taken through the DevTools protocol, and the 3D scene checked
(Titan's ground and both Cobots' shells drawn in their colours). Skips where Chromium is missing.
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gcs.synthetic import TrafficSource

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ROOT = Path(__file__).resolve().parents[2]
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None, reason="Chromium not installed (Debian: apt-get install -y chromium)"
    ),
]


class DevTools:
    """The Chrome DevTools Protocol over a websocket (RFC 6455, client side), stdlib only."""

    def __init__(self, ws_url: str, timeout_s: float = 30.0) -> None:
        u = urllib.parse.urlparse(ws_url)
        assert u.hostname is not None
        self.sock = socket.create_connection((u.hostname, u.port or 80), timeout=timeout_s)
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
                f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        head = b""
        while b"\r\n\r\n" not in head:
            head += self.sock.recv(4096)
        head, _, self.buf = head.partition(b"\r\n\r\n")
        assert b" 101 " in head.split(b"\r\n")[0], head[:200]
        self.next_id = 0

    def _read(self, n: int) -> bytes:
        while len(self.buf) < n:
            chunk = self.sock.recv(1 << 20)
            if not chunk:
                raise ConnectionError("DevTools closed the connection")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def _send(self, text: str) -> None:
        data, mask = text.encode(), os.urandom(4)
        n = len(data)
        hdr = struct.pack("!BB", 0x81, 0x80 | n) if n < 126 else struct.pack("!BBH", 0x81, 0x80 | 126, n)
        self.sock.sendall(hdr + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data)))

    def _message(self) -> dict[str, Any]:
        payload = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                (n,) = struct.unpack("!H", self._read(2))
            elif n == 127:
                (n,) = struct.unpack("!Q", self._read(8))
            payload += self._read(n)
            if b0 & 0x0F == 0x8:
                raise ConnectionError("DevTools closed the websocket")
            if b0 & 0x80:
                out: dict[str, Any] = json.loads(payload)
                return out

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self.next_id += 1
        self._send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = self._message()
            if msg.get("id") == self.next_id:
                assert "error" not in msg, msg
                result: dict[str, Any] = msg.get("result", {})
                return result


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
            "150",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=ROOT,
    )
    chrome: subprocess.Popen[bytes] | None = None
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
        profile = tempfile.mkdtemp(dir=tmp_path)
        chrome = subprocess.Popen(
            [
                str(CHROMIUM),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={profile}",
                "--remote-debugging-port=0",
                "--window-size=1280,800",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        active = Path(profile) / "DevToolsActivePort"
        while not (active.exists() and active.read_text().strip()):
            assert chrome.poll() is None, "Chromium exited"
            assert time.monotonic() < deadline, "Chromium did not open its DevTools port"
            time.sleep(0.1)
        devtools_port = int(active.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{devtools_port}/json/list", timeout=10) as resp:
            pages = [t for t in json.load(resp) if t["type"] == "page"]
        cdp = DevTools(pages[0]["webSocketDebuggerUrl"])
        cdp.call("Page.enable")
        cdp.call("Page.navigate", url=url)
        checks: dict[str, float] = {}
        png = b""
        until = time.monotonic() + 90
        while time.monotonic() < until:
            source.run(250)  # keep the Cobots flying while the viewer loads
            png = base64.b64decode(cdp.call("Page.captureScreenshot", format="png")["data"])
            checks = _scene_checks(png)
            if checks["ground"] > 0.2 and checks["cobot1_px"] > 15 and checks["cobot2_px"] > 15:
                break
        (tmp_path / "web_viewer.png").write_bytes(png)
        assert checks["ground"] > 0.2, checks
        assert checks["cobot1_px"] > 15, checks
        assert checks["cobot2_px"] > 15, checks
        source.close()
    finally:
        if chrome is not None:
            os.killpg(chrome.pid, signal.SIGKILL)
            chrome.wait(10)
        gcs.send_signal(signal.SIGTERM)
        out, _ = gcs.communicate(timeout=30)
    assert gcs.returncode == 0, out
    web_port = int(urllib.parse.urlparse(url).port or 0)
    with socket.socket() as s:  # the GCS stopped its viewer's process group: nothing listens any more
        assert s.connect_ex(("127.0.0.1", web_port)) != 0
