"""The operator's view of a recording in rerun's web viewer, in headless Chromium: the scripted
mission's ``.rrd`` (``mission_view.py``) served by ``rerun --serve-web FILE.rrd`` (as
``rerun mission.rrd`` opens it natively), the page driven through the DevTools protocol
(``websocket-client``), and every tab of the right-hand side shown in turn (the blueprint re-sent
with that tab active) and screenshotted. Pixel checks: the status panels hold text, the map shows
the terrain's relief and its grid, the warnings are drawn in their levels' colours, and each tab
draws its series in their colours. Waits are on those conditions, with wall backstops.

``SHAPESHIFTER_DOCS_SHOTS=docs/images`` also writes the screenshots, downscaled, for
docs/operator_guide.md. Skips where Chromium is missing."""

from __future__ import annotations

import io
import os
import signal
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from mission_view import RECORDING_ID, record_mission

from gcs.app import APPLICATION_ID
from gcs.viz import series_style
from gcs.viz.blueprint import TABS, build_blueprint
from gcs.viz.browser import CHROMIUM, Chromium, DevTools, Image
from gcs.viz.web_checks import RIGHT, near, overview_checks, region, serve_rrd

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None, reason="Chromium not installed (Debian: apt-get install -y chromium)"
    ),
]
LOAD_BACKSTOP_S = 240.0  # the first load (wasm viewer and the recording) on a loaded 2-core machine
TAB_BACKSTOP_S = 120.0


def overview_ok(c: dict[str, float]) -> bool:
    return (
        all(c[f"status_{n}_text_px"] > 150 for n in ("cobot1", "cobot2", "pair"))
        # The terrain fills most of the map. Whether rerun 0.41 opens it already zoomed on the
        # focus (~0.9) or on the whole terrain square (~0.65) depends on when the viewer sees the
        # tracked entity (1 of 5 full runs opened untracked); the blueprint's tracking itself is
        # checked in test_gcs_map_plots.py.
        and c["map_ground"] > 0.6
        and c["map_relief_std"] > 1.5
        and c["map_grid_px"] > 50
        and all(c[f"event_{lv}_px"] > 15 for lv in ("WARN", "ERROR", "CRITICAL"))
    )


COBOT = series_style.COBOT


def _on_white(rgb: int, alpha: float = 0.8) -> tuple[int, int, int]:
    """A state lane's colour as drawn: rerun 0.41 blends it at ~80 % over the background."""
    c = (rgb >> 16 & 255, rgb >> 8 & 255, rgb & 255)
    return (
        round(alpha * c[0] + (1 - alpha) * 255),
        round(alpha * c[1] + (1 - alpha) * 255),
        round(alpha * c[2] + (1 - alpha) * 255),
    )


# Per tab: series colours its plots must show (at least 25 pixels each).
TAB_COLOURS: dict[str, list[tuple[int, int, int]]] = {
    "States": [_on_white(0xC62828), _on_white(0x1565C0)],  # ARMED, IN_AIR lanes (status_views)
    "Rates": [*COBOT["rates"][1], *COBOT["rates_setpoint"][1]],
    "Motors": COBOT["motors/measured"][1][:2],
    "Power & battery": [
        COBOT["power_W"][1][0],
        COBOT["battery/remaining_pct"][1][0],
        COBOT["battery/voltage_V"][1][0],
    ],
    "Energy": [COBOT["energy/measured_J"][1][0]],
    "Flight": [COBOT["altitude_m"][1][0], COBOT["speed_m_s"][1][0]],
    "Link": [(70, 160, 255), (255, 120, 60)],  # the Cobots' colours
}


def tab_checks(img: Image, tab: str) -> dict[str, float]:
    right = region(img, *RIGHT)
    return {str(c): float(near(right, c, 40)) for c in TAB_COLOURS[tab]}


