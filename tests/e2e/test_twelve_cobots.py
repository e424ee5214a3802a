"""Twelve Cobots (issue 13 item 3): `shapeshifter sitl --cobots 12` numbers its vehicles as PX4 SITL
numbers its instances (instance N: sysid N+1, API link to UDP 14540+N, GCS link bound to 18570+N),
and the GCS flies all twelve in formation: arm, take off to 3 m, then each to its slot 5 m north
keeping the line, on vehicle time at twice real time."""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import pytest
from chain import Chain, free_ports

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.fleet.fleet import Fleet
from sitl_models.cli import add_arguments, port_list

pytestmark = [pytest.mark.sitl, pytest.mark.slow]
CFG = load_airframe("titan")
N = 12
ALT_M = 3.0
NORTH_M = 5.0


def test_default_ports_are_px4_sitl_instances() -> None:
    """Without explicit port lists a 12-Cobot SITL binds and sends as 12 PX4 SITL instances (the
    numbering only: a test never binds the fixed ports)."""
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    a = parser.parse_args(["--cobots", str(N)])
    assert port_list(a.api_bind_ports, a.api_bind_base, N, "api") == [14580 + k for k in range(N)]
    assert port_list(a.api_remote_ports, a.api_remote_base, N, "api") == [14540 + k for k in range(N)]
    assert port_list(a.gcs_bind_ports, a.gcs_bind_base, N, "gcs") == [18570 + k for k in range(N)]
    assert a.gcs_remote_port == 14550


def test_twelve_cobots_fly_in_formation(tmp_path: Path, chain: Chain) -> None:
    session = open_gcs(CFG, GcsOptions(connect="udpin:127.0.0.1:0", tlog=tmp_path / "twelve.tlog"))
    api_remote = free_ports(N)
    sysids = tuple(range(1, N + 1))
    try:
        sitl = chain.sitl(N, lockstep=False, speed=2.0, api_remote_ports=api_remote,
                          gcs_remote_port=session.link.local_address[1])  # fmt: skip
        ready = sitl.ready
        assert [c["sysid"] for c in ready["cobots"]] == list(sysids)  # instance N: sysid N + 1
        assert [c["api_remote"] for c in ready["cobots"]] == api_remote
        assert session.wait_for_cobots(sysids, timeout_s=120.0)
        assert session.wait_until(lambda f: all(f.cobot(s).t_vehicle_s > 1.0 for s in sysids), 10.0,
                                  wall_timeout_s=120.0)  # fmt: skip
        for s in sysids:
            for _ in range(5):
                if session.command("arm", s).accepted:
                    break
                time.sleep(0.5)
            assert session.command("takeoff", s, alt_m=ALT_M).accepted, s
        assert session.wait_until(lambda f: all(f.cobot(s).altitude_m > ALT_M - 0.3 for s in sysids), 60.0)
        start = {s: session.fleet.cobot(s).p_world_ned_m for s in sysids}
        slots = {s: (start[s][0] + NORTH_M, start[s][1], -ALT_M) for s in sysids}
        for s in sysids:
            assert session.command("goto", s, *slots[s]).accepted, s

        def in_formation(f: Fleet) -> bool:
            for s in sysids:
                t = f.cobot(s)
                n, e, d = t.p_world_ned_m
                x, y, z = slots[s]
                if abs(n - x) > 0.3 or abs(e - y) > 0.3 or abs(d - z) > 0.3 or t.speed_m_s > 0.2:
                    return False
            return True

        assert session.wait_until(in_formation, 60.0, wall_timeout_s=600.0), {
            s: session.fleet.cobot(s).p_world_ned_m for s in sysids
        }
        with session.locked():
            east = [session.fleet.cobot(s).p_world_ned_m[1] for s in sysids]
            assert all(t.mode == "AUTO.LOITER" for t in (session.fleet.cobot(s) for s in sysids))
        gaps = [b - a for a, b in itertools.pairwise(east)]
        assert all(abs(g - (start[s + 1][1] - start[s][1])) < 0.5 for g, s in zip(gaps, sysids, strict=False))
    finally:
        chain.close()
        session.close()
