"""``World.sense`` (compiled, all Cobots at once) reads what ``imu``, ``estimate`` and the flags of
``cobot_state`` read, draw for draw, also across the noise streams' block boundaries."""

from __future__ import annotations

import numpy as np

from companion.airframe import load_airframe
from sitl_models.physics import sense as SN  # noqa: N812
from sitl_models.world import World

CFG = load_airframe("titan")


def test_sense_equals_python_read_outs_draw_for_draw() -> None:
    a, b = World(CFG, cobot_count=3, seed=5), World(CFG, cobot_count=3, seed=5)
    idx = np.array([2, 0, 1], dtype=np.int64)
    out = np.zeros((3, SN.NSENSE))
    rng = np.random.default_rng(1)
    n = CFG.cobot.hover_rotor_speed_rad_s(CFG.world)
    for tick in range(2600):  # > 2048 draws: every stream refills its block once
        for i in range(3):
            cmd = tuple(float(x) for x in n * (1.05 + 0.1 * rng.standard_normal(4)))
            a.set_rotor_speed_cmd(i, cmd)  # type: ignore[arg-type]
            b.set_rotor_speed_cmd(i, cmd)  # type: ignore[arg-type]
        a.step(0.004)
        b.step(0.004)
        if tick % 7 == 3:  # the Python read-outs in between move the same streams
            assert a.imu(1) == b.imu(1)
        b.sense(out, idx)
        for j, i in enumerate(idx):
            imu, est, st = a.imu(int(i)), a.estimate(int(i)), a.cobot_state(int(i))
            r = out[j]
            assert r[SN.SENSE_T] == imu.t_s == est.t_s
            assert tuple(r[SN.SENSE_GYRO : SN.SENSE_GYRO + 3]) == imu.gyro_B_rad_s
            assert tuple(r[SN.SENSE_ACC : SN.SENSE_ACC + 3]) == imu.accel_B_m_s2
            assert tuple(r[SN.SENSE_P : SN.SENSE_P + 3]) == est.p_ned_m
            assert tuple(r[SN.SENSE_V : SN.SENSE_V + 3]) == est.v_ned_m_s
            assert tuple(r[SN.SENSE_Q : SN.SENSE_Q + 4]) == est.q_ned_frd
            flags = (st.on_ground, st.docked, st.dock_pose)
            assert tuple(bool(x) for x in r[SN.SENSE_ON_GROUND : SN.SENSE_DOCK_POSE + 1]) == flags
            assert r[SN.SENSE_BATTERY] == st.battery.remaining_fraction
