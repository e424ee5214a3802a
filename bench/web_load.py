"""How long a recording takes to open in rerun's web viewer, in headless Chromium.

    python bench/web_load.py mission_out/mission.rrd          # a demo's recording
    python bench/web_load.py run.rrd --backstop-s 300

Serves FILE.rrd with ``rerun --serve-web`` on loopback (as ``docs/operator_guide.md`` says), opens
the page in Debian's headless Chromium and screenshots it every 0.5 s until the operator's view is
there: text in the three status panels (Cobot 1, Cobot 2, the pair) and the map filled by the
terrain (the view follows the active vehicle, so the ground covers it). The browser is
``gcs/viz/browser.py``'s (DevTools protocol), the serving and the pixel checks
``gcs/viz/web_checks.py``'s, as in tests/gcs/test_gcs_web_recording.py. Bounded by
``--backstop-s`` (default 240 s).

Prints one JSON object last: ``rrd_mb``, ``loaded_s`` (navigation to the first screenshot that
passes; null if the backstop came first), ``checks`` (the pixel figures of that screenshot),
``screenshot`` (where the last one was written) and the load average. There is no peer to compare
with in the same run: the goal is absolute (issue 14: a demo's recording within 60 s).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from gcs.viz.browser import CHROMIUM, Chromium  # noqa: E402
from gcs.viz.web_checks import overview_checks, serve_rrd  # noqa: E402


def _operator_view(c: dict[str, float]) -> bool:
    panels = all(c[f"status_{n}_text_px"] > 150 for n in ("cobot1", "cobot2", "pair"))
    return panels and c["map_ground"] > 0.5


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    p.add_argument("rrd", type=Path, help="the recording to open")
    p.add_argument("--backstop-s", type=float, default=240.0, help="give up after this long")
    p.add_argument("--screenshot", type=Path, default=None, help="where to write the last PNG")
    args = p.parse_args()
    if CHROMIUM is None:
        print("web_load: Chromium not installed (Debian: apt-get install -y chromium)", file=sys.stderr)
        return 2
    if not args.rrd.is_file():
        print(f"web_load: {args.rrd}: no such file", file=sys.stderr)
        return 2
    shot = args.screenshot or Path(tempfile.gettempdir()) / "web_load.png"
    viewer, page, _grpc = serve_rrd(args.rrd)
    loaded_s: float | None = None
    checks: dict[str, float] = {}
    try:
        with tempfile.TemporaryDirectory() as profile, Chromium(Path(profile)) as cdp:
            t0 = time.monotonic()
            cdp.navigate(page)
            png = b""
            while time.monotonic() - t0 < args.backstop_s:
                png, img = cdp.screenshot()
                checks = overview_checks(img)
                if _operator_view(checks):
                    loaded_s = time.monotonic() - t0
                    break
                time.sleep(0.5)
            shot.write_bytes(png)
    finally:
        os.killpg(viewer.pid, signal.SIGTERM)  # the rerun wrapper and the viewer binary it started
        viewer.communicate(timeout=30)
    print(
        json.dumps(
            {
                "rrd_mb": round(args.rrd.stat().st_size / 1e6, 2),
                "loaded_s": None if loaded_s is None else round(loaded_s, 1),
                "checks": checks,
                "screenshot": str(shot),
                "loadavg": os.getloadavg(),
            }
        )
    )
    return 0 if loaded_s is not None else 1


if __name__ == "__main__":
    raise SystemExit(main())
