"""What the operator's view of a recording looks like in rerun's web viewer, checked on pixels:
``serve_rrd`` runs ``rerun --serve-web FILE.rrd`` on loopback (as docs/operator_guide.md says),
``overview_checks`` measures a screenshot of the Overview tab against where ``blueprint.py`` puts
things (the three status panels' text, the map's terrain, relief and grid, the warnings in their
levels' colours). Shared by tests/gcs/test_gcs_web_recording.py and ``bench/web_load.py``; the
browser is ``browser.py``'s."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from gcs.fleet.events import Level

from .browser import Image
from .event_log import LEVEL_COLOURS

RERUN = Path(sys.executable).parent / "rerun"


def near(img: Image, rgb: tuple[int, int, int], tol: int = 30) -> int:
    """How many pixels are within ``tol`` of ``rgb`` on every channel."""
    return int((np.abs(img - np.asarray(rgb)).max(axis=-1) <= tol).sum())


def region(img: Image, x0: float, x1: float, y0: float, y1: float) -> Image:
    h, w, _ = img.shape
    return img[int(y0 * h) : int(y1 * h), int(x0 * w) : int(x1 * w)]


# Where the blueprint puts things (fractions of the page; build_blueprint: left 3/5, right 2/5).
STATUS = (0.0, 0.6, 0.07, 0.25)
MAP = (0.01, 0.29, 0.33, 0.7)
EVENTS = (0.0, 0.6, 0.78, 0.95)
RIGHT = (0.61, 1.0, 0.1, 0.95)


def overview_checks(img: Image) -> dict[str, float]:
    """The status panels (three with dark text), the map (terrain with relief, a grid, filling
    the view: its camera follows ``world/focus`` from 70 m up, not the whole 300 m terrain) and
    the warnings in their levels' colours."""
    out: dict[str, float] = {}
    status = region(img, *STATUS)
    w = status.shape[1]
    for i, name in enumerate(("cobot1", "cobot2", "pair")):
        panel = status[:, i * w // 3 : (i + 1) * w // 3]
        out[f"status_{name}_text_px"] = float((panel.max(axis=-1) < 80).sum())
    m = region(img, *MAP)
    r, g, b = m[..., 0], m[..., 1], m[..., 2]
    ground = (r > g + 25) & (g > b + 15) & (r > 90)
    out["map_ground"] = float(ground.mean())
    out["map_relief_std"] = float(r[ground].std()) if ground.any() else 0.0
    out["map_grid_px"] = float(((r > 200) & (g > 170) & (b > 140)).sum())
    ev = region(img, *EVENTS)
    for level in (Level.WARN, Level.ERROR, Level.CRITICAL):
        colour = LEVEL_COLOURS[level]
        assert colour is not None
        out[f"event_{level.value}_px"] = float(near(ev, colour, 45))
    return out


SERVE = ("nice", "-n", "10", str(RERUN), "--serve-web", "--bind", "127.0.0.1", "--port", "0")
SERVE_WEB = ("--web-viewer-port", "0")


def serve_rrd(rrd: Path) -> tuple[subprocess.Popen[str], str, str]:
    """``rerun --serve-web FILE.rrd`` on loopback: the page's URL and the gRPC proxy's."""
    viewer = subprocess.Popen(
        [*SERVE, *SERVE_WEB, str(rrd)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    assert viewer.stdout is not None  # stdout=PIPE
    page = grpc = None
    until = time.monotonic() + 60
    while (page is None or grpc is None) and time.monotonic() < until:
        line = viewer.stdout.readline()
        if not line:
            break
        m = re.search(r"connect at (http://127\.0\.0\.1:\d+\?url=\S+)", line)
        page = m.group(1) if m else page
        m = re.search(r"Connect by running `rerun --connect (\S+)`", line)
        grpc = m.group(1) if m else grpc
    if page is None or grpc is None:
        os.killpg(viewer.pid, signal.SIGTERM)
        viewer.communicate(timeout=30)
        raise RuntimeError(f"rerun printed no {'web viewer' if page is None else 'gRPC'} URL")
    return viewer, page.replace("localhost", "127.0.0.1"), grpc
