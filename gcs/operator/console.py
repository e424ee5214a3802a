"""The interactive prompt (``cmd`` with readline completion): every operator command, plus
``status [N]``, ``wait CONDITION [timeout_s]``, ``mission FILE``, ``limits``, ``events on|off`` and
``quit``.

Arguments are positional or ``name=value`` (``takeoff 1 alt_m=5``); each command prints its ack or
its refusal with the reason. Events (mode changes, acks, failsafes, texts, alarms) print as they
arrive. Ctrl-C cancels the command or wait that runs and stops every setpoint stream; it never
closes the console (``quit`` or Ctrl-D does, and asks first while a Cobot is armed). The history
is kept in ``~/.shapeshifter_gcs_history`` (``$SHAPESHIFTER_GCS_HISTORY``).
"""

from __future__ import annotations

import cmd
import contextlib
import math
import os
import shlex
import signal
import threading
from pathlib import Path
from typing import IO, Any

from gcs.fleet.events import Event
from gcs.fleet.names import config_name
from gcs.session.session import GcsSession
from mavlink_dialect import px4_modes
from shapeshifter.stop_signals import Stopped

from .commands import COMMANDS, OperatorCommand
from .conditions import FUNCTIONS, ConditionError, Context, parse_condition
from .limits import change_limits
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


HISTORY_ENV = "SHAPESHIFTER_GCS_HISTORY"
HISTORY_LINES = 1000


def history_path() -> Path:
    return Path(os.environ.get(HISTORY_ENV) or Path.home() / ".shapeshifter_gcs_history")


