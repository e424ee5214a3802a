"""Mission files: TOML steps, each an operator command and the condition that ends it.

::

    [mission]
    name = "hop"
    timeout_s = 60            # default vehicle-time limit of a step's condition
    terrain = "sotra-flank"   # optional: the SITL terrain it is written for (``shapeshifter demo``)

    [[step]]
    command = "arm"
    args = [1]                # positional arguments (the Cobot first for Cobot commands)
    until = "armed(1)"

    [[step]]
    command = "takeoff"
    args = [1]
    kwargs = { alt_m = 4.0 }
    until = "alt(1) > 3.5"
    timeout_s = 30
    retry_s = 1.0             # resend every 1 s while the answer is TEMPORARILY_REJECTED

    [[step]]                  # a step without a command only waits
    until = "elapsed() > 2"

    [[step]]                  # a QGroundControl plan: uploaded, then flown in AUTO.MISSION
    plan = "survey.plan"      # relative to the mission file; checked when the mission loads
    args = [1]                # the Cobot (default: the one heard)
    start = true              # default; false only uploads
    until = "mission_done(1)"

    [[step]]                  # the planner's route (its ground map relative to the mission file),
    command = "route"         # then one run of it per step (``go run=I``)
    args = [50.0, 0.5]
    kwargs = { terrain = "sotra-crossing", crr_map = "ground.json" }

    [geofence]                # optional: goto targets and take-offs beyond it are refused locally
    north_m = [-5.0, 50.0]    # world NED about the Home-base, m
    east_m = [-10.0, 10.0]
    max_alt_m = 10.0          # above the Home-base datum

A step fails when its command is refused (after the retries) or its condition does not hold within
``timeout_s`` of vehicle time; the mission stops at the first failure unless the step says
``optional = true``. Everything is checked when the file loads: unknown commands or keys, bad
arguments and conditions are errors naming the step.
"""

from __future__ import annotations

import dataclasses
import math
import time
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gcs.plan.plan_file import Plan, PlanError, load_plan
from gcs.session.session import CommandResult, GcsSession
from mavlink_dialect.generated import shapeshifter as mavlink

from .commands import COMMANDS, UsageError, bind
from .conditions import Condition, ConditionError, Context, parse_condition
from .limits import Geofence, GeofenceError, parse_geofence
from .plan_commands import fly_plan

_STEP_KEYS = {
    "name",
    "command",
    "args",
    "kwargs",
    "until",
    "timeout_s",
    "retry_s",
    "optional",
    "plan",
    "start",
}


class MissionError(ValueError):
    """A mission file that cannot be used; the message names the step and the problem."""


@dataclass(frozen=True, slots=True)
class Step:
    index: int
    name: str
    command: str | None
    args: tuple[Any, ...]
    kwargs: dict[str, Any]
    until: Condition | None
    timeout_s: float
    retry_s: float
    optional: bool
    plan: Plan | None = None  # a plan step: uploaded to args[0] (then flown if ``start``)
    start: bool = True


@dataclass(frozen=True, slots=True)
class Mission:
    name: str
    steps: tuple[Step, ...]
    geofence: Geofence | None = None  # [geofence]: the session's from when the mission runs
    terrain: str | None = None  # [mission] terrain: the SITL terrain it is written for (the demo's)


@dataclass(frozen=True, slots=True)
class StepResult:
    step: Step
    ok: bool
    command: CommandResult | None
    waited_s: float  # vehicle time from the command to the condition (or the timeout)
    reason: str = ""

    def line(self) -> str:
        state = "ok" if self.ok else ("skipped failure" if self.step.optional else "FAILED")
        text = f"step {self.step.index} {self.step.name}: {state}"
        if self.command is not None:
            text += f" [{self.command}]"
        if self.reason:
            text += f" -- {self.reason}"
        return text


@dataclass(frozen=True, slots=True)
class MissionResult:
    mission: Mission
    steps: tuple[StepResult, ...] = field(default=())

    @property
    def ok(self) -> bool:
        return len(self.steps) == len(self.mission.steps) and all(s.ok or s.step.optional for s in self.steps)


