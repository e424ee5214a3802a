"""End to end, the companion SIGKILLed mid-roll and started again (issue 11, item 3).

The real SITL (lockstep, free-running in real time while no companion answers) and companion as
subprocesses; ``NetemProxy`` on both Cobot links, with no impairment, as a tap: what each vehicle
sent is decoded from the proxy's trace, so the vehicles' own reports are read even while the
companion is dead. Promised, and checked on vehicle time:

* each vehicle's own motor-command timeout fires SIM_MOTOR_TO after the last command it was sent
  (the command's stamp: the vehicle time of the IMU sample it answered): each says "Motor command
  timeout ... docked: braking the roll with own rotors", brakes the pair to rest (its dock brake,
  ``tests/e2e/test_fault_brake.py`` measures the stop) and then, at rest on flat ground, stops its
  rotors: its ACTUATOR_OUTPUT_STATUS falls below 1 rad/s on every rotor;
* a companion started again on the same ports, the SITL untouched, learns the pair's real
  configuration from the vehicles: DOCKED ("found docked"), with the same top and base, never
  DOCKING or UNDOCKING, the Cobots docked throughout;
* the roll is resumed from the GCS: ROLL_DISTANCE is accepted and the pair rolls the distance.
"""

from __future__ import annotations

import math
from typing import Any

import pytest
from pair_rig import COMPANION, PairRig

from companion.pair.state import PairConfig
from mavlink_dialect import loader
from mavlink_dialect.generated import shapeshifter as d
from sitl_models.netem import NetemSettings

pytestmark = [pytest.mark.sitl, pytest.mark.slow, pytest.mark.timeout(900)]


def _vehicle_reports(rig: PairRig, index: int, after_s: float) -> tuple[float, float | None, float | None]:
    """From what Cobot ``index`` sent through its proxy: the newest IMU time that arrived before
    ``after_s`` (proxy clock), the vehicle time of its motor-command timeout after that, and of
    its first ACTUATOR_OUTPUT_STATUS after the timeout with every rotor below 1 rad/s."""
    t_imu = t_before = -math.inf
    t_timeout: float | None = None
    t_still: float | None = None
    for arrived_s, m in rig.tapped[index]:
        kind = m.get_type()
        if kind == "HIGHRES_IMU":
            t_imu = m.time_usec * 1e-6
            if arrived_s < after_s:
                t_before = t_imu
        elif arrived_s < after_s:
            continue
        elif kind == "STATUSTEXT" and "Motor command timeout" in str(m.text) and t_timeout is None:
            t_timeout = t_imu
        elif kind == "ACTUATOR_OUTPUT_STATUS" and t_timeout is not None and t_still is None:
            t_still = m.time_usec * 1e-6 if max(m.actuator[:4]) < 1.0 else None
    return t_before, t_timeout, t_still


