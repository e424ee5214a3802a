"""The ground's rolling resistance C_rr, learnt while the pair rolls steadily (pure estimator).

Steady rolling (paper, eqs. RollocopterDynamics and rolling, dw/dt = 0; docs/energy_model.md):

    tau_y = l (C_rr m g cos theta + m g sin theta + D),     D = 1/2 C_d rho A v |v|

with m the pair's mass, l the cylinder's radius, theta the slope along the travel (positive
uphill), tau_y the rotors' torque about the axis y_P. Everything but C_rr is known to the
companion: tau_y from the eight rotor speeds it commands (the allocation's inverse,
``allocation.torque_from_speeds``), v = omega_y l from the gyro, and the slope from the track.
Drag uses the area averaged over a revolution, A = (2/pi) w (h + 2 l) (the SITL's area follows
the angle with period half a turn, so the mean over whole half turns is exact).

Why the slope comes from the track and not the attitude: a rolling cylinder turns about a
horizontal axis whatever the along-track slope, so its attitude carries no trace of that slope.
The leading Cobot's local position (D, 30 Hz) against the distance rolled s (omega l dt) gives
it: down = a + b s + c cos(s / l) + d sin(s / l) by least squares over the window, sin theta = -b
(the harmonic terms remove the Cobot's CoM turning about the axis, at d from it).

Samples count only while rolling steadily: the rate ramp finished for ``settle_s``, |omega| above
``min_rate_rad_s``, the measured rate within ``rate_tolerance_rad_s`` of the commanded one, no
gap longer than ``max_gap_s``. Steady samples are summed into bins of half a turn (pi l, the
period of the drag area); a sample that is not steady discards the bin in progress. The
estimate is over the last ``window_m`` of complete bins (about 5 m by default), each bin giving
one C_rr observation with the window's slope:

    crr_k = (sgn(w) (tau_k / l - m g sin theta_x) - D_k) / (m g cos theta)

(theta_x the slope along +x_P, so that rolling backwards is the same ground), the estimate their
time-weighted mean, and its sigma sqrt(var(crr_k) / K + sigma_b^2 / cos^2 theta), the spread of
the bins and the slope fit's standard error. The inertia term J_c dw/dt over a bin is removed
from its torque with the bin's first and last rates.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from companion.airframe.params import Airframe

Vec3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class GroundModel:
    """The pair as the estimator sees it, from the companion's airframe."""

    mass_kg: float  # the pair's
    gravity_m_s2: float
    radius_m: float  # l
    drag_N_s2_m2: float  # 1/2 C_d rho A_mean: D = drag v |v|
    inertia_contact_kg_m2: float  # J_y + m l^2, about the contact line

    @classmethod
    def from_airframe(cls, cfg: Airframe) -> GroundModel:
        pair = cfg.pair
        l = pair.cylinder_radius_m
        area = 2.0 / math.pi * pair.cylinder_width_m * (pair.height_rotor_to_rotor_m + 2.0 * l)
        m = cfg.pair_mass_kg()
        return cls(
            mass_kg=m,
            gravity_m_s2=cfg.world.gravity_m_s2,
            radius_m=l,
            drag_N_s2_m2=0.5 * cfg.cobot.drag_coefficient * cfg.world.air_density_kg_m3 * area,
            inertia_contact_kg_m2=cfg.pair_inertia_kg_m2()[1] + m * l * l,
        )


@dataclass(frozen=True, slots=True)
class CrrSettings:
    """When samples count and how far an estimate reaches (``CompanionSettings.ground``)."""

    window_m: float = 4.4  # complete bins of steady rolling one estimate spans (7 half turns)
    min_window_m: float = 1.8  # the first estimate once this much is binned
    settle_s: float = 1.0  # after the rate ramp ends, before samples count
    min_rate_rad_s: float = 0.25  # slower is not steady rolling (drag and noise dominate)
    rate_tolerance_rad_s: float = 0.1  # |omega - omega_cmd| within this
    max_gap_s: float = 0.1  # a longer gap between samples ends the bin in progress
    min_positions_per_bin: int = 3

    def __post_init__(self) -> None:
        for name in ("window_m", "min_window_m", "settle_s", "min_rate_rad_s", "rate_tolerance_rad_s",
                     "max_gap_s"):  # fmt: skip
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"ground estimate setting {name} must be finite and > 0, got {value}")
        if self.min_window_m > self.window_m:
            raise ValueError("ground estimate: min_window_m must not exceed window_m")


