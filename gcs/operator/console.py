"""The interactive prompt (``cmd`` with readline completion): every operator command, plus
``status``, ``wait CONDITION [timeout_s]``, ``mission FILE``, ``events on|off`` and ``quit``.

Arguments are positional or ``name=value`` (``takeoff 1 alt_m=5``); each command prints its ack or
its refusal with the reason. Events (mode changes, acks, failsafes, texts) print as they arrive.
"""

from __future__ import annotations

import cmd
import math
import shlex
import sys
from typing import IO, Any

from gcs.fleet.events import Event
from gcs.fleet.names import config_name
from gcs.session.session import GcsSession
from mavlink_dialect import px4_modes

from .commands import COMMANDS, OperatorCommand
from .conditions import FUNCTIONS, ConditionError, Context, parse_condition
from .mission_file import MissionError, StepResult, load_mission, run_mission


def split_args(line: str) -> tuple[list[str], dict[str, str]]:
    """``"1 alt_m=5"`` -> (["1"], {"alt_m": "5"})."""
    args: list[str] = []
    kwargs: dict[str, str] = {}
    for tok in shlex.split(line):
        key, eq, value = tok.partition("=")
        if eq and key.isidentifier():
            kwargs[key] = value
        else:
            args.append(tok)
    return args, kwargs


def status_lines(session: GcsSession) -> list[str]:
    """One line per Cobot and one for the companion."""
    out: list[str] = []
    with session.locked():
        f = session.fleet
        for sysid, t in sorted(f.cobots.items()):
            p = t.p_world_ned_m
            pos = "n/a" if math.isnan(p[0]) else f"NED ({p[0]:.1f}, {p[1]:.1f}, {p[2]:.1f}) m"
            out.append(
                f"Cobot {sysid}: {'ARMED' if t.armed else 'disarmed'} {t.mode:<12} {pos} "
                f"|v| {t.speed_m_s:.2f} m/s battery {t.battery_remaining_pct:.0f}% "
                f"power {t.power_W:.1f} W docked {int(t.dock.docked)}"
            )
        c = f.companion
        if c is not None:
            out.append(
                f"companion {c.sysid}/{c.compid}: {config_name(c.configuration)} base {c.base_sysid} "
                f"top {c.top_sysid} imu {c.imu_sysid} links 0b{c.link_ok:02b} "
                f"rolled {c.rolled_distance_m:.2f} m" + (" SAFETY STOP" if c.safety_stop else "")
            )
        if not out:
            out.append("nothing heard yet")
        counters = session.decoder.counters
        out.append(
            f"link: {counters.messages} messages, {counters.malformed} malformed, {counters.truncated} "
            f"truncated, {counters.unknown_id} unknown ids; vehicle time {f.t_vehicle_s:.2f} s"
        )
    return out


