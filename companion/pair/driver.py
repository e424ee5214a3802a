"""Carrying out what the docking and undocking sequencers ask for (their actions are values).

Every ``procedure_period_s`` the running :class:`~companion.pair.procedures.Sequencer` is stepped with
both Cobots' views and the pair's sensed roll; each action it returns is done here: a command
(sent with retries, its outcome handed back to the sequencer), an offboard target (the stream
retargeted or stopped), motor hold, a rate for the rolling loop, direct rotor speeds, a report.
When it finishes, the pair enters the configuration its outcome leads to.
"""

from __future__ import annotations

from mavlink_dialect import loader

from .core import PairCore
from .procedures import (
    Command,
    DirectSpeeds,
    Docking,
    Finished,
    MotorHold,
    Offboard,
    PairSense,
    RateControl,
    Report,
    Sequencer,
)
from .state import PairConfig

# Undocking phases before the top Cobot has left the base: a failure there leaves the pair DOCKED.
UNDOCK_PHASES_STILL_DOCKED = ("upright", "release", "disarm_base", "lift")
# ... and those after the PEMs were told to release: they are engaged again before it is DOCKED
# (a released interface holds nothing once the pair rolls the top off its upright).
UNDOCK_PHASES_PEMS_RELEASED = ("release", "disarm_base", "lift")


class ProcedureDriver(PairCore):
    def _run_procedure(self, now_s: float) -> None:
        proc = self.procedure
        assert proc is not None
        sense = PairSense(self.roll.angle_rad, self.omega_P)
        for action in proc.step(now_s, self.views, sense):
            if isinstance(action, Command):
                self._command(proc, action.index, action.command, action.params, action.tag)
            elif isinstance(action, Offboard):
                if action.setpoint is None:
                    self.streams[action.index].stop()
                else:
                    self.streams[action.index].set(action.setpoint, now_s)
            elif isinstance(action, MotorHold):
                self.motor_hold[action.index] = action.hold
            elif isinstance(action, RateControl):
                self.rate_procedure = action.omega_des_P_rad_s
            elif isinstance(action, DirectSpeeds):
                if action.speeds_rad_s is None:
                    self.direct_speeds.pop(action.index, None)
                else:
                    self.direct_speeds[action.index] = action.speeds_rad_s
            elif isinstance(action, Report):
                self.report(action.text, action.severity)
            elif isinstance(action, Finished):
                self._procedure_finished(proc, action, now_s)

    def _procedure_finished(self, proc: Sequencer, fin: Finished, now_s: float) -> None:
        self.procedure = None
        self.rate_procedure = None
        if isinstance(proc, Docking):
            if fin.ok:
                self._enter(PairConfig.DOCKED, now_s, fin.reason)
            else:
                self._abort_docking(now_s, fin.reason)
        elif fin.ok:
            self._enter(PairConfig.SINGLE_FLIGHT, now_s, fin.reason)
        elif proc.phase in UNDOCK_PHASES_STILL_DOCKED:
            if proc.phase in UNDOCK_PHASES_PEMS_RELEASED:
                for i in (self.top, self.base):
                    tag = f"PEMs of Cobot {self.views[i].sysid} engaged again"
                    self._command(None, i, loader.CMD_PEM, (1.0, 0.0), tag)
                self.report("undocking: the pair stays latched, PEMs of both Cobots engaged again")
            self._enter(PairConfig.DOCKED, now_s, fin.reason)
        else:
            self._enter(PairConfig.SINGLE_FLIGHT, now_s, fin.reason)
