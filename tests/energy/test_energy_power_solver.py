"""The induced-velocity solver of ``physics/power.py`` (shared by the SITL and ``shapeshifter energy``).

Checks against closed forms (hover, axial climb, fast edgewise flight), the Glauert equation's
residual, and the *largest* real root of the quartic found independently by ``numpy.roots``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sitl_models.physics.power import (
    hover_power_W,
    induced_velocity_m_s,
    rotor_aero_power_W,
    rotor_electrical_power_scalar_W,
    rotor_electrical_power_W,
)

RHO = 5.4
AREA = math.pi * 0.0762**2


def _nu_h(f: float) -> float:
    return math.sqrt(f / (2.0 * RHO * AREA))


def test_hover_is_momentum_theory() -> None:
    f = 0.27
    assert induced_velocity_m_s(f, 0.0, 0.0, RHO, AREA) == pytest.approx(_nu_h(f), rel=1e-12)
    assert rotor_aero_power_W(f, 0.0, 0.0, RHO, AREA) == pytest.approx(
        hover_power_W(f, RHO, AREA), rel=1e-12
    )


def test_axial_climb_closed_form() -> None:
    f, vc = 0.4, 1.3
    nu_h = _nu_h(f)
    expected = -vc / 2.0 + math.sqrt(vc * vc / 4.0 + nu_h * nu_h)
    assert induced_velocity_m_s(f, vc, 0.0, RHO, AREA) == pytest.approx(expected, rel=1e-11)


def test_fast_edgewise_flight_tends_to_nu_h2_over_v() -> None:
    f, v = 0.3, 40.0
    nu = induced_velocity_m_s(f, 0.0, v, RHO, AREA)
    assert nu == pytest.approx(_nu_h(f) ** 2 / v, rel=1e-3)


def test_floats_in_floats_out_and_arrays_keep_shape() -> None:
    assert isinstance(rotor_electrical_power_W(0.2, 0.1, 0.5, RHO, AREA, 0.5), float)
    f = np.full((3, 4), 0.2)
    out = rotor_electrical_power_W(f, np.zeros((3, 4)), np.ones((3, 4)), RHO, AREA, 0.5)
    assert out.shape == (3, 4)
    assert float(out[0, 0]) == pytest.approx(rotor_electrical_power_W(0.2, 0.0, 1.0, RHO, AREA, 0.5))


def test_zero_thrust_draws_nothing() -> None:
    assert rotor_aero_power_W(0.0, 0.7, 2.0, RHO, AREA) == 0.0
    assert rotor_aero_power_W(0.0, -0.7, 0.0, RHO, AREA) == 0.0


def test_residual_and_largest_root_over_random_states() -> None:
    rng = np.random.default_rng(7)
    n = 4000
    f = rng.uniform(0.0, 2.0, n)
    va = rng.uniform(-4.0, 3.0, n)
    ve = rng.uniform(0.0, 3.0, n)
    nu = induced_velocity_m_s(f, va, ve, RHO, AREA)
    nu_h2 = f / (2.0 * RHO * AREA)
    residual = nu * np.sqrt(ve * ve + (nu + va) ** 2) - nu_h2
    assert float(np.max(np.abs(residual))) < 1e-9
    for i in rng.choice(n, 400, replace=False):
        roots = np.roots([1.0, 2.0 * va[i], va[i] ** 2 + ve[i] ** 2, 0.0, -(nu_h2[i] ** 2)])
        real = roots[np.abs(roots.imag) < 1e-7].real
        largest = max(float(real.max()), 0.0)
        assert float(nu[i]) == pytest.approx(largest, rel=1e-6, abs=1e-9), (f[i], va[i], ve[i])


def test_descent_with_edgewise_flow_takes_the_largest_root() -> None:
    # g(-v_axial) > 0 here: the largest root lies below -v_axial (scan-and-bisect branch).
    f, va, ve = 0.0205, -2.966, 0.0959
    nu = induced_velocity_m_s(f, va, ve, RHO, AREA)
    nu_h2 = f / (2.0 * RHO * AREA)
    roots = np.roots([1.0, 2.0 * va, va * va + ve * ve, 0.0, -(nu_h2**2)])
    largest = float(roots[np.abs(roots.imag) < 1e-7].real.max())
    assert nu == pytest.approx(largest, rel=1e-9)
    assert nu * math.sqrt(ve * ve + (nu + va) ** 2) == pytest.approx(nu_h2, rel=1e-9)


def test_power_is_energy_consistent_in_climb() -> None:
    """Aero power = thrust x climb rate + induced power: the freestream term is the useful work."""
    f, vc = 0.5, 0.8
    nu = induced_velocity_m_s(f, vc, 0.0, RHO, AREA)
    assert rotor_aero_power_W(f, vc, 0.0, RHO, AREA) == pytest.approx(f * vc + f * nu, rel=1e-12)


def test_scalar_form_matches_array_form() -> None:
    """The SITL's scalar (numba) form and the energy analysis' array form are one algorithm."""
    rng = np.random.default_rng(11)
    n = 3000
    f = rng.uniform(0.0, 2.0, n)
    va = rng.uniform(-4.0, 3.0, n)
    ve = rng.uniform(0.0, 3.0, n)
    f[:10] = 0.0
    arr = rotor_electrical_power_W(f, va, ve, RHO, AREA, 0.48)
    for i in range(n):
        p = rotor_electrical_power_scalar_W(float(f[i]), float(va[i]), float(ve[i]), RHO, AREA, 0.48)
        assert p == pytest.approx(float(arr[i]), rel=1e-10, abs=1e-12)
