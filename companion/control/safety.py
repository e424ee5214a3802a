"""Rolling watchdog (pure): a link or the leading IMU is lost when samples go missing, not late.

What the companion watches while the rolling loop runs, and when it calls a fault
(:class:`WatchdogLimits`, ``CompanionSettings.watchdog``):

* **a Cobot's link**: no message from Cobot k while the other Cobot's HIGHRES_IMU went on for
  more than ``link_timeout_s`` of that Cobot's own time (its ``time_usec``: about 50 samples at
  250 Hz), or more if the link has been late lately (below); or no message from it for
  ``silence_s`` on the companion's clock;
* **the leading IMU**: no HIGHRES_IMU from it while the other Cobot's went on for more than
  ``imu_timeout_s`` of that Cobot's time (50 samples); or more than ``window_missing_max`` of
  its samples missing over the last ``window_s`` of its own time (gaps in ``time_usec``: loss on
  the link); or none for ``silence_s`` on the companion's clock.

Why judged on samples: on a loaded machine the producer of both streams (the SITL; on hardware
the companion's own process, or a USB hub) stalls for a while and then goes on; a stall delays
every stream alike and loses no sample (measured: a real-time SITL on 2 shared cores at load
5-7 stalled up to 0.58 s, 9 gaps > 50 ms per minute, none of them a missing ``time_usec``; at
load 20 with impaired links, more than 1 s). A lost link loses one stream's samples while the
other Cobot's go on. Only ``silence_s`` is judged on the companion's clock: it catches both
streams gone at once, and must exceed the longest stall to be expected (2 s by default).

A link whose latency varies (jitter, a loaded proxy or radio) delivers one stream late while
the other goes on, then catches up: a quiet that ends with the stream back and (almost) no
sample missing in its own time is its lateness (an outage, back with samples missing, is not), and
the relative timeouts follow it (``lateness_margin`` x the worst one lately, between the base
timeout and ``lateness_cap_s``), as TCP's retransmission timeout follows its round trip. A clean
link keeps the base 0.2 s; with 10 % loss and 50 +- 20 ms on both links at load 18, quiets of
0.6-0.8 s were seen and the timeouts went to their 1 s cap.

Limits (what is not caught quickly): with both links lost together, or the other Cobot not
streaming its IMU, only ``silence_s`` applies; the other link's frames are handled in batches
(at most 32 datagrams a link per pass), so ``imu_timeout_s`` must exceed a batch's worth of the
other's samples (~70 ms at 250 Hz with full telemetry), and the difference in latency between
the two links (with 50 +- 20 ms on each, order kept, 0.11 s was seen).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field

CREDIT_PERIODS = 4  # a sample of one stream counts at most this many IMU periods against another
CATCH_UP_MISSING = 2  # a stream back with at most this many samples missing was late, not lost


@dataclass(frozen=True, slots=True)
class WatchdogLimits:
    link_timeout_s: float = 0.2  # a Cobot quiet while the other's IMU went on this long (its time)
    imu_timeout_s: float = 0.2  # the leading IMU missing while the other's went on this long
    window_s: float = 0.5  # of the leading IMU's own time, for its count of missing samples
    window_missing_max: float = 0.5  # fraction of the window's expected samples
    silence_s: float = 2.0  # nothing (from a Cobot / its IMU) on the companion's clock
    imu_interval_s: float = 0.004  # the IMU stream asked of each Cobot (250 Hz): the first guess
    # The two timeouts above are the least; a stream that has been late (and then came back) gets
    # ``lateness_margin`` x its worst lateness lately (decaying over ``lateness_memory_s``), at
    # most ``lateness_cap_s``: as TCP's retransmission timeout follows the round trip it sees.
    lateness_margin: float = 3.0
    lateness_cap_s: float = 1.0
    lateness_memory_s: float = 60.0

    def __post_init__(self) -> None:
        names = ("link_timeout_s", "imu_timeout_s", "window_s", "silence_s", "imu_interval_s")
        for name in (*names, "lateness_margin", "lateness_cap_s", "lateness_memory_s"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ValueError(f"watchdog {name} must be finite and > 0, got {v}")
        if not 0.0 < self.window_missing_max <= 1.0:
            raise ValueError(f"watchdog window_missing_max must be in (0, 1], got {self.window_missing_max}")


@dataclass(slots=True)
class _Stream:
    """One Cobot as the watchdog sees it."""

    last_rx_s: float | None = None  # any message (companion clock)
    last_imu_rx_s: float | None = None  # its HIGHRES_IMU (companion clock)
    last_imu_us: int | None = None  # its HIGHRES_IMU (its own clock)
    quiet_link_s: float = 0.0  # the other Cobots' IMU time since its last message
    quiet_imu_s: float = 0.0  # the other Cobots' IMU time since its last IMU
    window: deque[tuple[int, int]] = field(default_factory=deque)  # (time_us, samples missing before it)
    window_missing: int = 0
    period_us: float = 0.0  # the stream's period: the shortest step lately (loss only lengthens one)
    late_s: float = 0.0  # its worst lateness lately (a quiet that ended with it back), decaying
    late_at_s: float = 0.0  # companion clock of ``late_s``


class PairWatch:
    """Both Cobots' streams, fed with what arrives; asked for a fault while the loop runs."""

    def __init__(self, limits: WatchdogLimits, sysids: Sequence[int]) -> None:
        self.limits = limits
        self.sysids = tuple(sysids)
        self._s = [_Stream() for _ in self.sysids]
        self._by: list[int] = [0] * len(self.sysids)  # whose time the quiet was counted in
        self.missing_samples = [0] * len(self.sysids)  # gaps in time_usec, counted in all
        self.longest_gap_s = [0.0] * len(self.sysids)  # between two IMU arrivals (companion clock)
        self.longest_quiet_s = [0.0] * len(self.sysids)  # its IMU missing, in the other's time

    def _late(self, s: _Stream, quiet_s: float, now_s: float) -> None:
        """A quiet of ``quiet_s`` just ended (the stream is back): remember how late it was."""
        if quiet_s > self.limits.link_timeout_s * 0.25:
            s.late_s = max(self._late_now(s, now_s), quiet_s)
            s.late_at_s = now_s

    def _late_now(self, s: _Stream, now_s: float) -> float:
        return s.late_s * math.exp(-max(0.0, now_s - s.late_at_s) / self.limits.lateness_memory_s)

    def timeout_s(self, index: int, now_s: float, base_s: float) -> float:
        """The relative timeout for Cobot ``index`` now: ``base_s``, or more if it has been late."""
        lim = self.limits
        return min(
            lim.lateness_cap_s, max(base_s, lim.lateness_margin * self._late_now(self._s[index], now_s))
        )

    def on_message(self, index: int, now_s: float) -> None:
        """Any frame from Cobot ``index``'s own system."""
        s = self._s[index]
        s.last_rx_s = now_s
        s.quiet_link_s = 0.0

    def on_imu(self, index: int, time_us: int, now_s: float) -> None:
        """One HIGHRES_IMU from Cobot ``index`` (also call :meth:`on_message`)."""
        lim = self.limits
        s = self._s[index]
        last = s.last_imu_us
        advance_s = 0.0
        missing = 0
        if last is not None and time_us > last:
            step_us = time_us - last
            # The period: snaps down to a shorter step, creeps up 1% a sample (a slower stream).
            p = s.period_us * 1.01 if s.period_us > 0.0 else float(step_us)
            s.period_us = period_us = min(p, float(step_us))
            advance_s = min(step_us * 1e-6, lim.silence_s)  # a jump (reboot) counts once
            missing = max(0, round(step_us / period_us) - 1)
            self.missing_samples[index] += missing
            s.window.append((time_us, missing))
            s.window_missing += missing
            horizon_us = time_us - int(lim.window_s * 1e6)
            while s.window and s.window[0][0] <= horizon_us:
                s.window_missing -= s.window.popleft()[1]
        if last is None or time_us > last:
            s.last_imu_us = time_us
        if s.last_imu_rx_s is not None:
            self.longest_gap_s[index] = max(self.longest_gap_s[index], now_s - s.last_imu_rx_s)
        s.last_imu_rx_s = now_s
        if s.quiet_imu_s > 0.0 and missing <= CATCH_UP_MISSING:
            # Back with (almost) nothing missing in its own time: it was late, not lost.
            self._late(s, s.quiet_imu_s, now_s)
        s.quiet_imu_s = 0.0
        s.quiet_link_s = 0.0
        if advance_s > 0.0:
            # What the others missed is this stream's time while it was there: a gap in it (its
            # own outage) is not the others' silence, so one sample counts at most a few periods.
            credit_s = min(advance_s, CREDIT_PERIODS * period_us * 1e-6)
            for k, other in enumerate(self._s):
                if k != index:
                    other.quiet_link_s += credit_s
                    other.quiet_imu_s += credit_s
                    self._by[k] = index
                    self.longest_quiet_s[k] = max(self.longest_quiet_s[k], other.quiet_imu_s)

    # ------------------------------------------------------------------ judgements
    def link_lost(self, index: int, now_s: float) -> str | None:
        s, lim, sysid = self._s[index], self.limits, self.sysids[index]
        if s.last_rx_s is None:
            return f"no message from Cobot {sysid} yet"
        limit = self.timeout_s(index, now_s, lim.link_timeout_s)
        if s.quiet_link_s > limit:
            return (
                f"link to Cobot {sysid} quiet for {s.quiet_link_s:.2f} s of Cobot "
                f"{self.sysids[self._by[index]]}'s time (limit {limit:.2f})"
            )
        quiet = now_s - s.last_rx_s
        if quiet > lim.silence_s:
            return f"link to Cobot {sysid} quiet for {quiet:.2f} s (limit {lim.silence_s:.2f})"
        return None

    def imu_lost(self, index: int, now_s: float, who: str = "Cobot") -> str | None:
        """Why Cobot ``index``'s IMU cannot clock the loop, or None (``who`` names it)."""
        s, lim, sysid = self._s[index], self.limits, self.sysids[index]
        if s.last_imu_rx_s is None:
            return f"no IMU from {who} {sysid}"
        limit = self.timeout_s(index, now_s, lim.imu_timeout_s)
        if s.quiet_imu_s > limit:
            return (
                f"IMU of {who} {sysid} stale: missing for {s.quiet_imu_s:.3f} s of Cobot "
                f"{self.sysids[self._by[index]]}'s time (limit {limit:.3f})"
            )
        silent = now_s - s.last_imu_rx_s
        if silent > lim.silence_s:
            return f"IMU of {who} {sysid} stale: none for {silent:.2f} s (limit {lim.silence_s:.2f})"
        expected = lim.window_s * 1e6 / (s.period_us or lim.imu_interval_s * 1e6)
        if s.window_missing > lim.window_missing_max * expected:
            return (
                f"IMU of {who} {sysid} stale: {s.window_missing} of {expected:.0f} samples missing "
                f"in {lim.window_s:.2f} s (limit {lim.window_missing_max:.0%})"
            )
        return None

    def fault(self, now_s: float, lead: int) -> str | None:
        """Why the rolling loop must stop now (a safety stop), or None."""
        for i in range(len(self._s)):
            why = self.link_lost(i, now_s)
            if why is not None:
                return f"safety stop: {why}"
        why = self.imu_lost(lead, now_s, "leading Cobot")
        if why is not None:
            return f"safety stop: {why}"
        return None

    def reachable(self, index: int, now_s: float) -> bool:
        """Cobot ``index``'s IMU is fresh: a loop may run on it (a brake after a fault)."""
        return self.imu_lost(index, now_s) is None and self.link_lost(index, now_s) is None
