"""Induced-velocity power model of a rotor in forward flight (paper, "Power consumption model").

The paper's per-rotor electrical power is

    P_i = f_i (nu_i - nu_inf sin(alpha)) / (eta_p eta_m eta_c)

with nu_i the induced velocity and nu_inf sin(alpha) the freestream component through the disc.
We write it frame-free from the rotor's velocity through the air ``u`` and its thrust axis ``n``:

* ``v_axial = u . n``: the part of the freestream that passes the disc in the direction of the
  induced flow (against the thrust). It equals ``-nu_inf sin(alpha)`` with the paper's alpha
  positive nose-up; a rotor tilted into its motion (alpha < 0) draws propulsive power through it.
* ``v_edge = |u - (u . n) n|``: the edgewise component.

Glauert's momentum theory (Leishman, Principles of Helicopter Aerodynamics, eq. 2.123) gives nu
from

    f = 2 rho A nu sqrt(v_edge^2 + (nu + v_axial)^2)

which we solve in the squared form g(nu) = nu^2 (v_edge^2 + (nu + v_axial)^2) - nu_h^4 = 0,
nu_h^2 = f / (2 rho A), by Newton's method from nu_0 = nu_h + |v_axial| (a point where g >= 0, to
the right of the largest root, from which Newton descends monotonically onto it). The ideal power
is f (nu + v_axial); we clamp it at zero (a windmilling rotor does not charge the battery).
Vortex-ring states are neglected, as in the paper.

The functions accept floats or numpy arrays (the energy analysis vectorises over grids; the SITL
calls them with floats), so the SITL and ``shapeshifter energy`` use one implementation.
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

FloatOrArray = TypeVar("FloatOrArray", float, NDArray[np.float64])

_NEWTON_MAX_ITER = 60
_NEWTON_TOL_M_S = 1e-9


def induced_velocity_m_s(
    thrust_N: FloatOrArray,
    v_axial_m_s: FloatOrArray,
    v_edge_m_s: FloatOrArray,
    air_density_kg_m3: float,
    disc_area_m2: float,
) -> FloatOrArray:
    """Induced velocity nu (m/s) of a rotor producing ``thrust_N`` >= 0 (Glauert, see module doc)."""
    nu_h2 = np.maximum(thrust_N, 0.0) / (2.0 * air_density_kg_m3 * disc_area_m2)
    nu_h4 = nu_h2 * nu_h2
    vt2 = v_edge_m_s * v_edge_m_s
    nu = nu_h2**0.5 + np.abs(v_axial_m_s)
    for _ in range(_NEWTON_MAX_ITER):
        s = nu + v_axial_m_s
        q = vt2 + s * s
        g = nu * nu * q - nu_h4
        dg = 2.0 * nu * q + 2.0 * nu * nu * s
        step = np.where(dg > 0.0, g / np.where(dg > 0.0, dg, 1.0), 0.0)
        nu = np.maximum(nu - step, 0.0)
        if float(np.max(np.abs(step))) < _NEWTON_TOL_M_S:
            break
    if isinstance(thrust_N, float):
        return float(nu)  # type: ignore[return-value]
    return nu  # type: ignore[no-any-return]


def rotor_aero_power_W(
    thrust_N: FloatOrArray,
    v_axial_m_s: FloatOrArray,
    v_edge_m_s: FloatOrArray,
    air_density_kg_m3: float,
    disc_area_m2: float,
) -> FloatOrArray:
    """Ideal aerodynamic power f (nu + v_axial) >= 0 of one rotor, W."""
    nu = induced_velocity_m_s(thrust_N, v_axial_m_s, v_edge_m_s, air_density_kg_m3, disc_area_m2)
    p = np.maximum(thrust_N * (nu + v_axial_m_s), 0.0)
    if isinstance(thrust_N, float):
        return float(p)  # type: ignore[return-value]
    return p  # type: ignore[no-any-return]


def rotor_electrical_power_W(
    thrust_N: FloatOrArray,
    v_axial_m_s: FloatOrArray,
    v_edge_m_s: FloatOrArray,
    air_density_kg_m3: float,
    disc_area_m2: float,
    efficiency_total: float,
) -> FloatOrArray:
    """Electrical power drawn by one rotor: aero power / (eta_p eta_m eta_c) (paper)."""
    p = rotor_aero_power_W(thrust_N, v_axial_m_s, v_edge_m_s, air_density_kg_m3, disc_area_m2)
    return p / efficiency_total  # type: ignore[return-value]


def hover_power_W(thrust_N: float, air_density_kg_m3: float, disc_area_m2: float) -> float:
    """Ideal hover power of one rotor, f^(3/2) / sqrt(2 rho A) (momentum theory)."""
    return float(thrust_N**1.5 / (2.0 * air_density_kg_m3 * disc_area_m2) ** 0.5)
