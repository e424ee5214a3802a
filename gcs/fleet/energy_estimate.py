"""The analytic energy model's estimate of the energy each Cobot has used, to set beside the
measurement (pure: no I/O, no clock; fed from ``Fleet`` after every position sample).

For each Cobot, the steady-state electrical power of ``sitl_models.energy.model`` (the paper's
"Framework for the energy efficiency analysis", docs/energy_model.md) for what it does now:

* **rolling** -- the companion's configuration is ROLLING and the Cobot is the pair's base or top:
  ``roll_power_W(v, F_s)`` of the pair, F_s = 2 m g (sin theta + C_rr cos theta) with the C_rr
  the companion learnt last (``fleet.ground``) while that estimate is within ``LEARNT_REACH_M``
  of the pair, else ``pair.rolling_resistance``, halved per Cobot (each drives two of the four
  active rotors and feeds them from its own battery); v is the pair axis' horizontal speed, the
  mean of both Cobots' velocities (their centres of mass circle the axis symmetrically);
* **flying** -- armed, in the air (landed state in air, taking off or landing) and not docked:
  ``fly_power_W(v, theta)`` at its own horizontal speed (the model has no climb: a vertical
  speed adds nothing);
* otherwise (on the ground, or docked and not rolling) 0 W.

theta is the slope of the terrain along the horizontal direction of travel (uphill positive; the
last one while slower than ``SLOW_M_S``, whose direction is noise), from the same height function
as the scene. The power is integrated over vehicle time by the trapezoid rule, at most every
``min_step_s``. It starts at the Cobot's measured energy (SHAPESHIFTER_ENERGY_STATUS, else
BATTERY_STATUS) at the first sample where one is known, so both lines start together (a GCS that
joins late does not know what was used before); a Cobot that reports no energy at all starts at 0
``NO_MEASUREMENT_S`` of vehicle time after its first position. A non-finite
power (a speed the rotors cannot hold) adds nothing and is counted in ``infeasible``. A vehicle
clock that runs backwards (a restarted vehicle) starts the integral again.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from companion.airframe import Airframe
from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.api import EnergyModel, build_model, fly_power_W, roll_power_W, static_resistance_N

from .fleet import Fleet
from .tracks import CobotTrack

HeightFn = Callable[[float, float], float]
SLOW_M_S = 0.05
SLOPE_PROBE_M = 0.5  # half the baseline of the central difference along the track
NO_MEASUREMENT_S = 2.0
# One evaluation of the flying model costs ~0.7 ms (its tilt solve): every 0.2 s of vehicle time is
# 10 a second per Cobot at real time, 40 at the demo's 4x (docs/benchmarks.md).
MIN_STEP_S = 0.2
# A learnt C_rr stands for the ground this far from where it was learnt (its window is 4.4 m and a
# new one comes every 0.63 m while the pair rolls steadily); farther, the configured C_rr.
LEARNT_REACH_M = 10.0


def slope_along_rad(terrain: HeightFn, north_m: float, east_m: float, vn_m_s: float, ve_m_s: float) -> float:
    """Slope of the ground at (north, east) along the horizontal velocity, uphill positive (rad)."""
    v = math.hypot(vn_m_s, ve_m_s)
    un, ue = vn_m_s / v, ve_m_s / v
    d = SLOPE_PROBE_M
    rise = terrain(north_m + d * un, east_m + d * ue) - terrain(north_m - d * un, east_m - d * ue)
    return math.atan2(rise, 2.0 * d)


@dataclass(frozen=True, slots=True)
class EstimateSample:
    """One step of the estimate: what the Cobot was taken to do, at which speed and slope."""

    t_vehicle_s: float
    mode: str  # "roll", "fly" or "ground"
    speed_m_s: float
    slope_rad: float
    power_W: float
    energy_J: float


class _State:
    __slots__ = ("energy_J", "power_W", "slope_rad", "t_s")

    def __init__(self, t_s: float, energy_J: float) -> None:
        self.t_s = t_s
        self.energy_J = energy_J
        self.power_W = math.nan
        self.slope_rad = 0.0


class EnergyEstimator:
    """The model's energy per Cobot; call ``sample`` after each position update of a Cobot."""

    def __init__(
        self,
        cfg: Airframe,
        terrain: HeightFn,
        *,
        model: EnergyModel | None = None,
        min_step_s: float = MIN_STEP_S,
    ) -> None:
        self.model = model or build_model(cfg)
        self.crr = cfg.pair.rolling_resistance
        self.terrain = terrain
        self.min_step_s = min_step_s
        self.infeasible = 0
        self._state: dict[int, _State] = {}
        self._first_seen_s: dict[int, float] = {}

    def energy_J(self, sysid: int) -> float:
        st = self._state.get(sysid)
        return st.energy_J if st is not None else math.nan

    def sample(self, fleet: Fleet, track: CobotTrack) -> EstimateSample | None:
        """Advance ``track``'s integral to its vehicle time; None until ``min_step_s`` has passed
        (or while its position or velocity is unknown)."""
        t = track.t_vehicle_s
        if math.isnan(track.p_world_ned_m[0]) or math.isnan(track.v_local_ned_m_s[0]):
            return None
        st = self._state.get(track.sysid)
        if st is None or t < st.t_s:
            measured = _measured_J(track)
            first = self._first_seen_s.setdefault(track.sysid, t)
            if t < first:
                first = self._first_seen_s[track.sysid] = t  # the vehicle clock restarted
            if math.isnan(measured):
                if t - first < NO_MEASUREMENT_S:
                    return None
                measured = 0.0
            st = self._state[track.sysid] = _State(t, measured)
        elif t - st.t_s < self.min_step_s:
            return None
        mode, speed, slope = self._motion(fleet, track, st)
        power = self._power_W(mode, speed, slope, self.crr_at(fleet, track.p_world_ned_m))
        if not math.isfinite(power):
            self.infeasible += 1
        elif math.isfinite(st.power_W):
            st.energy_J += 0.5 * (st.power_W + power) * (t - st.t_s)
        st.t_s, st.power_W, st.slope_rad = t, power, slope
        return EstimateSample(t, mode, speed, slope, power, st.energy_J)

    def _motion(self, fleet: Fleet, track: CobotTrack, st: _State) -> tuple[str, float, float]:
        comp = fleet.companion
        p, v = track.p_world_ned_m, track.v_local_ned_m_s
        in_pair = comp is not None and track.sysid in (comp.base_sysid, comp.top_sysid)
        if comp is not None and in_pair and comp.configuration == mavlink.SHAPESHIFTER_CONFIG_ROLLING:
            mode = "roll"
            other = fleet.cobots.get(comp.top_sysid if track.sysid == comp.base_sysid else comp.base_sysid)
            if other is not None and not math.isnan(other.v_local_ned_m_s[0] + other.p_world_ned_m[0]):
                q, w = other.p_world_ned_m, other.v_local_ned_m_s
                p = (0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), p[2])
                v = (0.5 * (v[0] + w[0]), 0.5 * (v[1] + w[1]), v[2])
        elif track.armed and track.in_air and not track.dock.docked:
            mode = "fly"
        else:
            return "ground", math.hypot(v[0], v[1]), st.slope_rad
        speed = math.hypot(v[0], v[1])
        slope = st.slope_rad if speed < SLOW_M_S else slope_along_rad(self.terrain, p[0], p[1], v[0], v[1])
        return mode, speed, slope

    def crr_at(self, fleet: Fleet, p: tuple[float, float, float]) -> float:
        """The C_rr learnt last if it was learnt within ``LEARNT_REACH_M``, else the configured one."""
        g = fleet.ground.latest
        if g is not None and math.hypot(g.north_m - p[0], g.east_m - p[1]) <= LEARNT_REACH_M:
            return g.crr
        return self.crr

    def _power_W(self, mode: str, speed_m_s: float, slope_rad: float, crr: float) -> float:
        if mode == "roll":
            f_static = static_resistance_N(self.model, slope_rad, crr)
            return 0.5 * float(roll_power_W(self.model, speed_m_s, f_static))
        if mode == "fly":
            return float(fly_power_W(self.model, speed_m_s, slope_rad))
        return 0.0


def _measured_J(track: CobotTrack) -> float:
    for e in (track.energy_used_J, track.battery_energy_J):
        if math.isfinite(e):
            return e
    return math.nan