def _seconds(value: Any, where: str, key: str, *, zero_ok: bool) -> float:
    """A duration from the file: a finite number > 0 (>= 0 with ``zero_ok``), else a MissionError."""
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or value < 0 or (value == 0 and not zero_ok):
        bound = ">= 0" if zero_ok else "> 0"
        raise MissionError(f"{where}: {key} must be {bound} (a number of seconds), got {value!r}")
    return float(value)


def _plan_step(raw: dict[str, Any], where: str, folder: Path) -> tuple[Plan, bool]:
    if raw.get("command") is not None or raw.get("kwargs"):
        raise MissionError(f"{where}: a plan step takes no command or kwargs (args = [sysid])")
    args = raw.get("args", [])
    sysid_ok = all(isinstance(a, int) and not isinstance(a, bool) and 0 < a < 256 for a in args or [])
    if not isinstance(args, list) or len(args) > 1 or not sysid_ok:
        raise MissionError(f"{where}: args of a plan step must be [sysid] or [], got {args!r}")
    start = raw.get("start", True)
    if not isinstance(start, bool):
        raise MissionError(f"{where}: start must be true or false, got {start!r}")
    path = Path(str(raw["plan"]))
    try:
        plan = load_plan(path if path.is_absolute() else folder / path)
    except PlanError as exc:
        raise MissionError(f"{where}: {exc}") from None
    return plan, start


def _step(raw: Any, index: int, default_timeout_s: float, folder: Path = Path()) -> Step:
    where = f"step {index}"
    if not isinstance(raw, dict):
        raise MissionError(f"{where}: must be a table")
    extra = set(raw) - _STEP_KEYS
    if extra:
        raise MissionError(
            f"{where}: unknown keys {sorted(extra)} (allowed: {', '.join(sorted(_STEP_KEYS))})"
        )
    plan, start = _plan_step(raw, where, folder) if "plan" in raw else (None, True)
    command = raw.get("command")
    args = raw.get("args", [])
    kwargs = raw.get("kwargs", {})
    if not isinstance(args, list) or not isinstance(kwargs, dict):
        raise MissionError(f"{where}: args must be an array and kwargs a table")
    if command is not None:
        if not isinstance(command, str):
            raise MissionError(f"{where}: command must be a name, got {command!r}")
        cmd = COMMANDS.get(command)
        if cmd is None:
            raise MissionError(f"{where}: unknown command {command!r}; known: {', '.join(sorted(COMMANDS))}")
        if command == "route" and isinstance(kwargs.get("crr_map"), str) and kwargs["crr_map"]:
            # a ground map beside the mission file, as a plan step's file
            path = Path(kwargs["crr_map"])
            kwargs = {**kwargs, "crr_map": str(path if path.is_absolute() else (folder / path).resolve())}
        try:
            bind(cmd, args, kwargs)
        except UsageError as exc:
            raise MissionError(f"{where}: {exc}") from None
    until_text = raw.get("until")
    if command is None and until_text is None and plan is None:
        raise MissionError(f"{where}: needs a command, an until condition, or both")
    try:
        until = parse_condition(str(until_text)) if until_text is not None else None
    except ConditionError as exc:
        raise MissionError(f"{where}: {exc}") from None
    timeout_s = _seconds(raw.get("timeout_s", default_timeout_s), where, "timeout_s", zero_ok=False)
    retry_s = _seconds(raw.get("retry_s", 0.0), where, "retry_s", zero_ok=True)
    optional = raw.get("optional", False)
    if not isinstance(optional, bool):
        raise MissionError(f"{where}: optional must be true or false, got {optional!r}")
    default_name = f"{command} {' '.join(str(a) for a in args)}".strip() if command else "wait"
    if plan is not None:
        default_name = f"plan {Path(plan.source).name} {' '.join(str(a) for a in args)}".strip()
    name = str(raw.get("name") or default_name)
    return Step(
        index,
        name,
        command,
        tuple(args),
        dict(kwargs),
        until,
        timeout_s,
        retry_s,
        optional,
        plan,
        start,
    )


