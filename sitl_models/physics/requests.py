"""Checks behind the World's docking requests: each returns a reason to refuse, or None.

Bounds (``RequestLimits``) are operator-facing: a request outside them is refused with words that
say what to do, never silently ignored.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from . import layout as L  # noqa: N812


@dataclass(frozen=True, slots=True)
class RequestLimits:
    undock_max_rate_rad_s: float = 0.2  # the pair must be (nearly) stopped to undock
    undock_max_speed_m_s: float = 0.1
    undock_max_tilt_deg: float = 30.0  # and upright: the top Cobot above the base
    dock_pose_max_rotor_fraction: float = 0.3  # rotors below this fraction of hover speed


def _mode_name(mode: float) -> str:
    return {
        L.MODE_FREE: "airborne",
        L.MODE_LANDED: "landed",
        L.MODE_FLIPPING: "turning",
        L.MODE_DOCKED: "docked",
    }.get(mode, f"mode {mode}")


def refuse_release(
    S: NDArray[np.float64], index: int, limits: RequestLimits, up_tilt_deg: float
) -> str | None:
    """Releasing the PEMs of a docked Cobot undocks it: only from a stopped, upright pair."""
    if S[index, L.MODE] != L.MODE_DOCKED:
        return None
    b = S.shape[0] - 1
    rate = math.sqrt(sum(float(S[b, L.WX + k]) ** 2 for k in range(3)))
    speed = math.sqrt(sum(float(S[b, L.VX + k]) ** 2 for k in range(3)))
    if rate > limits.undock_max_rate_rad_s:
        return (
            f"undock refused: the pair is rolling at {rate:.2f} rad/s; stop first "
            f"(limit {limits.undock_max_rate_rad_s} rad/s)"
        )
    if speed > limits.undock_max_speed_m_s:
        return (
            f"undock refused: the pair moves at {speed:.2f} m/s; stop first "
            f"(limit {limits.undock_max_speed_m_s} m/s)"
        )
    if up_tilt_deg > limits.undock_max_tilt_deg:
        return (
            f"undock refused: the pair is rolled {up_tilt_deg:.0f} deg from upright (top Cobot up); "
            f"roll back within {limits.undock_max_tilt_deg:.0f} deg first"
        )
    return None


def refuse_dock_pose(
    S: NDArray[np.float64],
    CP: NDArray[np.float64],
    index: int,
    want: bool,
    base_index: int,
    limits: RequestLimits,
    something_on_top: bool,
) -> str | None:
    """Only the base Cobot, landed, motors (nearly) stopped, may turn onto its shell and back."""
    if base_index < 0:
        return "dock pose refused: this world has a single Cobot, there is nothing to dock with"
    if index != base_index:
        return (
            f"dock pose refused: Cobot {index} is not the base Cobot (index {base_index}, reversed "
            "propeller spin); only the base lies on its shell to be docked onto"
        )
    mode = S[index, L.MODE]
    if mode == L.MODE_FLIPPING:
        return "dock pose refused: the Cobot is already turning; wait for it to finish"
    if mode != L.MODE_LANDED:
        return f"dock pose refused: the Cobot is {_mode_name(mode)}; land it and stop first"
    if S[index, L.SUPPORT] >= 0.0:
        return "dock pose refused: the Cobot rests on another Cobot; land it on the ground first"
    limit = limits.dock_pose_max_rotor_fraction * CP[index, L.CP_HOVER_N]
    fastest = max(float(S[index, L.N0 + r]) for r in range(4))
    if fastest > limit:
        return (
            f"dock pose refused: rotors still spin at {fastest:.0f} rad/s; "
            f"stop the motors (< {limit:.0f} rad/s)"
        )
    if not want and something_on_top:
        return "leaving dock pose refused: the top Cobot rests on the base's face; lift it off first"
    return None
