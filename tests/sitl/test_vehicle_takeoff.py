"""PX4's take-off through the vehicle face on the real physics (arm and NAV_TAKEOFF over UDP, as
the GCS sends them): idle for COM_SPOOLUP_TIME, a thrust ramp that lifts the Cobot off without
wasting energy on the ground, a climb at MPC_TKO_SPEED, and MIS_TAKEOFF_ALT reached without
overshoot. Both propeller sets, and the demo's spot on the sotra-flank slope."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest
from test_vehicle_link import Rig, make_rig

from companion.airframe import load_airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.physics.power import hover_power_W
from sitl_models.terrain import terrain_by_name

CFG = load_airframe("titan")
NAN = math.nan
ALT_M = 3.0  # the demo's take-off height


def _hover_power_W() -> float:
    """Electrical hover power of one Cobot from the paper's power model (4 rotors, m g / 4 each)."""
    c, w = CFG.cobot, CFG.world
    f = c.mass_kg * w.gravity_m_s2 / 4.0
    return 4.0 * hover_power_W(f, w.air_density_kg_m3, c.disc_area_m2) / c.efficiency.total


@dataclass(frozen=True)
class Sample:
    t_s: float  # since the take-off command
    height_m: float  # above the start
    climb_m_s: float
    power_W: float
    energy_J: float  # since the take-off command
    on_ground: bool
    max_rotor_rad_s: float
    tilt_deg: float


def _fly_takeoff(index: int, terrain: str, arm_lead_s: float, seconds: float) -> tuple[Rig, list[Sample]]:
    """Arm Cobot ``index``, ``arm_lead_s`` later command NAV_TAKEOFF (MIS_TAKEOFF_ALT = 3 m), then
    record its physics state every 4 ms tick for ``seconds``. Samples before the command have t < 0."""
    rig = make_rig(terrain=terrain_by_name(terrain))
    c, v, w = rig.api[index], rig.vehicles[index], rig.world
    v.params.set("MIS_TAKEOFF_ALT", ALT_M)
    start = w.cobot_state(index)
    assert start.on_ground
    samples: list[Sample] = []

    def record(t0: float, e0: float) -> None:
        st = w.cobot_state(index)
        _, qx, qy, _ = st.q_ned_frd
        cos_tilt = 1.0 - 2.0 * (qx * qx + qy * qy)
        samples.append(
            Sample(
                w.t_s - t0, start.p_ned_m[2] - st.p_ned_m[2], -st.v_ned_m_s[2], st.battery.power_W,
                st.battery.energy_used_J - e0, st.on_ground, max(st.rotor_speed_rad_s),
                math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt)))),
            )
        )  # fmt: skip

    def run(s: float, t0: float, e0: float) -> None:
        for k in range(round(s / rig.loop.opt.tick_s)):
            rig.loop.poll(0.0)
            rig.loop.tick()
            record(t0, e0)
            if k % 10 == 9:
                for cl in rig.api:
                    cl.drain()

    assert rig.command(c, mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1, target=index + 1).result == 0
    t_arm = w.t_s
    run(arm_lead_s, t_arm + arm_lead_s, start.battery.energy_used_J)
    ack = rig.command(c, mavlink.MAV_CMD_NAV_TAKEOFF, *([NAN] * 7), target=index + 1)
    assert ack.result == mavlink.MAV_RESULT_ACCEPTED
    run(seconds, w.t_s, w.cobot_state(index).battery.energy_used_J)
    return rig, samples


def _close(rig: Rig) -> None:
    for v in rig.vehicles:
        for lk in v.links:
            lk.close()
    for cl in (*rig.api, *rig.gcs):
        cl.sock.close()


@pytest.mark.parametrize(
    ("index", "terrain", "arm_lead_s"),
    [(0, "flat", 0.0), (1, "flat", 0.0), (1, "sotra-flank", 1.5)],
    ids=["top-flat-at-once", "base-flat-at-once", "base-sotra-flank-armed-first"],
)
def test_takeoff_spools_up_ramps_climbs_at_tko_speed_and_settles(
    index: int, terrain: str, arm_lead_s: float
) -> None:
    rig, samples = _fly_takeoff(index, terrain, arm_lead_s, 9.0)
    try:
        v = rig.vehicles[index]
        p = v.params.get
        spool, ramp_t, v_tko = p("COM_SPOOLUP_TIME"), p("MPC_TKO_RAMP_T"), p("MPC_TKO_SPEED")
        idle = v.gains.idle_speed_rad_s
        p_hover = _hover_power_W()
        # 1. spool-up: COM_SPOOLUP_TIME after arming the rotors idle (never faster), on the ground
        t_ready = max(0.0, spool - arm_lead_s)  # since the command
        spooling = [s for s in samples if s.t_s < t_ready - 0.01]
        assert all(s.on_ground and s.max_rotor_rad_s <= 1.01 * idle for s in spooling)
        idling = [s for s in samples if -arm_lead_s + 0.3 < s.t_s < t_ready - 0.01]
        assert all(s.max_rotor_rad_s == pytest.approx(idle, rel=0.01) for s in idling)
        # 2. the ramp lifts it off soon after the thrust passes the weight, without a power peak on
        #    the ground: every joule spent there is below hover power (before: up to 58 W, ~19x hover,
        #    for ~1 s, 25-45 J)
        lift = next(s for s in samples if s.t_s >= 0.0 and not s.on_ground)
        assert t_ready < lift.t_s < t_ready + 0.3 * ramp_t
        ground = [s for s in samples if 0.0 <= s.t_s < lift.t_s]
        assert max(s.power_W for s in ground) < 1.5 * p_hover
        assert lift.energy_J < p_hover * lift.t_s
        # 3. the climb: at the take-off speed, never faster (before: 1.7 m/s for 1.5), and level
        climb = [s for s in samples if s.t_s > lift.t_s]
        assert max(s.climb_m_s for s in climb) <= 1.02 * v_tko
        assert max(s.climb_m_s for s in climb) >= 0.95 * v_tko
        assert max(s.tilt_deg for s in climb) < 3.0
        # 4. MIS_TAKEOFF_ALT without overshoot (before: 3.17-3.20 m for 3 m), held there
        assert max(s.height_m for s in climb) <= 1.05 * ALT_M
        settled = next(s for s in climb if abs(s.height_m - ALT_M) < 0.05 and abs(s.climb_m_s) < 0.05)
        after = [s for s in climb if settled.t_s <= s.t_s <= settled.t_s + 2.0]
        assert after[-1].t_s > settled.t_s + 1.9
        assert all(abs(s.height_m - ALT_M) < 0.06 for s in after)
        assert v.commander.mode.name == "HOLD"  # "Takeoff complete"
        # 5. energy per take-off, command to settled, against m g h + hover power x that time. The
        #    margin 2.5 is Titan's air: climbing at 1.5 m/s the Cobot meets about twice its weight in
        #    drag (0.5 C_d rho 2l w v^2), so the rotors push ~3 weights at 1.5 m/s inflow, ~7x hover
        #    power, for the second or so at full speed (measured: 2.15 for 3 m, 1.6 for 2.5 m).
        m_g_h = CFG.cobot.mass_kg * CFG.world.gravity_m_s2 * ALT_M
        reference = m_g_h + p_hover * settled.t_s
        assert settled.energy_J < 2.5 * reference, (settled.energy_J, reference)
        assert rig.world.counters["touchdowns"] == 0
        assert rig.world.counters["hard_landings"] == 0
    finally:
        _close(rig)
