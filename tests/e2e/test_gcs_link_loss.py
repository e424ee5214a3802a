"""The Link tab's lost packets against a link with known injected loss.

The real SITL (lockstep) and companion as subprocesses, the GCS session in this process, and
``NetemProxy`` on Cobot 1's link dropping 3 % of what the SITL sends to the companion (only that
way: the companion's TIMESYNC answers go back untouched, so lockstep keeps its pace). Every frame
on that link is Cobot 1's (sysid 1, compid 1); the SITL packs a tick's frames into one datagram,
so a dropped datagram loses ~3 frames, and the truth in frames is the companion's own count of the
gaps in Cobot 1's sequence on that direct link (its stats file), which the GCS, one router further,
must match.

Before the fix the GCS counted every gap in Cobot 1's sequence: the 3 % plus the ~250 TIMESYNCs a
second the companion answers itself in lockstep (and keeps), ~40 % of what Cobot 1 sends. Now the
companion reports what it withheld per source and the GCS subtracts it; the companion's own count
of what it lost on that link (its stats file) agrees too.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from chain import Chain, free_ports

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from sitl_models.netem import Direction, NetemProxy, NetemSettings

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(600)]
DROP_PCT = 3.0
WINDOW_DROPS = 120  # the window of counted traffic: until the proxy dropped this many datagrams


def test_lost_packets_match_the_injected_loss(tmp_path: Path, chain: Chain) -> None:
    session = open_gcs(load_airframe("titan"), GcsOptions(connect="udpin:127.0.0.1:0", cobots=(1, 2)))
    gcs_port = session.link.local_address[1]
    c0, c1 = free_ports(2)
    proxy = NetemProxy(("127.0.0.1", c0), NetemSettings(drop_pct=DROP_PCT, impair_dir="up", seed=7)).start()
    stats_file = tmp_path / "companion_stats.json"
    try:
        chain.companion((c0, c1), gcs_port, args=["--stats", str(stats_file)])
        chain.sitl(api_remote_ports=[proxy.address[1], c1])

        def reported() -> bool:
            comp = session.fleet.companion
            return comp is not None and comp.frames_withheld[0] > 0 and (1, 1) in session.fleet.links

        assert session.wait_until(lambda _f: reported(), 1e9, wall_timeout_s=240.0), (
            "no report from the companion"
        )
        stats = session.fleet.links[(1, 1)]
        with session.locked():
            lost0, gaps0, dropped0 = stats.lost, stats.gaps, proxy.counters[Direction.UP].dropped
            withheld0 = session.fleet.companion.frames_withheld[0]  # type: ignore[union-attr]
        window = lambda _f: proxy.counters[Direction.UP].dropped - dropped0 >= WINDOW_DROPS  # noqa: E731
        assert session.wait_until(window, 1e9, wall_timeout_s=240.0), "the proxy dropped too little"
        with session.locked():
            lost1, gaps1, dropped1 = stats.lost, stats.gaps, proxy.counters[Direction.UP].dropped
            withheld1 = session.fleet.companion.frames_withheld[0]  # type: ignore[union-attr]
            received = stats.received
    finally:
        chain.close()
        proxy.stop()
        session.close()
    lost, gaps, dropped, withheld = lost1 - lost0, gaps1 - gaps0, dropped1 - dropped0, withheld1 - withheld0
    comp_stats = json.loads(stats_file.read_text())
    link0 = comp_stats["controller"]["links"][0]
    assert link0["sysid"] == 1
    print(
        f"injected {dropped} datagrams; frames lost: GCS {lost1} in all ({lost} in the window), companion "
        f"{link0['lost']}; sequence gaps {gaps}, withheld {withheld}, received {received} in the window"
    )
    assert dropped > 50, dropped  # enough traffic to tell
    assert dropped <= lost <= 4 * dropped  # a datagram holds a tick's few frames
    # The companion counts from its start until it stops, the GCS from its first report (2 Hz) to
    # the last reading: each end may differ by what ~0.5 s of loss is.
    assert abs(lost1 - link0["lost"]) <= 0.1 * link0["lost"] + 20, (lost1, link0["lost"])
    assert gaps > lost + 0.5 * withheld  # what the Link tab showed before: mostly TIMESYNC answered
