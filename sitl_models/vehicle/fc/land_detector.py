"""Land detector in the manner of PX4's MulticopterLandDetector, with the physics' contact flag.

PX4 infers ground contact from low thrust, no vertical motion and no rotation. Here the physics
reports contact (``CobotState.on_ground``), and the detector adds PX4's other conditions so that
a Cobot that touches down while still pushing up, or is lifting off, is not called landed:

* in the air -> landed: contact, |v_z| < 0.3 m/s and commanded thrust below 90 % of hover
  (or the controller idle), all held for ``trigger_s`` (PX4 LNDMC_TRIG_TIME);
* landed -> in the air: no contact for 0.1 s while the controller is engaged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class LandState:
    landed: bool = True
    since_s: float = math.nan  # when the current transition condition started (NaN: not met)


def land_detect(
    state: LandState,
    t_s: float,
    engaged: bool,
    on_ground: bool,
    vz_m_s: float,
    thrust_cmd_N: float,
    hover_thrust_N: float,
    trigger_s: float = 0.3,
) -> LandState:
    if state.landed:
        cond = engaged and not on_ground
        hold = 0.1
    else:
        low_thrust = (not engaged) or thrust_cmd_N < 0.9 * hover_thrust_N
        cond = on_ground and abs(vz_m_s) < 0.3 and low_thrust
        hold = trigger_s
    if not cond:
        return LandState(state.landed, math.nan)
    since = state.since_s if math.isfinite(state.since_s) else t_s
    if t_s - since >= hold - 1e-9:
        return LandState(not state.landed, math.nan)
    return LandState(state.landed, since)