def _wait(cdp: DevTools, ok: Callable[[Image], bool], backstop_s: float) -> tuple[bytes, Image]:
    """Screenshots until ``ok`` holds (each one is the poll; no sleeps) or the backstop."""
    until = time.monotonic() + backstop_s
    png, img = cdp.screenshot()
    while not ok(img) and time.monotonic() < until:
        png, img = cdp.screenshot()
    return png, img


def _docs_copy(png: bytes, path: Path, width: int = 960) -> None:
    """A downscaled 256-colour PNG for the docs (~40 kB)."""
    from PIL import Image as PILImage

    im = PILImage.open(io.BytesIO(png)).convert("RGB")
    im = im.resize((width, round(im.height * width / im.width)), PILImage.Resampling.LANCZOS)
    im.quantize(colors=256, method=PILImage.Quantize.FASTOCTREE).save(path, optimize=True)


def _show_tab(grpc_url: str, tab: str) -> None:
    """The blueprint with ``tab`` active, sent to the viewer for the recording's application and
    recording id (a new id would make the viewer show a new, empty recording)."""
    import rerun as rr

    rec = rr.RecordingStream(
        APPLICATION_ID, recording_id=RECORDING_ID, make_default=False, make_thread_default=False
    )
    rec.connect_grpc(grpc_url)
    rec.send_blueprint(build_blueprint([1, 2], active_tab=tab), make_active=True, make_default=True)
    rec.flush(timeout_sec=30)
    rec.disconnect()


@pytest.mark.timeout(600)
def test_every_tab_of_a_recording_in_the_web_viewer(tmp_path: Path) -> None:
    rrd = record_mission(tmp_path / "mission.rrd").rrd
    docs = os.environ.get("SHAPESHIFTER_DOCS_SHOTS")
    viewer, page, grpc = serve_rrd(rrd)
    try:
        with Chromium(tmp_path / "chromium") as cdp:
            cdp.navigate(page)
            t0 = time.monotonic()
            png, img = _wait(cdp, lambda im: overview_ok(overview_checks(im)), LOAD_BACKSTOP_S)
            timings = {"load_s": time.monotonic() - t0}
            (tmp_path / "overview.png").write_bytes(png)
            checks = overview_checks(img)
            assert overview_ok(checks), checks
            previous = img
            for tab in TABS:

                def changed(im: Image, before: Image = previous) -> float:
                    diff = np.abs(region(im, *RIGHT) - region(before, *RIGHT)).max(axis=-1) > 40
                    return float(diff.mean())

                def shown(im: Image, tab: str = tab) -> bool:
                    """The tab's series colours drawn, and (after the first) another tab than before."""
                    colours = all(v >= 25 for v in tab_checks(im, tab).values())
                    return colours and (tab == TABS[0] or changed(im) > 0.02)

                t0 = time.monotonic()
                if tab != TABS[0]:
                    _show_tab(grpc, tab)
                png, img = _wait(cdp, shown, TAB_BACKSTOP_S)
                timings[tab] = time.monotonic() - t0
                name = "tab_" + tab.lower().replace(" & ", "_").replace(" ", "_") + ".png"
                (tmp_path / name).write_bytes(png)
                assert shown(img), (tab, tab_checks(img, tab), changed(img))
                previous = img
                if docs:
                    Path(docs).mkdir(parents=True, exist_ok=True)
                    _docs_copy(png, Path(docs) / f"gcs_{name}")
            # The status panels stay across tabs (a re-sent blueprint resets the map's and the
            # 3D view's cameras and scrolls the events to the top in rerun 0.41, so those are
            # checked at load only).
            after = overview_checks(img)
            assert all(after[f"status_{n}_text_px"] > 150 for n in ("cobot1", "cobot2", "pair")), after
            print("web viewer timings [s]:", {k: round(v, 1) for k, v in timings.items()})
    finally:
        os.killpg(viewer.pid, signal.SIGTERM)
        viewer.communicate(timeout=30)
