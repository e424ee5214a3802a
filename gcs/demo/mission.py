"""The demo's mission: the shipped mission file, grouped into phases, fitted to the demo's options.

The mission is an ordinary GCS mission file (``gcs/missions/titan_demo.toml``, the format of
:mod:`gcs.operator.mission_file`), so an operator can run the same steps by hand with
``shapeshifter gcs --mission``. Each step's name starts with its phase (``"roll: ..."``); a step
without a prefix belongs to the phase before it. :func:`fit_mission` sets the roll step's distance
and rate and scales the timeouts of the roll and return phases with the distance; a mission without
one (``titan_crossing.toml``: a planned route whose ``go run=I`` steps roll and fly) is run as written.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path

from gcs.operator.mission_file import Mission, MissionError, Step, load_mission, parse_mission

MAX_ROLL_DISTANCE_M = 5_000.0
MAX_ROLL_RATE_RAD_S = 4.0  # the companion's RollLimits.max_rate_rad_s


@dataclass(frozen=True, slots=True)
class PhaseInfo:
    title: str
    kind: str  # gcs.demo.report.KINDS


PHASES: dict[str, PhaseInfo] = {
    "survey": PhaseInfo("take off from the Home-base and survey", "fly"),
    "dock": PhaseInfo("the base lands, the top docks onto it", "dock"),
    "roll": PhaseInfo("roll up the gentle slope toward the summit", "roll"),
    "undock": PhaseInfo("undock", "undock"),
    "return": PhaseInfo("fly back to the Home-base and land", "fly"),
}
SCALED_PHASES = ("roll", "return")  # their timeouts grow with the roll distance


def phase_info(key: str) -> PhaseInfo:
    return PHASES.get(key, PhaseInfo(key, "other"))


def default_mission_text() -> str:
    return resources.files("gcs").joinpath("missions/titan_demo.toml").read_text(encoding="utf-8")


def load_demo_mission(path: Path | None) -> Mission:
    """The given mission file, or the shipped ``titan_demo.toml``; MissionError if unusable."""
    if path is not None:
        return load_mission(path)
    return parse_mission(default_mission_text(), "gcs/missions/titan_demo.toml")


def phase_of(step: Step, previous: str) -> str:
    head, sep, _ = step.name.partition(":")
    return head.strip() if sep and head.strip() else previous


def phases(mission: Mission) -> list[tuple[str, tuple[Step, ...]]]:
    """The steps grouped by phase, in order (a phase name that comes back starts a new group)."""
    groups: list[tuple[str, list[Step]]] = []
    current = "mission"
    for step in mission.steps:
        current = phase_of(step, current)
        if not groups or groups[-1][0] != current:
            groups.append((current, []))
        groups[-1][1].append(step)
    return [(key, tuple(steps)) for key, steps in groups]


def find_roll_step(mission: Mission) -> Step | None:
    for step in mission.steps:
        if step.command == "roll" and step.args and str(step.args[0]).lower() == "distance":
            return step
    return None


def roll_step(mission: Mission) -> Step:
    step = find_roll_step(mission)
    if step is None:
        raise MissionError(f"{mission.name}: no 'roll distance' step to set the roll distance on")
    return step


def go_run(step: Step) -> int:
    """The run of the route a ``go run=I`` step carries out (0: not such a step)."""
    if step.command != "go":
        return 0
    run = step.kwargs.get("run", step.args[0] if step.args else 0)
    return int(run) if isinstance(run, int) else 0


def planned_roll_m(mission: Mission) -> float:
    return float(roll_step(mission).args[1])


def check_roll(distance_m: float, rate_rad_s: float) -> None:
    if not (math.isfinite(distance_m) and 0.0 < distance_m <= MAX_ROLL_DISTANCE_M):
        raise ValueError(f"--roll-distance-m must be in (0, {MAX_ROLL_DISTANCE_M:g}] m, got {distance_m}")
    if not (math.isfinite(rate_rad_s) and 0.0 < rate_rad_s <= MAX_ROLL_RATE_RAD_S):
        raise ValueError(f"--roll-rate-rad-s must be in (0, {MAX_ROLL_RATE_RAD_S:g}] rad/s, got {rate_rad_s}")


def fit_mission(mission: Mission, roll_distance_m: float, roll_rate_rad_s: float) -> Mission:
    """The mission with the roll distance and rate set; roll/return timeouts scaled by the distance.
    A mission without a ``roll distance`` step (a planned route: its runs roll) is left as it is."""
    check_roll(roll_distance_m, roll_rate_rad_s)
    if find_roll_step(mission) is None:
        return mission
    target = roll_step(mission)
    scale = max(1.0, roll_distance_m / planned_roll_m(mission))
    out: list[Step] = []
    current = "mission"
    for original in mission.steps:
        step = original
        current = phase_of(step, current)
        if step.index == target.index:
            args = (step.args[0], roll_distance_m, *step.args[2:])
            name = step.name.replace(f"{planned_roll_m(mission):g} m", f"{roll_distance_m:g} m")
            step = replace(step, args=args, kwargs={**step.kwargs, "rate_rad_s": roll_rate_rad_s}, name=name)
        if current in SCALED_PHASES and scale > 1.0:
            step = replace(step, timeout_s=step.timeout_s * scale)
        out.append(step)
    return replace(mission, steps=tuple(out))


def estimate_vehicle_s(roll_distance_m: float, roll_rate_rad_s: float, radius_m: float) -> float:
    """A rough vehicle-time length of the demo mission, for the progress bar only."""
    roll_s = roll_distance_m / (roll_rate_rad_s * radius_m) + 3.0
    return 45.0 + 40.0 + roll_s + 20.0 + 25.0 + roll_distance_m / 1.1
