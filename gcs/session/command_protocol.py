"""The MAVLink command protocol as MAVSDK runs it: send, wait for the COMMAND_ACK, resend.

The send / ack / retry state is ``mavlink_dialect.command_retry.CommandRetry``, the one the
companion uses too: 0.5 s per attempt, 3 retries (4 sends); an IN_PROGRESS ack extends the wait
(3 x the timeout). Here: which ack is the command's (``find_ack``), the reason of a refusal (the
STATUSTEXT the target sent around the ack) and the waiting. ``build(attempt)`` makes each send
(COMMAND_LONG counts ``confirmation`` up; COMMAND_INT resends the same). Runs in the caller's
thread, under the session's condition, which the I/O thread notifies (at most every 2 ms).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from gcs.fleet.events import Kind, Level
from gcs.fleet.fleet import Fleet
from gcs.fleet.tracks import AckRecord
from mavlink_dialect.command_retry import CommandRetry
from mavlink_dialect.generated import shapeshifter as mavlink

from .result import NO_ACK, CommandResult, refused

if TYPE_CHECKING:
    from .session import GcsSession

IN_PROGRESS_FACTOR = 3.0  # an IN_PROGRESS ack gives the target this many ack timeouts more
REASON_WAIT_S = 0.15  # how long a refusal waits for the STATUSTEXT that explains it


def find_ack(
    fleet: Fleet, first: int, sysid: int, compid: int, command: int, gcs_sysid: int
) -> AckRecord | None:
    """The first ack (index >= ``first``) of ``command`` from ``sysid``/``compid`` (0: any) to us.
    A companion that refuses a command for the vehicle it stands before answers as that system's
    onboard computer (``companion/pair/mission_gate.py``): taken too."""
    for a in fleet.acks_since(first):
        if a.command != command or a.sysid != sysid:
            continue
        if compid and a.compid not in (compid, mavlink.MAV_COMP_ID_ONBOARD_COMPUTER):
            continue
        if a.target_system not in (0, gcs_sysid):
            continue
        return a
    return None


def run_command(
    session: GcsSession,
    target_sysid: int,
    target_compid: int,
    command: int,
    build: Callable[[int], Any],
    label: str,
) -> CommandResult:
    """Send ``build(attempt)`` until its COMMAND_ACK comes or the retries run out."""
    target = f"{target_sysid}/{target_compid}"
    if not session.link.peers:
        return refused(label, target, "no system heard yet: nothing to send to")
    t_start = time.monotonic()
    cond = session.condition
    fleet = session.fleet
    retry = CommandRetry(session.ack_timeout_s, session.retries, IN_PROGRESS_FACTOR)
    with cond:
        first_ack = fleet.ack_count
        since_wall = time.time() - 0.05
        ack = None
        if retry.due(time.monotonic()):
            session.send(build(retry.confirmation), target_sysid)
        while ack is None and not retry.done:
            found = find_ack(fleet, first_ack, target_sysid, target_compid, command, session.gcs_sysid)
            if found is not None:
                first_ack = found.index + 1
                if retry.on_ack(found.result, time.monotonic()):
                    ack = found
                continue
            if retry.due(time.monotonic()):  # the wait is over: resend (or, after the last, give up)
                session.send(build(retry.confirmation), target_sysid)
                continue
            if retry.deadline_s is not None:
                remaining = retry.deadline_s - time.monotonic()
                if remaining > 0:
                    cond.wait(remaining)
        elapsed = time.monotonic() - t_start
        if ack is None:
            res = CommandResult(
                label, target, False, NO_ACK, f"no COMMAND_ACK after {retry.attempts} attempts",
                retry.attempts, elapsed,
            )
            session.operator_event(Kind.OPERATOR, Level.WARN, str(res), target_sysid)
            return res
        accepted = ack.result == mavlink.MAV_RESULT_ACCEPTED
        reason = ""
        if not accepted:
            cond.wait_for(lambda: session.texts_since(since_wall, target_sysid) != "", REASON_WAIT_S)
            reason = session.texts_since(since_wall, target_sysid)
        return CommandResult(label, target, accepted, ack.result, reason, retry.attempts, elapsed)
