"""The one command send / ack / retry state machine (MAVSDK's), as the companion and the GCS use it."""

from __future__ import annotations

import pytest

from mavlink_dialect.command_retry import RESULT_TIMEOUT, CommandRetry
from mavlink_dialect.generated import shapeshifter as d


def _sends(retry: CommandRetry, until_s: float, step_s: float = 0.05) -> list[tuple[float, int]]:
    out = []
    t = 0.0
    while t <= until_s and not retry.done:
        if retry.due(t):
            out.append((round(t, 2), retry.confirmation))
        t += step_s
    return out


def test_four_sends_half_a_second_apart_then_timeout() -> None:
    retry = CommandRetry(timeout_s=0.5, retries=3)
    sends = _sends(retry, 5.0)
    assert [c for _, c in sends] == [0, 1, 2, 3]
    assert [t for t, _ in sends] == pytest.approx([0.0, 0.5, 1.0, 1.5], abs=0.051)
    assert retry.result == RESULT_TIMEOUT
    assert retry.attempts == 4
    assert not retry.due(10.0)


def test_in_progress_extends_the_wait_without_a_resend_then_the_final_ack_settles() -> None:
    retry = CommandRetry(timeout_s=0.5, retries=3, in_progress_factor=3.0)
    assert retry.due(0.0)
    assert not retry.on_ack(d.MAV_RESULT_IN_PROGRESS, 0.2)
    assert retry.deadline_s == pytest.approx(1.7)
    assert not retry.due(1.6)  # no resend while the target works on it
    assert retry.on_ack(d.MAV_RESULT_DENIED, 1.65)
    assert retry.result == d.MAV_RESULT_DENIED
    assert not retry.on_ack(d.MAV_RESULT_ACCEPTED, 1.7)  # settled: later acks change nothing
    assert retry.attempts == 1


def test_an_ack_to_a_resend_settles_it() -> None:
    retry = CommandRetry(timeout_s=0.5, retries=3)
    assert retry.due(0.0)
    assert retry.due(0.5)
    assert retry.confirmation == 1
    assert retry.on_ack(d.MAV_RESULT_ACCEPTED, 0.6)
    assert retry.done
    assert not retry.due(5.0)