class GroundSample(NamedTuple):
    """One leading IMU sample while the pair rolls (companion clock, P frame)."""

    time_s: float
    omega_y_rad_s: float  # measured, bias-corrected
    omega_cmd_y_rad_s: float  # what the ramp asked
    alpha_cmd_y_rad_s2: float  # the ramp's acceleration (0 once at the target)
    tau_y_Nm: float  # the rotors' torque about y_P from the speeds commanded for this sample
    distance_m: float  # rolled along +x_P since docking (omega l dt)
    position_ned_m: Vec3 | None = None  # the leading Cobot's local position, when a new one came


class CrrEstimate(NamedTuple):
    time_s: float
    north_m: float  # the window's mean position
    east_m: float
    crr: float
    crr_sigma: float
    slope_rad: float  # along the direction of the last bin's travel, positive uphill
    distance_m: float  # of steady rolling in the window
    samples: int  # IMU samples in the window


@dataclass(slots=True)
class _Bin:
    t_s: float = 0.0
    tau_dt: float = 0.0  # integral of tau_y dt (signed, P frame)
    drag_dt: float = 0.0
    sign: float = 0.0
    w_first: float = 0.0
    w_last: float = 0.0
    s_first: float = 0.0
    s_last: float = 0.0
    samples: int = 0
    positions: list[tuple[float, float, float, float]] = field(default_factory=list)  # s, n, e, d


@dataclass(slots=True)
class CrrState:
    """The estimator's state: the bin in progress, the complete bins of the window, the last estimate."""

    bins: deque[_Bin] = field(default_factory=deque)
    current: _Bin | None = None
    last_time_s: float | None = None
    ramp_done_since_s: float | None = None
    latest: CrrEstimate | None = None
    estimates: int = 0
    rejected: int = 0  # samples that were not steady


