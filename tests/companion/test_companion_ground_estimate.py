"""The C_rr estimator (companion/control/ground_estimate.py) on synthetic steady rolling.

The synthetic pair rolls at a constant rate on a plane slope; its torque is the SITL's balance
with the drag area following the angle (not the mean the estimator assumes), the leading Cobot's
position turns about the axis at d = h/4 and carries 1 cm of white noise, and the gyro 3 mrad/s.
"""

from __future__ import annotations

import math
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from companion.airframe import load_airframe
from companion.control.allocation import PairAllocation, allocate, torque_from_speeds
from companion.control.ground_estimate import (
    CrrEstimate,
    CrrEstimator,
    CrrSettings,
    GroundModel,
    GroundSample,
)

CFG = load_airframe("titan")
MODEL = GroundModel.from_airframe(CFG)


def roll(
    est: CrrEstimator,
    crr: float,
    slope_deg: float,
    rate_rad_s: float,
    distance_m: float,
    seed: int = 1,
    heading_deg: float = 0.0,
    t0_s: float = 0.0,
    s0_m: float = 0.0,
    pos_noise_m: float = 0.01,
) -> list[CrrEstimate]:
    """Feed ``distance_m`` of steady rolling (IMU 250 Hz, position 30 Hz); the estimates returned."""
    rng = random.Random(seed)
    p = CFG.pair
    l, w, h = p.cylinder_radius_m, p.cylinder_width_m, p.height_rotor_to_rotor_m
    m, g = MODEL.mass_kg, MODEL.gravity_m_s2
    th = math.radians(slope_deg)
    sgn = 1.0 if rate_rad_s > 0 else -1.0
    half_cd_rho = 0.5 * CFG.cobot.drag_coefficient * CFG.world.air_density_kg_m3
    d_com = h / 4.0
    hd = math.radians(heading_deg)
    out: list[CrrEstimate] = []
    dt = 0.004
    t, s, next_pos = t0_s, s0_m, t0_s
    phi0 = 0.7
    n_steps = int(abs(distance_m / (rate_rad_s * l)) / dt)
    for _ in range(n_steps):
        phi = phi0 + s / l
        v = rate_rad_s * l
        drag = half_cd_rho * w * (h * abs(math.cos(phi)) + 2 * l * abs(math.sin(phi))) * v * v
        # slope_deg is uphill along +x_P: tau/l = sgn C_rr m g cos + m g sin + sgn D
        tau = l * (sgn * crr * m * g * math.cos(th) + m * g * math.sin(th) + sgn * drag)
        pos = None
        if t >= next_pos:
            next_pos += 1.0 / 30.0
            along = s * math.cos(th)
            down = -s * math.sin(th) - d_com * math.cos(phi) + rng.gauss(0, pos_noise_m)
            pos = (
                along * math.cos(hd) + rng.gauss(0, pos_noise_m),
                along * math.sin(hd) + rng.gauss(0, pos_noise_m),
                down,
            )
        smp = GroundSample(t, rate_rad_s + rng.gauss(0, 0.003), rate_rad_s, 0.0, tau, s, pos)
        e = est.update(smp)
        if e is not None:
            out.append(e)
        t += dt
        s += rate_rad_s * l * dt
    return out


def within(est: float, truth: float) -> bool:
    return abs(est - truth) <= max(0.15 * truth, 0.005)


def test_model_comes_from_the_airframe() -> None:
    assert MODEL.mass_kg == pytest.approx(2 * CFG.cobot.mass_kg)
    assert MODEL.radius_m == CFG.pair.cylinder_radius_m
    area = 2 / math.pi * 0.4 * (0.16 + 0.4)
    assert MODEL.drag_N_s2_m2 == pytest.approx(0.5 * 2.1 * 5.4 * area)


