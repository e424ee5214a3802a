"""The layout as the recording carries it (``gcs/viz/layout.py``, ``blueprint.py``), read back
from the ``.rrd`` the GCS wrote: rerun's reader for the views of each blueprint store, and
``rerun rrd print`` for the activation commands (make_active / make_default) in the file's order.

A Cobot heard after the start must not re-activate the layout (that resets the cameras the
operator moved): its panels go into a default blueprint only, the operator is told, and the
layout with them becomes active once, as the recording closes. Legends: none in a plot of one
series (its title names it with its unit), the top left corner in the others."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, new_recorder
from gcs.viz.readback import blueprint_views, read_recording
from mavlink_dialect import px4_modes
from mavlink_dialect.loader import new_codec

CFG = load_airframe("titan")
RERUN = Path(sys.executable).parent / "rerun"
LOITER = px4_modes.custom_mode(px4_modes.MAIN_AUTO, px4_modes.SUB_AUTO_LOITER)
ONE_SERIES = ("battery [%]", "battery [V]", "altitude [m]", "speed [m/s]", "mission item")


def activations(rrd: Path) -> list[tuple[str, bool, bool]]:
    """(blueprint id, make_active, make_default) of each BlueprintActivationCommand in the file,
    in the order they were sent."""
    cmd = [str(RERUN), "rrd", "print", str(rrd)]
    out = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    found = re.findall(
        r'BlueprintActivationCommand\(StoreId\(Blueprint, "[^"]*", "([^"]+)"\), '
        r"make_active: (\w+), make_default: (\w+)\)",
        out.stdout,
    )
    return [(i, a == "true", b == "true") for i, a, b in found]


def _record(path: Path, sysids: tuple[int, ...]) -> None:
    """A file recording made for Cobots 1 and 2 (compacted on close, as the GCS does); the
    Cobots ``sysids`` send a heartbeat and a position each second for 3 s."""
    recorder = new_recorder(CFG, GcsOptions(save_rrd=path, cobots=(1, 2), tlog=None))
    parser: Any = new_codec(255, 190)
    codecs = {s: new_codec(s, 1) for s in sysids}
    for k in range(4):
        for s, c in codecs.items():
            for msg in (
                c.heartbeat_encode(2, 12, 0, LOITER, 4),
                c.local_position_ned_encode(1000 * k + 1, 0.0, float(s), -2.0, 0.0, 0.0, 0.0),
            ):
                recorder.handle(parser.decode(bytearray(msg.pack(c))), 100.0 + k)
    recorder.close()


def test_a_late_cobot_gets_a_default_layout_and_the_active_one_once(tmp_path: Path) -> None:
    rrd = tmp_path / "late.rrd"
    _record(rrd, (1, 2, 3))
    views = blueprint_views(rrd)
    sent = activations(rrd)
    assert len(views) == len(sent) == 3
    stores = [views[i] for i, _a, _d in sent]
    assert "Cobot 3" not in stores[0]  # as the recording opened
    assert all("Cobot 3" in s for s in stores[1:])  # the default for Cobot 3, then the last one
    assert "Cobot 3: battery [%]" in stores[2]
    # opened: the default (a viewer takes it as active when it has none); Cobot 3: default
    # only, the operator's layout kept; closing: active, so the file opens with Cobot 3
    assert [(a, d) for _i, a, d in sent] == [(False, True), (False, True), (True, True)]
    told = [(lv, t) for _t, lv, t in read_recording(rrd).events() if "default layout" in t]
    assert told == [
        (
            "INFO",
            "[3] link: its panels are in the viewer's default layout (rerun: 'Reset to default "
            "blueprint' shows them; the layout in use is kept as it is; gcs --cobots lays them "
            "out at start)",
        )
    ]


def test_the_layout_goes_out_once_for_the_cobots_it_was_made_for(tmp_path: Path) -> None:
    rrd = tmp_path / "two.rrd"
    _record(rrd, (1, 2))
    assert len(blueprint_views(rrd)) == 1
    assert [(a, d) for _i, a, d in activations(rrd)] == [(False, True)]


@pytest.mark.parametrize("sysid", [1, 2])
def test_legends_only_where_several_series_share_a_plot(tmp_path: Path, sysid: int) -> None:
    rrd = tmp_path / "legends.rrd"
    _record(rrd, (1, 2))
    (views,) = blueprint_views(rrd).values()
    plots = {n: v for n, v in views.items() if v.kind == "TimeSeries"}
    mine = {n: v for n, v in plots.items() if n.startswith(f"Cobot {sysid}: ")}
    for title in ONE_SERIES:
        v = mine[f"Cobot {sysid}: {title}"]
        assert v.legend_visible is False, v
    assert plots["Pair: rolled distance since docking [m]"].legend_visible is False
    several = [v for v in plots.values() if v.legend_visible is not False]
    assert len(several) >= 12  # rates, gyro, motors, power, energy per Cobot; link; pair rate
    for v in several:
        assert v.legend_visible is None, v
        assert v.legend_corner == 1, v  # Corner2D LeftTop
