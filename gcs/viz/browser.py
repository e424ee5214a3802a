"""Headless Chromium for looking at rerun's web viewer: started niced in its own process group,
driven over the Chrome DevTools Protocol with ``websocket-client`` (a maintained client, instead
of a hand-written websocket), screenshots as numpy images. Used by the web viewer tests
(tests/gcs/test_gcs_web*.py) and ``bench/web_load.py``; ``websocket-client`` and Pillow come with
the ``dev`` extra (Debian's ``chromium`` package is the browser)."""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import signal
import subprocess
import time
import urllib.request
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--remote-debugging-port=0",
    "--window-size=1280,800",
)
Image = NDArray[np.int64]


class CdpError(RuntimeError):
    """A DevTools command answered with an error."""


class DevTools:
    """The DevTools protocol on one page's websocket; ``timeout_s`` bounds each reply."""

    def __init__(self, ws_url: str, timeout_s: float = 120.0) -> None:
        import websocket  # the dev extra's (module doc)

        self.ws = websocket.create_connection(ws_url, timeout=timeout_s, suppress_origin=True)
        self.next_id = 0
        self.events: list[str] = []

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        """One command's result (events that arrive meanwhile are kept for ``wait_event``)."""
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next_id:
                if "error" in msg:
                    raise CdpError(f"{method}: {msg['error']}")
                result: dict[str, Any] = msg.get("result", {})
                return result
            if "method" in msg:
                self.events.append(msg["method"])

    def wait_event(self, method: str, backstop_s: float) -> None:
        """Until the page sends event ``method`` (e.g. ``Page.loadEventFired``)."""
        until = time.monotonic() + backstop_s
        while method not in self.events:
            if time.monotonic() >= until:
                raise TimeoutError(f"no {method} within {backstop_s:.0f} s")
            msg = json.loads(self.ws.recv())
            if "method" in msg:
                self.events.append(msg["method"])

    def navigate(self, url: str, backstop_s: float = 120.0) -> None:
        """Open ``url`` and wait for its load event (then screenshots are of the new page)."""
        self.events.clear()
        self.call("Page.navigate", url=url)
        self.wait_event("Page.loadEventFired", backstop_s)

    def screenshot(self) -> tuple[bytes, Image]:
        """The page as PNG bytes and as an (h, w, 3) int array."""
        from PIL import Image as PILImage

        png = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        img = np.asarray(PILImage.open(io.BytesIO(png)).convert("RGB")).astype(np.int64)
        return png, img

    def close(self) -> None:
        self.ws.close()


class Chromium:
    """``with Chromium(profile_dir) as page:`` a DevTools client on a blank page; the browser's
    process group is killed on exit."""

    def __init__(self, profile_dir: Path, startup_s: float = 60.0) -> None:
        if CHROMIUM is None:
            raise FileNotFoundError("Chromium not installed (Debian: apt-get install -y chromium)")
        self.profile = profile_dir
        self.startup_s = startup_s
        self.proc: subprocess.Popen[bytes] | None = None
        self.page: DevTools | None = None

    def __enter__(self) -> DevTools:
        self.profile.mkdir(parents=True, exist_ok=True)
        self.proc = subprocess.Popen(
            ["nice", "-n", "10", str(CHROMIUM), *FLAGS, f"--user-data-dir={self.profile}", "about:blank"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        active = self.profile / "DevToolsActivePort"
        until = time.monotonic() + self.startup_s
        while not (active.exists() and active.read_text().strip()):
            if self.proc.poll() is not None:
                raise RuntimeError("Chromium exited")
            if time.monotonic() >= until:
                raise TimeoutError("Chromium did not open its DevTools port")
            time.sleep(0.1)  # polling the file Chromium writes: there is no event to wait on
        port = int(active.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=30) as resp:
            pages = [t for t in json.load(resp) if t["type"] == "page"]
        self.page = DevTools(pages[0]["webSocketDebuggerUrl"])
        self.page.call("Page.enable")
        return self.page

    def __exit__(self, *exc: object) -> None:
        if self.page is not None:
            self.page.close()
        if self.proc is not None:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(10)
