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
nu_h^2 = f / (2 rho A), taking the largest root (the normal working state; vortex-ring states are
neglected, as in the paper). On nu >= max(0, -v_axial) the quartic g is increasing and convex, and
both nu_ax = -v_axial/2 + sqrt(v_axial^2/4 + nu_h^2) (axial flow only) and nu_h^2 / v_edge (edgewise
only) bound every root there from above, within a factor sqrt(2). Newton's method started at the
smaller bound therefore descends monotonically onto the root in a handful of steps. In the rare
case that the largest root lies below -v_axial (steep descent with edgewise flow, g(-v_axial) > 0)
it is bracketed by scanning [0, -v_axial] downward on ``_LOW_SCAN`` points and bisected (two roots
closer together than the scan step would be missed; g dips below zero only in a sliver there).
The ideal power is f (nu + v_axial); we clamp it at zero (a windmilling rotor does not charge the
battery).

Two forms of the one algorithm: the array form (floats or numpy arrays, for the energy analysis)
and ``*_scalar_*`` (plain ``math`` on floats, compiled by numba in the SITL's physics step).
``tests/energy/test_energy_power_solver.py`` checks they agree.

"""

from __future__ import annotations

import math
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

FloatOrArray = TypeVar("FloatOrArray", float, NDArray[np.float64])

_NEWTON_MAX_ITER = 40
_NEWTON_RTOL = 1e-11
_NEWTON_ATOL_M_S = 1e-9
_LOW_SCAN = 64
_LOW_BISECTIONS = 60


def _g(nu: FloatOrArray, va: FloatOrArray, vt2: FloatOrArray, nu_h4: FloatOrArray) -> FloatOrArray:
    s = nu + va
    return nu * nu * (vt2 + s * s) - nu_h4  # type: ignore[no-any-return]


def _largest_root_below(
    nu_s: NDArray[np.float64], va: NDArray[np.float64], vt2: NDArray[np.float64], nu_h4: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Largest root of g in [0, nu_s] where g(nu_s) > 0 >= g(0): downward scan, then bisection."""
    k = np.arange(_LOW_SCAN + 1) / _LOW_SCAN
    x = nu_s[:, None] * k[None, :]
    neg = _g(x, va[:, None], vt2[:, None], nu_h4[:, None]) <= 0.0
    j = _LOW_SCAN - np.argmax(neg[:, ::-1], axis=1)  # largest index with g <= 0
    lo = nu_s * (j / _LOW_SCAN)
    hi = nu_s * (np.minimum(j + 1, _LOW_SCAN) / _LOW_SCAN)
    for _ in range(_LOW_BISECTIONS):
        mid = 0.5 * (lo + hi)
        up = _g(mid, va, vt2, nu_h4) > 0.0
        hi = np.where(up, mid, hi)
        lo = np.where(up, lo, mid)
    out: NDArray[np.float64] = 0.5 * (lo + hi)
    return out


def induced_velocity_m_s(
    thrust_N: FloatOrArray,
    v_axial_m_s: FloatOrArray,
    v_edge_m_s: FloatOrArray,
    air_density_kg_m3: float,
    disc_area_m2: float,
) -> FloatOrArray:
    """Induced velocity nu (m/s) of a rotor producing ``thrust_N`` >= 0 (Glauert, see module doc)."""
    f, va, ve = (
        np.atleast_1d(x).ravel()
        for x in np.broadcast_arrays(
            np.asarray(thrust_N, dtype=np.float64),
            np.asarray(v_axial_m_s, dtype=np.float64),
            np.abs(np.asarray(v_edge_m_s, dtype=np.float64)),
        )
    )
    shape = np.broadcast_shapes(np.shape(thrust_N), np.shape(v_axial_m_s), np.shape(v_edge_m_s))
    nu_h2 = np.maximum(f, 0.0) / (2.0 * air_density_kg_m3 * disc_area_m2)
    nu_h4 = nu_h2 * nu_h2
    vt2 = ve * ve
    nu_s = np.maximum(-va, 0.0)  # g is increasing and convex to the right of this point
    with np.errstate(divide="ignore", invalid="ignore"):
        nu_ax = np.sqrt(0.25 * va * va + nu_h2) - 0.5 * va
        nu_ed = np.where(ve > 0.0, nu_h2 / ve, np.inf)
    nu = np.maximum(np.minimum(nu_ax, nu_ed), nu_s)
    for _ in range(_NEWTON_MAX_ITER):
        s = nu + va
        q = vt2 + s * s
        g = nu * nu * q - nu_h4
        dg = 2.0 * nu * (q + nu * s)
        step = np.divide(g, dg, out=np.zeros_like(g), where=dg > 0.0)
        nu_next = np.maximum(nu - step, nu_s)
        moved = np.abs(nu_next - nu) > _NEWTON_RTOL * (nu_next + _NEWTON_ATOL_M_S)
        nu = nu_next
        if not np.any(moved):
            break
    # Largest root below -v_axial: g(nu_s) > 0 there (only for v_axial < 0).
    low = (va < 0.0) & (nu_s * nu_s * vt2 - nu_h4 > 0.0)  # g(nu_s) > 0: the root lies below nu_s
    if np.any(low):
        nu = nu.copy()
        nu[low] = _largest_root_below(nu_s[low], va[low], vt2[low], nu_h4[low])
    if isinstance(thrust_N, float) and not shape:
        return float(nu[0])  # type: ignore[return-value]
    return nu.reshape(shape)  # type: ignore[return-value,no-any-return]


def rotor_aero_power_W(
    thrust_N: FloatOrArray,
    v_axial_m_s: FloatOrArray,
    v_edge_m_s: FloatOrArray,
    air_density_kg_m3: float,
    disc_area_m2: float,
) -> FloatOrArray:
    """Ideal aerodynamic power f (nu + v_axial) >= 0 of one rotor, W."""
    nu = induced_velocity_m_s(thrust_N, v_axial_m_s, v_edge_m_s, air_density_kg_m3, disc_area_m2)
    p = np.maximum(np.asarray(thrust_N) * (nu + np.asarray(v_axial_m_s)), 0.0)
    if isinstance(thrust_N, float) and p.ndim == 0:
        return float(p)  # type: ignore[return-value]
    return p  # type: ignore[return-value,no-any-return]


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


def rotor_electrical_power_scalar_W(
    thrust_N: float,
    v_axial_m_s: float,
    v_edge_m_s: float,
    air_density_kg_m3: float,
    disc_area_m2: float,
    efficiency_total: float,
) -> float:
    """``rotor_electrical_power_W`` for floats: the same solver in plain ``math``, self-contained so
    that numba can compile it (the SITL's physics step). max(f (nu + v_axial), 0) / eta."""
    if thrust_N <= 0.0:
        return 0.0
    va = v_axial_m_s
    ve = abs(v_edge_m_s)
    nu_h2 = thrust_N / (2.0 * air_density_kg_m3 * disc_area_m2)
    nu_h4 = nu_h2 * nu_h2
    vt2 = ve * ve
    nu_s = max(-va, 0.0)
    if va < 0.0 and nu_s * nu_s * vt2 - nu_h4 > 0.0:
        j = 0
        for k in range(_LOW_SCAN, -1, -1):
            x = nu_s * k / _LOW_SCAN
            if x * x * (vt2 + (x + va) * (x + va)) - nu_h4 <= 0.0:
                j = k
                break
        lo = nu_s * j / _LOW_SCAN
        hi = nu_s * min(j + 1, _LOW_SCAN) / _LOW_SCAN
        for _ in range(_LOW_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if mid * mid * (vt2 + (mid + va) * (mid + va)) - nu_h4 > 0.0:
                hi = mid
            else:
                lo = mid
        nu = 0.5 * (lo + hi)
    else:
        nu_ax = math.sqrt(0.25 * va * va + nu_h2) - 0.5 * va
        nu = min(nu_ax, nu_h2 / ve) if ve > 0.0 else nu_ax
        nu = max(nu, nu_s)
        for _ in range(_NEWTON_MAX_ITER):
            s = nu + va
            q = vt2 + s * s
            g = nu * nu * q - nu_h4
            dg = 2.0 * nu * (q + nu * s)
            step = g / dg if dg > 0.0 else 0.0
            nu_next = max(nu - step, nu_s)
            moved = abs(nu_next - nu) > _NEWTON_RTOL * (nu_next + _NEWTON_ATOL_M_S)
            nu = nu_next
            if not moved:
                break
    return max(thrust_N * (nu + va), 0.0) / efficiency_total