def parse_mission(text: str, source: str = "<mission>") -> Mission:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise MissionError(f"{source}: not valid TOML ({exc})") from None
    head = doc.get("mission", {})
    if not isinstance(head, dict):
        raise MissionError(f"{source}: [mission] must be a table, got {head!r}")
    steps = parse_steps(doc.get("step", []), source, head.get("timeout_s", 60.0))
    name = str(head.get("name", Path(source).stem))
    fence = None
    if "geofence" in doc:
        try:
            fence = parse_geofence(doc["geofence"], f"mission {name}")
        except GeofenceError as exc:
            raise MissionError(str(exc)) from None
    terrain = head.get("terrain")
    if terrain is not None and not isinstance(terrain, str):
        raise MissionError(f"{source}: [mission] terrain must be a name, got {terrain!r}")
    return Mission(name, steps, fence, terrain)


def parse_steps(steps_raw: Any, source: str, default_timeout_s: Any = 60.0) -> tuple[Step, ...]:
    """The ``[[step]]`` tables of a mission (TOML, or built as dicts by a command that runs
    steps of its own: ``route_commands.go``), checked as a file's are."""
    if not isinstance(steps_raw, list) or not steps_raw:
        raise MissionError(f"{source}: no [[step]] tables")
    default_timeout = _seconds(default_timeout_s, f"{source}: [mission]", "timeout_s", zero_ok=False)
    folder = Path(source).parent
    return tuple(_step(raw, i + 1, default_timeout, folder) for i, raw in enumerate(steps_raw))


def load_mission(path: str | Path) -> Mission:
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise MissionError(f"{p}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise MissionError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    return parse_mission(text, str(p))


def _run_command(session: GcsSession, step: Step) -> CommandResult:
    if step.plan is not None:
        sysid = str(step.args[0]) if step.args else ""
        return fly_plan(session, sysid, step.plan, step.start)
    assert step.command is not None
    deadline = time.monotonic() + step.timeout_s
    while True:
        res = session.command(step.command, *step.args, **step.kwargs)
        temporary = res.result == mavlink.MAV_RESULT_TEMPORARILY_REJECTED
        if res.accepted or not temporary or step.retry_s <= 0 or time.monotonic() + step.retry_s > deadline:
            return res
        time.sleep(step.retry_s)


def run_step(session: GcsSession, step: Step) -> StepResult:
    start = session.fleet.t_vehicle_s
    res = _run_command(session, step) if step.command is not None or step.plan is not None else None
    if res is not None and not res.accepted:
        return StepResult(step, False, res, 0.0, "command refused")
    if step.until is None:
        return StepResult(step, True, res, 0.0)
    ctx = Context(session.fleet, start)
    met = session.wait_until(lambda _f: step.until.holds(ctx) if step.until else True, step.timeout_s)
    waited = session.fleet.t_vehicle_s - start
    if not met:
        return StepResult(
            step, False, res, waited, f"'{step.until.text}' not met within {step.timeout_s:g} s"
        )
    return StepResult(step, True, res, waited)


def run_mission(
    session: GcsSession,
    mission: Mission,
    on_step: Callable[[StepResult], None] | None = None,
    steps: Sequence[Step] | None = None,
) -> MissionResult:
    """Run the steps in order; stops at the first failure of a step that is not optional. A
    mission's geofence becomes the session's (and stays after the mission)."""
    if mission.geofence is not None:
        session.limits = dataclasses.replace(session.limits, geofence=mission.geofence)
    done: list[StepResult] = []
    for step in steps if steps is not None else mission.steps:
        session.mission_phase(f"{step.index} {step.name}", "step")
        r = run_step(session, step)
        done.append(r)
        if on_step is not None:
            on_step(r)
        if not r.ok and not step.optional:
            break
    session.mission_phase("", "step")
    return MissionResult(mission, tuple(done))