class CrrEstimator:
    """``update(sample)`` returns a new estimate when a bin completes and the window is long enough."""

    def __init__(self, model: GroundModel, settings: CrrSettings) -> None:
        self.model = model
        self.settings = settings
        self.bin_m = math.pi * model.radius_m  # half a turn: the drag area's period
        self.window_bins = max(1, round(settings.window_m / self.bin_m))
        self.min_bins = max(1, min(self.window_bins, math.ceil(settings.min_window_m / self.bin_m - 1e-9)))
        self.state = CrrState(deque(maxlen=self.window_bins))

    def reset(self) -> None:
        """Forget everything (undocked: the next roll is other ground)."""
        self.state = CrrState(deque(maxlen=self.window_bins))

    def interrupt(self) -> None:
        """The roll paused or changed: the bin in progress is dropped, complete bins stay."""
        st = self.state
        st.current = None
        st.last_time_s = None
        st.ramp_done_since_s = None

    def _steady(self, smp: GroundSample) -> bool:
        st, s = self.state, self.settings
        if smp.alpha_cmd_y_rad_s2 != 0.0 or abs(smp.omega_cmd_y_rad_s) < s.min_rate_rad_s:
            st.ramp_done_since_s = None
            return False
        if st.ramp_done_since_s is None:
            st.ramp_done_since_s = smp.time_s
        if smp.time_s - st.ramp_done_since_s < s.settle_s:
            return False
        finite = all(math.isfinite(x) for x in smp[:6])
        return finite and abs(smp.omega_y_rad_s - smp.omega_cmd_y_rad_s) <= s.rate_tolerance_rad_s

    def update(self, smp: GroundSample) -> CrrEstimate | None:
        st = self.state
        last = st.last_time_s
        st.last_time_s = smp.time_s
        if not self._steady(smp):
            st.rejected += 1
            st.current = None
            return None
        dt = 0.0 if last is None else smp.time_s - last
        if dt < 0.0 or dt > self.settings.max_gap_s:
            st.current = None
            dt = 0.0
        sign = 1.0 if smp.omega_cmd_y_rad_s > 0.0 else -1.0
        b = st.current
        if b is None or b.sign != sign:
            b = st.current = _Bin(sign=sign, w_first=smp.omega_y_rad_s, s_first=smp.distance_m)
        v = smp.omega_y_rad_s * self.model.radius_m
        b.t_s += dt
        b.tau_dt += smp.tau_y_Nm * dt
        b.drag_dt += self.model.drag_N_s2_m2 * v * v * dt  # |D|, against the motion
        b.w_last = smp.omega_y_rad_s
        b.s_last = smp.distance_m
        b.samples += 1
        if smp.position_ned_m is not None:
            n, e, dn = smp.position_ned_m
            if math.isfinite(n) and math.isfinite(e) and math.isfinite(dn):
                b.positions.append((smp.distance_m, n, e, dn))
        if abs(b.s_last - b.s_first) < self.bin_m:
            return None
        st.current = None
        if b.t_s <= 0.0 or len(b.positions) < self.settings.min_positions_per_bin:
            return None
        st.bins.append(b)
        if len(st.bins) < self.min_bins:
            return None
        est = self._estimate(smp.time_s)
        if est is not None:
            st.latest = est
            st.estimates += 1
        return est

    def _estimate(self, time_s: float) -> CrrEstimate | None:
        m = self.model
        bins = list(self.state.bins)
        pts = np.array([p for b in bins for p in b.positions])
        if pts.shape[0] < 6:
            return None
        s = pts[:, 0]
        phi = s / m.radius_m
        x = np.column_stack((np.ones_like(s), s - s.mean(), np.cos(phi), np.sin(phi)))
        try:
            coef, _res, rank, _sv = np.linalg.lstsq(x, pts[:, 3], rcond=None)
            if rank < 4:
                return None
            resid = pts[:, 3] - x @ coef
            dof = max(1, pts.shape[0] - 4)
            cov = np.linalg.inv(x.T @ x) * float(resid @ resid) / dof
        except np.linalg.LinAlgError:  # a degenerate track (all at one place): no estimate, never a crash
            self.state.rejected += 1
            return None
        if not (np.all(np.isfinite(coef)) and math.isfinite(float(cov[1, 1]))):
            return None
        sin_x = float(np.clip(-coef[1], -0.99, 0.99))  # rise per metre along +x_P
        sigma_b = math.sqrt(max(0.0, float(cov[1, 1])))
        cos_t = math.sqrt(1.0 - sin_x * sin_x)
        w_load = m.mass_kg * m.gravity_m_s2
        obs, weights = [], []
        for b in bins:
            tau_mean = b.tau_dt / b.t_s
            inertia = m.inertia_contact_kg_m2 * (b.w_last - b.w_first) / b.t_s
            force = (tau_mean - inertia) / m.radius_m  # along +x_P
            obs.append((b.sign * (force - w_load * sin_x) - b.drag_dt / b.t_s) / (w_load * cos_t))
            weights.append(b.t_s)
        wsum = sum(weights)
        crr = sum(o * w for o, w in zip(obs, weights, strict=True)) / wsum
        k = len(obs)
        var = sum(w * (o - crr) ** 2 for o, w in zip(obs, weights, strict=True)) / wsum if k > 1 else 0.0
        sigma = math.sqrt(var / k + (sigma_b / cos_t) ** 2)
        sign = bins[-1].sign
        return CrrEstimate(
            time_s=time_s,
            north_m=float(pts[:, 1].mean()),
            east_m=float(pts[:, 2].mean()),
            crr=crr,
            crr_sigma=sigma,
            slope_rad=math.asin(sign * sin_x),
            distance_m=sum(abs(b.s_last - b.s_first) for b in bins),
            samples=sum(b.samples for b in bins),
        )