def test_torque_from_speeds_inverts_the_allocation() -> None:
    alloc = PairAllocation.from_config(CFG)
    for tau in ((0.0, 0.05, 0.0), (0.0, -0.3, 0.0), (0.01, 0.2, -0.003)):
        cmd = allocate(alloc, tau)
        back = torque_from_speeds(alloc, cmd.n_top_px4_rad_s, cmd.n_base_px4_rad_s)
        assert back == pytest.approx(tau, abs=1e-12)


@pytest.mark.parametrize(
    ("crr", "slope_deg", "rate"),
    [
        (0.01, 0.0, 1.5),
        (0.02, 0.0, 2.5),
        (0.2, 0.0, 1.5),
        (0.03, 5.0, 1.5),
        (0.12, 3.0, -2.0),
        (0.02, -2.0, 1.5),
    ],
)
def test_converges_within_5_m(crr: float, slope_deg: float, rate: float) -> None:
    est = CrrEstimator(MODEL, CrrSettings())
    out = roll(est, crr, slope_deg, rate, 5.0)
    assert out, "no estimate after 5 m"
    last = out[-1]
    assert within(last.crr, crr), last
    assert last.slope_rad == pytest.approx(math.radians(slope_deg) * (1 if rate > 0 else -1), abs=0.003)
    assert 0.0 < last.crr_sigma < 0.01
    assert last.distance_m <= CrrSettings().window_m * 1.02
    assert last.samples > 100


@settings(max_examples=15, deadline=None)
@given(
    crr=st.floats(0.005, 0.3),
    slope_deg=st.floats(-5.0, 12.0),
    rate=st.floats(0.8, 3.0),
    backwards=st.booleans(),
    heading=st.floats(-180.0, 180.0),
    seed=st.integers(0, 1000),
)
def test_converges_on_any_ground(
    crr: float, slope_deg: float, rate: float, backwards: bool, heading: float, seed: int
) -> None:
    est = CrrEstimator(MODEL, CrrSettings())
    r = -rate if backwards else rate
    out = roll(est, crr, slope_deg, r, 6.0, seed=seed, heading_deg=heading)
    assert out
    assert within(out[-1].crr, crr), out[-1]
    # the truth lies within a few sigma (the sigma is not an underestimate)
    assert abs(out[-1].crr - crr) <= 4 * out[-1].crr_sigma + 0.002


def test_nothing_before_the_ramp_settles_or_while_accelerating() -> None:
    est = CrrEstimator(MODEL, CrrSettings())
    for k in range(2000):
        smp = GroundSample(k * 0.004, 1.5, 1.5, 3.0, 0.05, k * 0.004 * 0.3, (0.0, 0.0, 0.0))
        assert est.update(smp) is None
    assert est.state.rejected == 2000
    assert not est.state.bins


def test_a_pause_keeps_the_complete_bins_and_follows_new_ground() -> None:
    est = CrrEstimator(MODEL, CrrSettings())
    first = roll(est, 0.02, 0.0, 1.5, 6.0)
    assert within(first[-1].crr, 0.02)
    est.interrupt()
    # new, softer ground: after a window of it the estimate has followed
    t1 = first[-1].time_s + 5.0
    s1 = first[-1].distance_m + 10.0
    later = roll(est, 0.15, 0.0, 1.5, 6.5, seed=3, t0_s=t1, s0_m=s1)
    assert within(later[-1].crr, 0.15), later[-1]


def test_settings_refuse_nonsense() -> None:
    with pytest.raises(ValueError, match="window_m"):
        CrrSettings(window_m=math.nan)
    with pytest.raises(ValueError, match="min_window_m"):
        CrrSettings(window_m=2.0, min_window_m=3.0)


def test_not_finite_samples_are_rejected() -> None:
    est = CrrEstimator(MODEL, CrrSettings())
    roll(est, 0.02, 0.0, 1.5, 1.0)
    before = est.state.rejected
    assert est.update(GroundSample(100.0, math.nan, 1.5, 0.0, 0.05, 1.0, None)) is None
    assert est.state.rejected == before + 1
