"""End to end, the GCS link lost during docking and during undocking (issue 11, item 3).

The real SITL (lockstep) and companion as subprocesses; ``NetemProxy`` between the companion's GCS
link and the GCS in the test, cut both ways right after the companion accepted the request and
said DOCKING (UNDOCKING). The vehicles are watched on the SITL's own GCS link meanwhile, which the
cut does not touch. Promised (docs/companion.md, "A GCS that disappears"): docking and undocking
go on to their end or their step timeouts without the GCS. Checked: the vehicles end docked
(undocked, the top flying and the base back on its feet) during the cut, and when the link comes
back the companion reports DOCKED (SINGLE_FLIGHT).
"""

from __future__ import annotations

from typing import Any

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.netem import Direction, NetemSettings

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]


def test_docking_and_undocking_finish_on_their_own_while_the_gcs_link_is_cut(tmp_path: Any) -> None:
    rig = PairRig(tmp_path, gcs_netem=NetemSettings(), watch_sitl_gcs=True)
    seen: dict[tuple[int, str], Any] = {}  # the vehicles' own GCS link (not through the companion)
    rig.watch_hooks.append(lambda m: seen.__setitem__((m.get_srcSystem(), m.get_type()), m))

    def dock_status(sysid: int, field: str) -> int | None:
        m = seen.get((sysid, "SHAPESHIFTER_DOCK_STATUS"))
        return None if m is None else int(getattr(m, field))

    def top_alt_m() -> float:
        m = seen.get((1, "LOCAL_POSITION_NED"))
        return -float(m.z) if m is not None else 0.0

    gp = rig.gcs_proxy
    assert gp is not None
    try:
        rig.wait_ready()
        rig.command(1, 1, d.MAV_CMD_COMPONENT_ARM_DISARM, 1)
        rig.command(
            1, 1, d.MAV_CMD_NAV_TAKEOFF, 0, 0, 0, float("nan"), float("nan"), float("nan"), float("nan")
        )
        rig.wait(lambda: rig.alt_m(1) > 2.0, 30, "top airborne")

        # Docking: accepted, then the GCS link is lost.
        result = rig.command_acked(COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.DOCKED, 2, 1, 1)
        assert result == d.MAV_RESULT_ACCEPTED, rig.texts[-5:]
        rig.wait(lambda: rig.config() == PairConfig.DOCKING, 5, "DOCKING")
        gp.cut(3600.0, "both")
        t_cut = rig.t_vehicle_s
        rig.wait(lambda: dock_status(1, "docked") == 1 and dock_status(2, "docked") == 1, 120,
                 "both docked (on the vehicles' own link)")  # fmt: skip
        t_docked = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t_docked + 2.0, 10, "2 s more")
        cut_up = gp.counters[Direction.UP].cut
        assert gp.restore() == 1
        del rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")]
        rig.wait(lambda: rig.config() is not None, 5, "the companion heard again")
        assert rig.config() == PairConfig.DOCKED
        print(
            f"gcs link: docking finished {t_docked - t_cut:.1f} s into the cut ({cut_up} datagrams lost up)"
        )
        assert cut_up > 0

        # Undocking: accepted, then the GCS link is lost again.
        result = rig.command_acked(COMPANION, loader.CMD_SET_CONFIGURATION, PairConfig.SINGLE_FLIGHT)
        assert result == d.MAV_RESULT_ACCEPTED, rig.texts[-5:]
        rig.wait(lambda: rig.config() == PairConfig.UNDOCKING, 5, "UNDOCKING")
        gp.cut(3600.0, "both")
        t_cut = rig.t_vehicle_s
        rig.wait(lambda: dock_status(1, "docked") == 0 and dock_status(2, "docked") == 0, 90, "both undocked")
        rig.wait(lambda: top_alt_m() > 1.5 and dock_status(2, "dock_pose") == 0, 90,
                 "the top climbing, the base back on its feet")  # fmt: skip
        t_free = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t_free + 2.0, 10, "2 s more")
        cut_up = gp.counters[Direction.UP].cut - cut_up
        assert gp.restore() == 1
        del rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")]
        rig.wait(lambda: rig.config() is not None, 5, "the companion heard again")
        assert rig.config() == PairConfig.SINGLE_FLIGHT
        assert seen[(1, "HEARTBEAT")].base_mode & d.MAV_MODE_FLAG_SAFETY_ARMED  # the top flies on
        print(
            f"gcs link: undocking finished {t_free - t_cut:.1f} s into the cut ({cut_up} datagrams lost up)"
        )
        assert cut_up > 0
    finally:
        rig.close()
