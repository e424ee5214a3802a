"""What one run of a campaign is given: its seed and the inputs drawn from it, and its mission.

Every input of run ``k`` comes from ``numpy.random.default_rng([campaign_seed, k])``, so a run is
reproduced from its row alone (``--seed`` and the run's index). Randomised: the top Cobot's
horizontal offset from the base when the dock command is sent (``offset_north_m``,
``offset_east_m``: the approach the companion's docking procedure has to fly), the top's descent
rate onto the base (the companion's ``--dock-descent-rate``: the approach speed) and the SITL's
sensor noise seed (``--seed``). The SITL models no wind, so there are no gusts to draw.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

BASE_NE_M = (0.0, 1.0)  # where the SITL places the base (Cobot 2, index 1) at start, world NED
APPROACH_ALT_M = 2.0  # the top's height when it is sent to dock
FAULTS = ("", "crash", "hang")  # test hooks: an impossible setting, or a run that freezes (SIGSTOP)


@dataclass(frozen=True, slots=True)
class Ranges:
    """Where the inputs are drawn from (uniform)."""

    max_offset_m: float = 2.0  # the offset's length in [0, max], its direction in [0, 2 pi)
    descent_rate_m_s: tuple[float, float] = (0.1, 0.4)

    def __post_init__(self) -> None:
        lo, hi = self.descent_rate_m_s
        if not (0.0 <= self.max_offset_m <= 20.0):
            raise ValueError(f"--max-offset-m must be in [0, 20] m, got {self.max_offset_m}")
        if not (0.0 < lo <= hi <= 2.0):
            raise ValueError(f"descent rate range must satisfy 0 < lo <= hi <= 2 m/s, got {lo}, {hi}")


@dataclass(frozen=True, slots=True)
class RunSpec:
    """One run: everything it needs, JSON-able (it crosses into a Ray worker and a subprocess)."""

    run: int
    campaign_seed: int
    noise_seed: int
    offset_north_m: float
    offset_east_m: float
    descent_rate_m_s: float
    mission: str = ""  # a mission file; "" = the docking attempt built from the offsets
    vehicle_timeout_s: float = 120.0  # the SITL stops after this much vehicle time
    fault: str = ""
    wall_cap_s: float = 0.0  # > 0: this run's own wall cap, if below the campaign's (a test's hang)

    @property
    def offset_m(self) -> float:
        return math.hypot(self.offset_north_m, self.offset_east_m)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @staticmethod
    def from_json(data: dict[str, Any]) -> RunSpec:
        return RunSpec(**data)


def draw(
    n: int,
    campaign_seed: int,
    ranges: Ranges,
    mission: Path | None = None,
    vehicle_timeout_s: float = 120.0,
    faults: dict[int, str] | None = None,
) -> list[RunSpec]:
    """The ``n`` runs of a campaign, each drawn from its own stream (independent of ``n``).
    ``faults``: run -> ``crash``, ``hang`` or ``hang:S`` (that run's wall cap S seconds)."""
    specs = []
    for k in range(n):
        rng = np.random.default_rng([campaign_seed, k])
        r = ranges.max_offset_m * math.sqrt(float(rng.uniform()))  # uniform over the disc
        heading = float(rng.uniform(0.0, 2.0 * math.pi))
        fault, _, cap = (faults or {}).get(k, "").partition(":")
        specs.append(
            RunSpec(
                run=k,
                campaign_seed=campaign_seed,
                noise_seed=int(rng.integers(0, 2**31 - 1)),
                offset_north_m=round(r * math.cos(heading), 3),
                offset_east_m=round(r * math.sin(heading), 3),
                descent_rate_m_s=round(float(rng.uniform(*ranges.descent_rate_m_s)), 3),
                mission=str(mission) if mission is not None else "",
                vehicle_timeout_s=vehicle_timeout_s,
                fault=fault,
                wall_cap_s=float(cap) if cap else 0.0,
            )
        )
    return specs


def docking_mission_text(spec: RunSpec) -> str:
    """A docking attempt: the top takes off, flies to its offset above the base, docks onto it."""
    n = BASE_NE_M[0] + spec.offset_north_m
    e = BASE_NE_M[1] + spec.offset_east_m
    alt = APPROACH_ALT_M
    return f"""
[mission]
name = "docking_attempt_{spec.run}"
timeout_s = 30

[[step]]
name = "setup: both Cobots and the companion heard"
until = "heard(1) and heard(2) and config() == 'SINGLE_FLIGHT'"

[[step]]
name = "setup: arm the top"
command = "arm"
args = [1]
until = "armed(1)"
timeout_s = 5
retry_s = 0.5

[[step]]
name = "setup: the top takes off"
command = "takeoff"
args = [1]
kwargs = {{ alt_m = {alt} }}
until = "alt(1) > {alt - 0.3}"

[[step]]
name = "setup: the top flies to its offset from the base"
command = "goto"
args = [1, {n}, {e}, {-alt}]
until = "dist(1, {n}, {e}) < 0.3 and speed(1) < 0.3"
retry_s = 0.5

[[step]]
name = "dock: Cobot 1 docks onto Cobot 2 (companion)"
command = "dock"
kwargs = {{ base = 2, top = 1, imu = 1 }}
until = "config() == 'DOCKED' and docked(1) and docked(2)"
timeout_s = 90
retry_s = 1.0
"""
