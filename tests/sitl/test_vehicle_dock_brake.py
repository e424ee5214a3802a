"""The docked vehicle's own brake (``vehicle/fc/dock_brake.py``), both Cobots of a pair on a wheel.

The pair turns about its contact line: J_c w' = tau_base - tau_top + tau_slope - tau_rr (in P;
the top's body y is -y_P). Each vehicle sees its own gyro and attitude: the base's FRD is P, the
top's is P turned half a turn about x. Promised: from 1.5 rad/s the pair stops within the slew's
w^2 l / (2 a) and some lag, at any roll angle (also where a rotor's thrust has more arm about the
contact line than about the Cobot's centre); on flat ground the rotors then stop; on 3 deg it
is held; one vehicle's thrust never exceeds its weight.
"""

from __future__ import annotations

import math

import pytest

from companion.airframe.loader import load_airframe
from sitl_models.vehicle.fc.dock_brake import DockBrakeState, dock_brake_start, dock_brake_step
from sitl_models.vehicle.vehicle_params import build_dock_brake, make_store

CFG = load_airframe("titan")
L_M = CFG.pair.cylinder_radius_m
M_KG = CFG.pair_mass_kg()
G = CFG.world.gravity_m_s2
J_C = CFG.pair_inertia_kg_m2()[1] + M_KG * L_M**2
GAINS = build_dock_brake(make_store(CFG, 1), CFG)
DT = 0.004


def _run(omega0: float, angle0_rad: float, slope_deg: float, seconds: float) -> dict[str, float]:
    """Both vehicles braking from ``omega0``; returns the travel, the final rate and the peaks."""
    w, theta = omega0, angle0_rad
    base = dock_brake_start(w)
    top = dock_brake_start(-w)
    travelled = peak_force = 0.0
    rotors_at_end = 0.0
    tau_slope = -M_KG * G * L_M * math.sin(math.radians(slope_deg))  # pulls toward -x_P
    rr = CFG.pair.rolling_resistance * M_KG * G * L_M
    for _ in range(round(seconds / DT)):
        s, c = math.sin(theta), math.cos(theta)
        base, out_b = dock_brake_step(GAINS, base, w, (s, 0.0, -c), DT)
        top, out_t = dock_brake_step(GAINS, top, -w, (s, 0.0, c), DT)
        for out in (out_b, out_t):
            force = sum(GAINS.k_t * n * n for n in out.rotor_speed_rad_s)
            peak_force = max(peak_force, force)
        tau = out_b.tau_Nm - out_t.tau_Nm + tau_slope
        if abs(w) > 1e-4:
            tau -= math.copysign(rr, w)
        elif abs(tau) <= rr:  # static: the ground holds it
            tau = 0.0
        w += DT * tau / J_C
        theta += w * DT
        travelled += w * L_M * DT
        rotors_at_end = max(*out_b.rotor_speed_rad_s, *out_t.rotor_speed_rad_s)
    return {"travelled_m": travelled, "omega": w, "peak_force_N": peak_force, "rotors": rotors_at_end}


@pytest.mark.parametrize("angle_deg", [0.0, 45.0, 90.0, 135.0, 180.0, 270.0])
def test_from_1_5_rad_s_the_pair_stops_within_the_slew_at_any_angle(angle_deg: float) -> None:
    r = _run(1.5, math.radians(angle_deg), 0.0, 6.0)
    bound = 1.5**2 * L_M / (2 * GAINS.accel_rad_s2) + 0.03
    assert 0.0 < r["travelled_m"] < bound, r
    assert abs(r["omega"]) < 0.01
    assert r["rotors"] == 0.0  # at rest on flat ground the rotors stop
    assert r["peak_force_N"] <= CFG.cobot.mass_kg * G * 1.0 + 1e-9  # SIM_DOCK_BRK_F x weight


@pytest.mark.parametrize("omega0", [1.5, -1.5, 0.0])
def test_on_3_deg_the_pair_is_stopped_and_held(omega0: float) -> None:
    r = _run(omega0, 0.0, 3.0, 10.0)
    assert abs(r["omega"]) < 0.005, r
    assert abs(r["travelled_m"]) < 0.2, r
    held = _run(omega0, 0.0, 3.0, 20.0)
    assert held["travelled_m"] == pytest.approx(r["travelled_m"], abs=0.005)  # no creep
    assert held["rotors"] > 0.0  # it holds the slope with its rotors


def test_the_brake_starts_from_the_measured_rate_and_stays_idle_at_rest() -> None:
    s = dock_brake_start(0.0)
    for _ in range(200):
        s, out = dock_brake_step(GAINS, s, 0.001, (0.0, 0.0, -1.0), DT)
    assert isinstance(s, DockBrakeState)
    assert s.idle
    assert out.rotor_speed_rad_s == (0.0, 0.0, 0.0, 0.0)
    s, out = dock_brake_step(GAINS, s, 0.2, (0.0, 0.0, -1.0), DT)  # pushed: it brakes again
    assert not s.idle
    assert out.tau_cmd_Nm < 0.0
