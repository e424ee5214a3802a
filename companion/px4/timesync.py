"""TIMESYNC with the Cobots: the vehicles' requests answered as PX4 does, and a round-trip probe.

* A request (tc1 = 0) from a vehicle is answered on its link with tc1 = the companion's time in
  ns and the request's ts1. The caller answers it in arrival order, after every frame that came
  before it, so in lockstep the motor commands for the preceding IMU sample are out first.
* Every ``period_s`` the companion asks each Cobot itself (ts1 = its time in ns + index + 1); the
  reply gives the link's round trip (``LinkHealth.rtt_s``). A reply to someone else's request
  (the GCS's) is not ours: the caller forwards it.
"""

from __future__ import annotations

from typing import Any

from companion.px4.messages import Encoder
from companion.px4.vehicle_view import LinkHealth


class Timesync:
    def __init__(self, enc: Encoder, period_s: float) -> None:
        self.enc = enc
        self.period_s = period_s
        self.next_probe_s = 0.0
        self.answered = 0
        self._sent: dict[int, tuple[int, float]] = {}  # Cobot index -> (ts1, sent at)

    def answer(self, msg: Any, now_s: float) -> bytes | None:
        """The reply to a vehicle's request, or None if ``msg`` is a reply (see :meth:`on_reply`)."""
        if msg.tc1 != 0:
            return None
        self.answered += 1
        return self.enc.timesync(max(1, int(now_s * 1e9)), msg.ts1)

    def on_reply(self, index: int, msg: Any, now_s: float, health: LinkHealth) -> bool:
        """Fold in a reply to our probe; False if it answers someone else's request."""
        sent = self._sent.get(index)
        if sent is None or msg.ts1 != sent[0]:
            return False
        health.on_rtt(now_s - sent[1])
        del self._sent[index]
        return True

    def probes(self, now_s: float, count: int) -> list[bytes]:
        """The probes due now, one per Cobot index (empty until the period has passed)."""
        if now_s < self.next_probe_s:
            return []
        self.next_probe_s = now_s + self.period_s
        out = []
        for i in range(count):
            ts1 = int(now_s * 1e9) + i + 1
            self._sent[i] = (ts1, now_s)
            out.append(self.enc.timesync(0, ts1))
        return out