def cobot_lines(session: GcsSession, sysid: int) -> list[str]:
    """``status N``: one Cobot in detail (landed state, voltage, heartbeat age, docking)."""
    from gcs.fleet.names import landed_name
    from gcs.recording.tlog import wall_time_us

    with session.locked():
        f = session.fleet
        t = f.cobots.get(sysid)
        if t is None:
            heard = ", ".join(str(k) for k in sorted(f.cobots)) or "none yet"
            return [f"status: no Cobot {sysid} heard (heard: {heard})"]
        age = wall_time_us() * 1e-6 - t.last_heartbeat_wall_s if t.heartbeats else math.nan
        d = t.dock
        dock = "docked" if d.docked else "PEMs " + "/".join("on" if e else "off" for e in d.pem_engaged)
        dock += f" to Cobot {d.partner_sysid}" if d.partner_sysid else ""
        dock += ", docking pose" if d.dock_pose else ""
        comp = f.companion
        phase = config_name(comp.configuration) if comp is not None else "no companion"
        stats = f.links.get((sysid, 1))
        lost = f"{stats.lost} lost of {stats.received + stats.lost}" if stats is not None else "n/a"
        alarms = f.alarms.standing(sysid)
        extra = []
        goal = f.goals.active.get(sysid)
        if goal is not None:
            g = goal.target_ned_m
            to = f" to N {g[0]:.1f} E {g[1]:.1f} D {g[2]:.1f} m" if goal.what == "goto" else ""
            extra.append(f"  flying: {goal.what}{to}, since {t.t_vehicle_s - goal.t_start_s:.1f} s")
        if comp is not None and sysid in (comp.base_sysid, comp.top_sysid):
            said = next((text for (_w, s, _sev, text) in reversed(f.texts) if s == comp.sysid), "")
            extra += [f"  companion (docking phase): {said}"] if said else []
        return [
            f"Cobot {sysid}: {t.mode}, {'ARMED' if t.armed else 'disarmed'}, "
            f"{landed_name(t.landed_state).lower().replace('_', ' ')}, alt {t.altitude_m:.2f} m, "
            f"|v| {t.speed_m_s:.2f} m/s",
            f"  battery {t.battery_remaining_pct:.0f} % {t.battery_voltage_V:.2f} V, power {t.power_W:.1f} W",
            f"  heartbeat {age:.1f} s ago, packets {lost}",
            f"  dock: {dock}; pair: {phase}",
            *extra,
            *([f"  {mission}"] if (mission := f.missions.get(sysid).line()) else []),
            *(f"  ALARM {a}" for a in alarms),
        ]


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
        out.append(session.limits.describe(f))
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
        self._out_lock = threading.Lock()
        self._at_prompt = False  # reading a line: an event draws the prompt again below itself
        session.on_event.append(self._event)

    def _event(self, ev: Event) -> None:
        """An event from the I/O thread: printed above the prompt, which is then drawn again with
        what was typed so far (readline's line buffer)."""
        if not self.show_events:
            return
        typed = ""
        if self.use_rawinput:
            with contextlib.suppress(ImportError):
                import readline

                typed = readline.get_line_buffer()
        with self._out_lock:
            self.stdout.write(f"\r\x1b[K  {ev.line()}\n" if self.use_rawinput else f"\n  {ev.line()}\n")
            if self.use_rawinput and self._at_prompt:
                self.stdout.write(self.prompt + typed)
            self.stdout.flush()

    def precmd(self, line: str) -> str:
        self._at_prompt = False  # the line is in: a command runs, events print without a prompt
        return line

    # -- the loop: Ctrl-C cancels, never leaves ----------------------------------------------

    def cmdloop(self, intro: Any = None) -> None:
        first = True
        while True:
            try:
                super().cmdloop(intro if first else "")
                return
            except Stopped:
                raise  # SIGTERM/SIGHUP: the program stops
            except KeyboardInterrupt:
                first = False
                self.interrupted()

    def interrupted(self) -> None:
        """Ctrl-C: the command or wait that ran is given up and every setpoint stream stopped."""
        stopped = [k for k in self.session.streams() if self.session.stop_stream(k)]
        what = f"; setpoint streams stopped: {', '.join(stopped)}" if stopped else ""
        self.stdout.write(f"\ninterrupted{what} (quit or Ctrl-D leaves)\n")

    def preloop(self) -> None:
        self._at_prompt = True
        if not self.use_rawinput:
            return
        with contextlib.suppress(ImportError, OSError):
            import readline

            readline.set_history_length(HISTORY_LINES)
            path = history_path()
            if path.is_file():
                readline.read_history_file(str(path))

    def postcmd(self, stop: bool, line: str) -> bool:
        self._at_prompt = not stop
        if self.use_rawinput and line.strip() and line != "EOF":
            with contextlib.suppress(ImportError, OSError):
                import readline

                path = history_path()
                readline.set_history_length(HISTORY_LINES)
                readline.write_history_file(str(path))
        return stop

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
        words = line.split()
        if words and not line.endswith(" ") and "=" in words[-1]:
            return []  # after "alt_m=" comes a value: nothing to offer (not "alt_m=" again)
        position = len(words) - (0 if line.endswith(" ") else 1)
        options: list[str] = []
        if cmd_.targeted and position == 1:
            with self.session.locked():
                options = [str(s) for s in sorted(self.session.fleet.cobots)] + ["all"]
        elif cmd_.name == "mode" and position == 2:
            options = sorted(px4_modes.MODES)
        elif cmd_.name == "roll" and position == 1:
            options = ["rate", "distance"]
        elif cmd_.name == "plan" and position == 1:
            options = ["upload", "download", "clear", "show"]
        else:
            index = position - (2 if cmd_.targeted else 1)
            if 0 <= index < len(cmd_.params):
                options = [f"{cmd_.params[index].name}="]
        return [o for o in options if o.lower().startswith(text.lower())]

    # -- console-only commands -------------------------------------------------------------

    def do_status(self, line: str) -> bool:
        """status [N]: each Cobot's mode, position, battery; the companion's configuration; link
        counters. status N: Cobot N in detail (landed state, voltage, heartbeat age, docking)."""
        arg = line.strip()
        if arg:
            try:
                lines = cobot_lines(self.session, int(arg))
            except ValueError:
                lines = [f"status: a Cobot's sysid, got {arg!r}"]
        else:
            lines = status_lines(self.session)
        for text in lines:
            self.stdout.write(text + "\n")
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
        self.stdout.write(f"waiting up to {timeout:g} s (vehicle time) for {cond.text}; Ctrl-C cancels\n")
        self.stdout.flush()
        ok = self.session.wait_until(lambda _f: cond.holds(ctx), timeout, wall_timeout_s=3.0 * timeout + 2.0)
        self.stdout.write(f"wait: {'met' if ok else 'TIMED OUT'}: {cond.text}\n")
        return False

    def help_conditions(self) -> None:
        self.stdout.write("Condition functions (mission 'until' and 'wait'):\n")
        for _, (_, doc) in sorted(FUNCTIONS.items()):
            self.stdout.write(f"  {doc}\n")

    def do_mission(self, line: str) -> bool:
        """mission FILE.toml: run a mission file step by step (Ctrl-C stops waiting).
    mission start|pause [sysid]: fly the uploaded mission (AUTO.MISSION) / hold (AUTO.LOITER).
    mission current SEQ [sysid]: go on from item SEQ (MISSION_SET_CURRENT)."""
        if line.split()[:1] in (["start"], ["pause"], ["current"]):
            self.run_operator("mission", line)
            return False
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

    def do_limits(self, line: str) -> bool:
        """limits [goto_max_m=M] [max_alt_m=M] [fence=off]: show or change the local limits
        (commands beyond them are refused before sending unless 'force' is among their words)."""
        try:
            args, kwargs = split_args(line)
            self.session.limits = change_limits(self.session.limits, args, kwargs)
        except ValueError as exc:
            self.stdout.write(f"limits: {exc}\n")
            return False
        with self.session.locked():
            self.stdout.write(self.session.limits.describe(self.session.fleet) + "\n")
        return False

    def do_events(self, line: str) -> bool:
        """events on|off: print events as they arrive (default on)."""
        self.show_events = line.strip().lower() != "off"
        return False

    def do_quit(self, line: str) -> bool:
        """quit [force]: close the GCS (flushes the .tlog and .rrd); asks first while a Cobot is armed."""
        with self.session.locked():
            armed = [s for s, t in sorted(self.session.fleet.cobots.items()) if t.armed]
        if not armed or line.strip() == "force":
            return True
        who = ", ".join(f"Cobot {s}" for s in armed)
        self.stdout.write(f"{who} {'is' if len(armed) == 1 else 'are'} armed; leave the GCS anyway? [y/N] ")
        self.stdout.flush()
        try:
            answer = input() if self.use_rawinput else self.stdin.readline()
        except (EOFError, KeyboardInterrupt):
            answer = ""
        if self.use_rawinput and answer:  # the answer is not a command: keep it out of the history
            with contextlib.suppress(ImportError, ValueError):
                import readline

                readline.remove_history_item(readline.get_current_history_length() - 1)
        if answer.strip().lower() in ("y", "yes"):
            return True
        self.stdout.write("staying\n")
        return False

    do_exit = do_quit

    def do_EOF(self, _line: str) -> bool:
        self.stdout.write("\n")
        return self.do_quit("")


def _install_operator_commands() -> None:
    for name, c in COMMANDS.items():
        if f"do_{name}" in Console.__dict__:  # the console's own (``mission``: files too) stays
            continue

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
    """The console on this terminal. While it runs, Ctrl-C (SIGINT) raises KeyboardInterrupt each
    time (the console cancels the running command); the program's own handler is put back after."""
    console = Console(session, stdin=stdin)
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.default_int_handler) if main else None
    try:
        console.cmdloop()
    finally:
        if main and old is not None:
            signal.signal(signal.SIGINT, old)
