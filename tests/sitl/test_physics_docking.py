"""Dock pose, docking within/outside the funnels' tolerance, PEM holding, undocking, refusals."""

from __future__ import annotations

import math

import pytest

from companion.airframe import load_airframe
from sitl_models.physics.pack import face_offset_m
from sitl_models.terrain import SlopeTerrain
from sitl_models.world import World
from sitl_models.world_api import DockPhase

CFG = load_airframe("titan")
N_HOVER = CFG.cobot.hover_rotor_speed_rad_s(CFG.world)
L_SHELL = CFG.pair.cylinder_radius_m
FACE = face_offset_m(CFG)


def _phase(w: World) -> DockPhase:
    return w.phase


def _z_axis_ned(q: tuple[float, float, float, float]) -> tuple[float, float, float]:
    w, x, y, z = q
    return 2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)


def _base_in_dock_pose(
    top_offset_north_m: float = 0.0, top_offset_east_m: float = 0.0, top_yaw_deg: float = 0.0
) -> World:
    """Base (index 1) at (0, 1) turned onto its shell; the top hovering 0.5 m above, offset as given."""
    w = World(
        CFG,
        initial_positions_ned_m=[(top_offset_north_m, 1.0 + top_offset_east_m, -0.8), (0.0, 1.0, 0.0)],
        initial_yaw_rad=[math.radians(top_yaw_deg), 0.0],
        initial_rotor_speed_rad_s=[(N_HOVER,) * 4],
    )
    assert w.set_dock_pose(1, True) is None
    w.step(2.0)
    assert w.cobot_state(1).dock_pose
    return w


def _descend(w: World, seconds: float = 15.0) -> None:
    for _ in range(int(seconds / 0.01)):
        w.set_rotor_speed_cmd(0, (0.97 * N_HOVER,) * 4)
        w.step(0.01)
        if w.cobot_state(0).on_ground:
            return


def test_dock_pose_turns_the_landed_base_onto_its_shell() -> None:
    w = World(CFG)
    q0 = w.cobot_state(1).q_ned_frd
    assert w.set_dock_pose(1, True) is None
    w.step(0.75)
    mid = w.cobot_state(1)
    assert not mid.dock_pose
    assert mid.omega_B_rad_s[0] > 1.0  # turning about its x axis
    w.step(1.0)
    s = w.cobot_state(1)
    assert s.dock_pose
    assert s.on_ground
    assert _z_axis_ned(s.q_ned_frd) == pytest.approx((0.0, 0.0, -1.0), abs=1e-12)  # z_B up: props down
    assert s.p_ned_m[2] == pytest.approx(-(L_SHELL - FACE), abs=1e-12)  # lying on the shell
    assert s.height_above_ground_m == pytest.approx(0.0, abs=1e-12)
    assert w.dock_status(1).dock_pose
    # and back onto its feet
    assert w.set_dock_pose(1, False) is None
    w.step(2.0)
    s = w.cobot_state(1)
    assert not s.dock_pose
    assert s.q_ned_frd == pytest.approx(q0, abs=1e-12)
    assert s.p_ned_m[2] == pytest.approx(-FACE, abs=1e-12)


@pytest.mark.parametrize("slope_deg", [0.3, 3.0])
def test_dock_pose_turns_the_base_in_place_on_a_slope(slope_deg: float) -> None:
    """The turn moves the base along the ground's normal only: onto its shell and back, three
    times, on a slope it stays where it was (the turn once walked it downhill by its CoM height
    times the normal's tilt every physics step: 0.78 m a turn on the demo's 0.3 deg flank)."""
    w = World(CFG, terrain=SlopeTerrain(slope_deg))
    n0, e0, _ = w.cobot_state(1).p_ned_m
    for _ in range(3):
        for pose in (True, False):
            assert w.set_dock_pose(1, pose) is None
            w.step(0.75)
            mid = w.cobot_state(1).p_ned_m
            assert math.hypot(mid[0] - n0, mid[1] - e0) < 0.02  # the CoM swings along the normal only
            w.step(1.0)
            s = w.cobot_state(1)
            assert s.dock_pose is pose
            assert s.height_above_ground_m == pytest.approx(0.0, abs=1e-9)
    n1, e1, _ = w.cobot_state(1).p_ned_m
    assert math.hypot(n1 - n0, e1 - e0) < 1e-6


def test_dock_pose_refusals() -> None:
    w = World(CFG, initial_positions_ned_m=[(0.0, 0.0, 0.0), (0.0, 1.0, -3.0)])
    r = w.set_dock_pose(0, True)
    assert r is not None
    assert "not the base" in r.reason
    r = w.set_dock_pose(1, True)
    assert r is not None
    assert "airborne" in r.reason
    w2 = World(CFG)
    w2.set_rotor_speed_cmd(1, (0.5 * N_HOVER,) * 4)
    w2.step(0.5)
    r = w2.set_dock_pose(1, True)
    assert r is not None
    assert "stop the motors" in r.reason
    w3 = World(CFG)
    assert w3.set_dock_pose(1, True) is None
    r = w3.set_dock_pose(1, False)
    assert r is not None
    assert "already turning" in r.reason