class Console(cmd.Cmd):
    intro = "Shapeshifter GCS. 'help' lists commands, 'help CMD' explains one, Tab completes."
    prompt = "gcs> "

    def __init__(
        self, session: GcsSession, stdin: IO[str] | None = None, stdout: IO[str] | None = None
    ) -> None:
        super().__init__(stdin=stdin, stdout=stdout)
        if stdin is not None:
            self.use_rawinput = False
        self.session = session
        self.show_events = True
        session.on_event.append(self._event)

    def _event(self, ev: Event) -> None:
        if self.show_events:
            self.stdout.write(f"\n  {ev.line()}\n")
            self.stdout.flush()

    def emptyline(self) -> bool:
        return False

    def default(self, line: str) -> None:
        self.stdout.write(f"unknown command {line.split(maxsplit=1)[0]!r}; 'help' lists them\n")

    def run_operator(self, name: str, line: str) -> None:
        try:
            args, kwargs = split_args(line)
        except ValueError as exc:
            self.stdout.write(f"{name}: {exc}\n")
            return
        self.stdout.write(f"{self.session.command(name, *args, **kwargs)}\n")

    def complete_operator(self, cmd_: OperatorCommand, text: str, line: str) -> list[str]:
        position = len(line.split()) - (0 if line.endswith(" ") else 1)
        options: list[str] = []
        if cmd_.targeted and position == 1:
            with self.session.locked():
                options = [str(s) for s in sorted(self.session.fleet.cobots)] + ["all"]
        elif cmd_.name == "mode" and position == 2:
            options = sorted(px4_modes.MODES)
        elif cmd_.name == "roll" and position == 1:
            options = ["rate", "distance"]
        else:
            index = position - (2 if cmd_.targeted else 1)
            if 0 <= index < len(cmd_.params):
                options = [f"{cmd_.params[index].name}="]
        return [o for o in options if o.lower().startswith(text.lower())]

    # -- console-only commands -------------------------------------------------------------

    def do_status(self, _line: str) -> bool:
        """status: each Cobot's mode, position, battery; the companion's configuration; link counters."""
        for line in status_lines(self.session):
            self.stdout.write(line + "\n")
        return False

    def do_wait(self, line: str) -> bool:
        """wait CONDITION [timeout_s]: wait (vehicle time) until the condition holds, e.g.
        wait "alt(1) > 4" 30. Functions: see 'help conditions'."""
        try:
            parts = shlex.split(line)
            timeout = float(parts[1]) if len(parts) > 1 else 60.0
            cond = parse_condition(parts[0])
        except (IndexError, ValueError, ConditionError) as exc:
            self.stdout.write(f"wait: {exc}\n")
            return False
        ctx = Context(self.session.fleet, self.session.fleet.t_vehicle_s)
        ok = self.session.wait_until(lambda _f: cond.holds(ctx), timeout, wall_timeout_s=3.0 * timeout + 2.0)
        self.stdout.write(f"wait: {'met' if ok else 'TIMED OUT'}: {cond.text}\n")
        return False

    def help_conditions(self) -> None:
        self.stdout.write("Condition functions (mission 'until' and 'wait'):\n")
        for _, (_, doc) in sorted(FUNCTIONS.items()):
            self.stdout.write(f"  {doc}\n")

    def do_mission(self, line: str) -> bool:
        """mission FILE.toml: run a mission file step by step (Ctrl-C stops waiting)."""
        try:
            mission = load_mission(line.strip())
        except MissionError as exc:
            self.stdout.write(f"mission: {exc}\n")
            return False

        def show(r: StepResult) -> None:
            self.stdout.write(r.line() + "\n")

        result = run_mission(self.session, mission, on_step=show)
        self.stdout.write(f"mission {mission.name}: {'completed' if result.ok else 'FAILED'}\n")
        return False

    def do_events(self, line: str) -> bool:
        """events on|off: print events as they arrive (default on)."""
        self.show_events = line.strip().lower() != "off"
        return False

    def do_quit(self, _line: str) -> bool:
        """quit: close the GCS (flushes the .tlog and .rrd)."""
        return True

    do_exit = do_quit

    def do_EOF(self, _line: str) -> bool:
        self.stdout.write("\n")
        return True


def _install_operator_commands() -> None:
    for name, c in COMMANDS.items():

        def do(self: Console, line: str, _name: str = name) -> bool:
            self.run_operator(_name, line)
            return False

        def complete(
            self: Console, text: str, line: str, _b: int, _e: int, _c: OperatorCommand = c
        ) -> list[str]:
            return self.complete_operator(_c, text, line)

        do.__doc__ = f"{c.usage}\n    {c.summary}"
        setattr(Console, f"do_{name}", do)
        setattr(Console, f"complete_{name}", complete)


_install_operator_commands()


def run_console(session: GcsSession, stdin: Any = None) -> None:
    console = Console(session, stdin=stdin)
    try:
        console.cmdloop()
    except KeyboardInterrupt:
        sys.stdout.write("\n")