def test_a_killed_companion_stops_the_rotors_and_a_new_one_adopts_the_pair_and_rolls_on(
    tmp_path: Any,
) -> None:
    rig = PairRig(tmp_path, netem={0: NetemSettings(), 1: NetemSettings()}, sitl_args=["--speed", "1"])
    configs: list[tuple[int, int]] = []  # (companion run, configuration) as heard
    docked: list[tuple[int, int]] = []  # (sysid, docked) from SHAPESHIFTER_DOCK_STATUS after the kill
    watching = [False]

    def record(m: Any) -> None:
        t = m.get_type()
        if t == "SHAPESHIFTER_CONFIGURATION" and m.get_srcSystem() == COMPANION:
            configs.append((rig.companion_runs, int(m.configuration)))
        elif t == "SHAPESHIFTER_DOCK_STATUS" and watching[0]:
            docked.append((m.get_srcSystem(), int(m.docked)))

    rig.hooks.append(record)
    try:
        rig.wait_ready()
        rig.dock()
        rig.roll(50.0, 1.5)
        t_rolling = rig.t_vehicle_s
        rig.wait(lambda: rig.t_vehicle_s > t_rolling + 2.0, 10, "2 s of rolling")
        rolled_before = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance
        assert rig.config() == PairConfig.ROLLING

        # SIGKILL the companion mid-roll; each vehicle brakes the pair on its own timeout, then
        # stops its rotors at rest.
        killed_at = rig.proxies[0].now_s()
        rig.start_tap(killed_at - 1.0)
        rig.kill_companion()
        watching[0] = True
        for index in (0, 1):
            rig.wait(lambda i=index: _vehicle_reports(rig, i, killed_at)[2] is not None, 1e6,
                     f"Cobot {index + 1}'s rotors stopped", wall_s=60)  # fmt: skip
        figures = []
        for index in (0, 1):
            t_kill, t_timeout, t_still = _vehicle_reports(rig, index, killed_at)
            assert t_timeout is not None
            assert t_still is not None
            # SIM_MOTOR_TO (0.1 s) after the last command the vehicle got, stamped with the vehicle
            # time of the IMU sample it answered: never early (less the 4 ms IMU period the
            # timeout's time is read from), late by the command's latency only.
            t_command = max(m.time_usec for _, m in rig.commanded[index]) * 1e-6
            figures.append((t_timeout - t_command, t_timeout - t_kill, t_still - t_kill))
            assert 0.09 < t_timeout - t_command <= 0.3, (index, t_command, t_timeout)
            # The companion's last command answered an IMU sample at most the loop's lateness
            # before the kill.
            assert 0.0 < t_timeout - t_kill <= 0.5, (index, t_kill, t_timeout)
            # the brake from 1.5 rad/s at 2 rad/s^2, the 0.5 s rest, sampled at 10 Hz
            assert t_still - t_timeout <= 3.0, (index, t_timeout, t_still)
        said = ", ".join(f"{a:.3f} s, {b:.3f} s, {c:.3f} s" for a, b, c in figures)
        print(
            "kill: motor-command timeout after the last command and after the kill, rotors "
            f"< 1 rad/s after braking (Cobot 1, Cobot 2): {said}"
        )

        # A new companion on the same ports (the SITL untouched) adopts the docked pair.
        sitl_pid = rig.sitl.proc.pid if rig.sitl.proc else None
        texts_before = len(rig.texts)
        for key in [k for k in rig.last if k[0] == COMPANION or k[1] == "BATTERY_STATUS"]:
            del rig.last[key]
        rig.start_companion()
        t_restart = rig.t_vehicle_s
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 30, "the new companion DOCKED")
        adopted_s = rig.t_vehicle_s - t_restart
        assert rig.said(COMPANION, "found docked (both Cobots report docked)", texts_before)
        conf = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")]
        assert (conf.top_sysid, conf.base_sysid) == (1, 2)
        seen = [c for run, c in configs if run == 2]
        assert set(seen) <= {PairConfig.SINGLE_FLIGHT, PairConfig.DOCKED}, seen
        assert all(flag == 1 for _, flag in docked), docked  # docked throughout
        assert {s for s, _ in docked} == {1, 2}

        # The roll resumed from the GCS, once the new companion has heard both batteries (1 Hz):
        # before that it refuses with the reason ("battery of Cobot 1 not reported yet").
        rig.wait(lambda: (1, "BATTERY_STATUS") in rig.last and (2, "BATTERY_STATUS") in rig.last, 5,
                 "both batteries through the new companion")  # fmt: skip
        # At rest first (the pair coasted while no companion ran; the new one holds it still).
        rig.wait(lambda: abs(rig.last[(1, "HIGHRES_IMU")].ygyro) < 0.02, 30, "the pair at rest")
        rig.pump(0.3)
        start = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance  # since adopted
        x0, y0 = rig.axis_xy()
        rig.roll(2.0, 1.5)
        rig.wait(lambda: rig.config() == PairConfig.DOCKED, 40, "the 2 m roll done")
        rig.pump(0.3)
        x1, y1 = rig.axis_xy()
        truth = math.hypot(x1 - x0, y1 - y0)
        rolled = rig.last[(COMPANION, "SHAPESHIFTER_CONFIGURATION")].rolled_distance - start
        print(f"kill: adopted DOCKED {adopted_s:.2f} s (vehicle) after the restart; rolled {truth:.3f} m "
              f"(companion {rolled:.3f} m; {rolled_before:.2f} m before the kill)")  # fmt: skip
        assert rig.ack(COMPANION, loader.CMD_ROLL_DISTANCE) == d.MAV_RESULT_ACCEPTED
        assert rolled == pytest.approx(2.0, rel=0.05)
        assert truth == pytest.approx(2.0, rel=0.1)
        assert rig.sitl.child is not None
        assert rig.sitl.child.running()
        assert rig.sitl.child.pid == sitl_pid
    finally:
        rig.close()