def test_docking_within_tolerance_latches_into_one_rigid_pair() -> None:
    w = _base_in_dock_pose(top_offset_north_m=0.02, top_offset_east_m=-0.015, top_yaw_deg=6.0)
    assert _phase(w) == DockPhase.APART
    _descend(w)
    assert _phase(w) == DockPhase.DOCKED
    assert w.counters["latches"] == 1
    top, base = w.cobot_state(0), w.cobot_state(1)
    assert top.docked
    assert base.docked
    assert top.partner_index == 1
    assert base.partner_index == 0
    # the funnels centred the top: exactly above the base's face, upright, aligned with x_P
    assert top.p_ned_m == pytest.approx((0.0, 1.0, -(L_SHELL + FACE)), abs=1e-12)
    assert _z_axis_ned(top.q_ned_frd) == pytest.approx((0.0, 0.0, 1.0), abs=1e-12)
    assert top.q_ned_frd == pytest.approx((1.0, 0.0, 0.0, 0.0), abs=1e-12)
    st = w.dock_status(0)
    assert st.docked
    assert all(side.engaged and side.contact for side in st.sides)
    assert sum(side.holding_force_N for side in st.sides) == pytest.approx(
        CFG.cobot.pem.count * CFG.cobot.pem.holding_force_each_N
    )
    # engaged PEMs hold the pair together even at full thrust of the top
    w.set_rotor_speed_cmd(0, (1e9,) * 4)
    w.step(1.0)
    assert _phase(w) == DockPhase.DOCKED


@pytest.mark.parametrize(
    ("north", "east", "yaw"),
    [(0.045, 0.0, 0.0), (0.0, -0.04, 0.0), (0.0, 0.0, 15.0)],
)
def test_docking_outside_tolerance_does_not_latch(north: float, east: float, yaw: float) -> None:
    w = _base_in_dock_pose(north, east, yaw)
    _descend(w)
    assert _phase(w) == DockPhase.APART
    assert w.counters["latches"] == 0
    assert w.counters["rejected_latches"] == 1
    top = w.cobot_state(0)
    assert top.on_ground
    assert not top.docked
    assert top.p_ned_m[2] == pytest.approx(-(L_SHELL + FACE), abs=1e-12)
    assert w.dock_status(0).sides[0].contact
    # it can take off again
    w.set_rotor_speed_cmd(0, (1.2 * N_HOVER,) * 4)
    w.step(1.0)
    assert not w.cobot_state(0).on_ground


def test_released_pems_do_not_latch_until_engaged() -> None:
    w = _base_in_dock_pose(0.01, 0.0, 0.0)
    assert w.set_pem(0, False) is None
    _descend(w)
    assert _phase(w) == DockPhase.APART
    assert w.cobot_state(0).on_ground
    w.set_rotor_speed_cmd(0, (0.0,) * 4)
    assert w.set_pem(0, True) is None
    w.step(0.01)
    assert _phase(w) == DockPhase.DOCKED


def test_undock_when_pems_released_and_the_top_lifts_off() -> None:
    w = World(CFG, start_docked=True)
    assert _phase(w) == DockPhase.DOCKED
    w.set_rotor_speed_cmd(0, (0.9 * N_HOVER,) * 4)
    assert w.set_pem(1, False) is None  # either Cobot's PEMs release the interface
    w.step(1.0)
    assert _phase(w) == DockPhase.DOCKED  # less thrust than its weight: it stays on the base
    w.set_rotor_speed_cmd(0, (1.3 * N_HOVER,) * 4)
    w.step(1.0)
    assert _phase(w) == DockPhase.APART
    assert w.counters["splits"] == 1
    top, base = w.cobot_state(0), w.cobot_state(1)
    assert not top.docked
    assert not top.on_ground
    assert top.v_ned_m_s[2] < -0.1
    assert base.dock_pose
    assert base.on_ground
    assert not base.docked
    assert base.p_ned_m[2] == pytest.approx(-(L_SHELL - FACE), abs=1e-12)


def test_undock_refused_while_rolling() -> None:
    w = World(CFG, start_docked=True, initial_pair_roll_rate_rad_s=1.0)
    r = w.set_pem(0, False)
    assert r is not None
    assert "rolling" in r.reason
    assert "stop first" in r.reason
    assert w.dock_status(0).sides[0].engaged  # nothing changed
    w.step(0.2)
    assert _phase(w) == DockPhase.DOCKED


def test_undock_refused_unless_the_top_is_up() -> None:
    cfg = load_airframe("titan", ["cobot.drag_coefficient=0.0"])
    m, l, jy = cfg.pair_mass_kg(), cfg.pair.cylinder_radius_m, cfg.pair_inertia_kg_m2()[1]
    decel = cfg.pair.rolling_resistance * m * cfg.world.gravity_m_s2 * l / (jy + m * l * l)
    w0 = math.sqrt(2.0 * decel * math.pi)  # stops after half a turn: the top Cobot underneath
    w = World(cfg, start_docked=True, initial_pair_roll_rate_rad_s=w0)
    w.step(w0 / decel + 1.0)
    assert w.cobot_state(1).omega_B_rad_s[1] == 0.0
    r = w.set_pem(1, False)
    assert r is not None
    assert "from upright" in r.reason


def test_the_docked_pair_flies_on_its_top_rotors_and_lands_rolling() -> None:
    w = World(CFG, start_docked=True)
    n_pair_hover = math.sqrt(CFG.pair_mass_kg() * CFG.world.gravity_m_s2 / 4.0 / CFG.cobot.k_t(CFG.world))
    w.set_rotor_speed_cmd(0, (1.2 * n_pair_hover,) * 4)  # rotors 1-4 thrust along +z_P = up
    w.step(2.0)
    top = w.cobot_state(0)
    assert _phase(w) == DockPhase.DOCKED  # engaged PEMs hold (the top pulls, the base hangs)
    assert not top.on_ground
    assert top.height_above_ground_m > 0.2
    w.set_rotor_speed_cmd(0, (0.8 * n_pair_hover,) * 4)
    for _ in range(100):
        w.step(0.1)
        if w.cobot_state(0).on_ground:
            break
    assert w.cobot_state(0).on_ground
    assert w.cobot_state(1).height_above_ground_m == pytest.approx(0.0, abs=1e-9)
