"""The companion's event loop: links in, router, pair controller, links out.

:class:`Companion` is handed its open links and a clock (never opens a socket itself). One pass
of :meth:`Companion.poll` waits for input (at most ``max_wait_s``), reads every ready link, routes
each frame (:mod:`companion.bridge.router`), decodes only the messages the companion acts on (the
hot ones straight from the checked frame, :mod:`companion.px4.inbound`; the rest with pymavlink),
hands them to the :class:`~companion.pair.controller.PairController`, then runs its periodic work.
Frames are handled in arrival order, so an answer to a vehicle's TIMESYNC is queued after the
motor commands for the IMU sample that preceded it (the lockstep contract with the SITL). What a
pass sends leaves in one datagram per link: the Cobots' as soon as their input is handled (the
motor commands and the lockstep's answers), the GCS's at the end of the pass.

Clocks: :class:`WallClock` (monotonic; hardware, real-time SITL) or :class:`VehicleClock`
(``--lockstep``: the latest HIGHRES_IMU time of either Cobot, so timeouts and periodic work run
on simulated time and a mission runs as fast as the SITL can go).
"""

from __future__ import annotations

import logging
import selectors
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

from companion.airframe.params import Airframe
from companion.bridge.framing import Frame
from companion.bridge.links import Link
from companion.bridge.router import Router
from companion.pair.controller import PairController
from companion.pair.mission_gate import GATED_MSGIDS, MissionGate
from companion.pair.state import PairConfig
from companion.px4.inbound import decode_hot
from mavlink_dialect.generated import shapeshifter as d
from mavlink_dialect.loader import new_codec

from .settings import CompanionSettings

log = logging.getLogger("companion")

# Telemetry the views only need the latest of: decoded at most once per THROTTLE_S per Cobot.
THROTTLED_MSGIDS = frozenset(
    {
        d.MAVLINK_MSG_ID_LOCAL_POSITION_NED,
        d.MAVLINK_MSG_ID_GLOBAL_POSITION_INT,
        d.MAVLINK_MSG_ID_ATTITUDE,
        d.MAVLINK_MSG_ID_SYS_STATUS,
        d.MAVLINK_MSG_ID_BATTERY_STATUS,
        d.MAVLINK_MSG_ID_EXTENDED_SYS_STATE,
    }
)
# What the companion decodes from a Cobot (everything else is only forwarded).
COBOT_MSGIDS = THROTTLED_MSGIDS | frozenset(
    {
        d.MAVLINK_MSG_ID_HEARTBEAT,
        d.MAVLINK_MSG_ID_HIGHRES_IMU,
        d.MAVLINK_MSG_ID_COMMAND_ACK,
        d.MAVLINK_MSG_ID_TIMESYNC,
        d.MAVLINK_MSG_ID_STATUSTEXT,
        d.MAVLINK_MSG_ID_SHAPESHIFTER_DOCK_STATUS,
    }
)
THROTTLE_S = 0.01
TICK_PERIOD_S = 0.002  # periodic work (watchdog, streams, retries) at most this often
READ_BATCH = 32  # datagrams read from one link before handling them
GCS_DISCARD_MAX = 4096  # datagrams of a GCS flood dropped in one pass, at most
GCS_MSGIDS = frozenset(
    {
        d.MAVLINK_MSG_ID_COMMAND_LONG,
        d.MAVLINK_MSG_ID_COMMAND_INT,
        d.MAVLINK_MSG_ID_SHAPESHIFTER_ROLL_SETPOINT,
    }
)


class LatencyLog:
    """Leading IMU frame read -> handled (both motor commands sent): the last 20 000 samples [s]."""

    def __init__(self, keep: int = 20_000) -> None:
        self.keep = keep
        self.samples: list[float] = []
        self.count = 0

    def add(self, seconds: float) -> None:
        self.count += 1
        if len(self.samples) >= self.keep:
            self.samples[self.count % self.keep] = seconds
        else:
            self.samples.append(seconds)

    def summary_us(self) -> dict[str, float]:
        if not self.samples:
            return {"n": 0}
        ys = sorted(self.samples)

        def q(p: float) -> float:
            return round(ys[min(len(ys) - 1, int(p * len(ys)))] * 1e6, 1)

        return {"n": self.count, "p50": q(0.5), "p99": q(0.99), "max": round(ys[-1] * 1e6, 1)}


class Clock(Protocol):
    def now_s(self) -> float: ...


class WallClock:
    def now_s(self) -> float:
        return time.monotonic()


class VehicleClock:
    """Simulated time: the latest vehicle timestamp seen (it never runs backwards).

    A timestamp past ``MAX_S`` is not a vehicle clock (31 years since boot) but a corrupted frame:
    taken, it would stop this clock for good (and with it every timeout: the safety stop's too),
    so it is ignored and counted (``rejected``)."""

    MAX_S = 1e9

    def __init__(self) -> None:
        self.t_s = 0.0
        self.rejected = 0

    def now_s(self) -> float:
        return self.t_s

    def advance(self, t_s: float) -> None:
        if not 0.0 <= t_s <= self.MAX_S:
            self.rejected += 1
            return
        self.t_s = max(self.t_s, t_s)


class Companion:
    def __init__(
        self,
        cobots: Sequence[Link],
        gcs: Link,
        cfg: Airframe,
        settings: CompanionSettings,
        clock: Clock,
    ) -> None:
        if len(cobots) != 2:
            raise ValueError("the companion bridges exactly two Cobots")
        self.cobots = list(cobots)
        self.gcs = gcs
        self.clock = clock
        self.vehicle_clock = clock if isinstance(clock, VehicleClock) else None
        self.router = Router(cobots, gcs, settings.own_sysid, settings.cobot_sysids)
        self.cobot_sysids = settings.cobot_sysids
        self.pair = PairController(cfg, settings, self.router)
        self.mission_gate = MissionGate(settings.cobot_sysids)
        self.decoder = new_codec(settings.own_sysid, settings.own_compid)
        self.decode_errors = 0
        self.throttled = 0
        self._decode_after: dict[tuple[int, int], float] = {}
        self._next_tick_s = -1.0
        self.latency = LatencyLog()
        self.gcs_per_pass = settings.gcs_datagrams_per_pass
        self._gcs_capped = False  # the last pass read the GCS link's cap
        self._selector: selectors.BaseSelector | None = None

    def _decode(self, frame: Frame) -> Any | None:
        try:
            return self.decoder.decode(bytearray(frame.raw))
        except Exception:  # pymavlink raises its own MAVError and struct errors alike
            self.decode_errors += 1
            return None

    def _throttled(self, index: int, msgid: int, now: float) -> bool:
        """Telemetry the views only need the latest of: decoded at most every THROTTLE_S."""
        if msgid not in THROTTLED_MSGIDS:
            return False
        key = (index, msgid)
        if now < self._decode_after.get(key, -1.0):
            self.throttled += 1
            return True
        self._decode_after[key] = now + THROTTLE_S
        return False

    def handle_cobot_frame(self, index: int, frame: Frame) -> None:
        """One frame from Cobot link ``index``: to the pair (if it is that Cobot's) and routed on."""
        msgid = frame.msgid
        if msgid == d.MAVLINK_MSG_ID_HIGHRES_IMU and self.vehicle_clock is not None:
            payload = frame.payload
            if len(payload) >= 8:
                self.vehicle_clock.advance(int.from_bytes(payload[:8], "little") * 1e-6)
        if frame.sysid != self.cobot_sysids[index]:
            self.router.from_cobot(index, frame)  # another system behind that link: only forwarded
            return
        now = self.clock.now_s()
        msg = None
        if msgid in COBOT_MSGIDS and not self._throttled(index, msgid, now):
            msg = decode_hot(frame)
            if msg is None:
                msg = self._decode(frame)
        if msgid == d.MAVLINK_MSG_ID_HIGHRES_IMU:
            # The rolling loop's input: the motor commands go out before the GCS copy does.
            self.pair.on_cobot_frame(index, frame.compid, frame.seq, msg, now)
            self.router.from_cobot(index, frame)
            return
        self.router.from_cobot(index, frame)
        if not self.pair.on_cobot_frame(index, frame.compid, frame.seq, msg, now):
            self.router.send_to_gcs(frame.raw)  # a vehicle's TIMESYNC reply to the GCS's request

    def handle_gcs_frame(self, frame: Frame) -> None:
        if (
            frame.msgid in GATED_MSGIDS
            and self.pair.config != PairConfig.SINGLE_FLIGHT
            and frame.target_system != self.router.own_sysid
            and self._refused_mission(frame)
        ):
            return
        if not self.router.from_gcs(frame) or frame.msgid not in GCS_MSGIDS:
            return
        msg = self._decode(frame)
        if msg is not None:
            self.pair.on_gcs_message(msg, self.clock.now_s())

    def _refused_mission(self, frame: Frame) -> bool:
        """A request that would start a Cobot's mission while the pair is docked: answered here
        (``pair/mission_gate.py``), not forwarded."""
        msg = self._decode(frame)
        if msg is None:
            return False
        answer = self.mission_gate.check(msg, self.pair.config)
        if answer is None:
            return False
        for raw in answer:
            self.router.send_to_gcs(raw)
        log.info("refused a mission request (%s) while %s", msg.get_type(), self.pair.config.name)
        return True

    def _selector_for_links(self) -> selectors.BaseSelector:
        if self._selector is None:
            sel = selectors.DefaultSelector()
            for i, link in enumerate(self.cobots):
                sel.register(link.fileno(), selectors.EVENT_READ, i)
            sel.register(self.gcs.fileno(), selectors.EVENT_READ, -1)
            self._selector = sel
        return self._selector

    def poll(self, max_wait_s: float = 0.005) -> int:
        """Wait up to ``max_wait_s`` for input, handle it, run periodic work; frames handled.

        The Cobot links are served first, then the GCS link, at most ``gcs_datagrams_per_pass``
        datagrams of it; when that cap is hit two passes in a row (a flood, not a burst), what
        is still waiting is read and dropped unparsed (counted: ``links.gcs.rx_dropped``).
        """
        n = 0
        gcs_ready = False
        lead_rx: list[float] = []  # when each leading IMU frame of this pass was read
        ready: list[int] = []
        for key, _ in self._selector_for_links().select(max_wait_s):
            if key.data < 0:
                gcs_ready = True
            else:
                ready.append(key.data)
        if ready and self.vehicle_clock is not None:
            # Lockstep: one Cobot ready, every Cobot link is read. The SITL sends both Cobots'
            # ticks back to back; taking the second in the same pass answers both in one flush
            # (one wake-up of the SITL a tick, not two).
            ready = list(range(len(self.cobots)))
        for index in sorted(ready):
            link = self.cobots[index]
            frames = link.read_frames(READ_BATCH)
            t_rx = time.perf_counter()
            lead = index == self.pair.imu
            for frame in frames:
                self.handle_cobot_frame(index, frame)
                if lead and frame.msgid == d.MAVLINK_MSG_ID_HIGHRES_IMU:
                    lead_rx.append(t_rx)
                n += 1
        self.router.flush_cobots()  # the motor commands and the lockstep's answers first
        if lead_rx:
            t_out = time.perf_counter()
            for t_rx in lead_rx:
                self.latency.add(t_out - t_rx)
        if gcs_ready:
            n += self._serve_gcs()
        now = self.clock.now_s()
        if now >= self._next_tick_s or now < self._next_tick_s - 1.0:
            self._next_tick_s = now + TICK_PERIOD_S
            self.pair.tick(now)
        self.router.flush()
        return n

    def _serve_gcs(self) -> int:
        cap = self.gcs_per_pass
        before = self.gcs.stats.rx_packets
        frames = self.gcs.read_frames(cap)
        for frame in frames:
            self.handle_gcs_frame(frame)
        capped = self.gcs.stats.rx_packets - before >= cap
        if capped and self._gcs_capped:
            self.gcs.discard(GCS_DISCARD_MAX)
        self._gcs_capped = capped
        return len(frames)

    def run(self, should_stop: Callable[[], bool], duration_s: float | None = None) -> None:
        end = None if duration_s is None else time.monotonic() + duration_s
        while not should_stop():
            if end is not None and time.monotonic() >= end:
                break
            self.poll()

    def stats(self) -> dict[str, object]:
        links = {link.name: {**link.stats.as_dict(), **link.splitter.stats.as_dict()} for link in self.cobots}
        links[self.gcs.name] = {**self.gcs.stats.as_dict(), **self.gcs.splitter.stats.as_dict()}
        out: dict[str, object] = {
            "router": self.router.stats.as_dict(),
            "links": links,
            "decode_errors": self.decode_errors,
            "decodes_throttled": self.throttled,
            "missions_refused": self.mission_gate.refused,
            "imu_to_motor_commands_us": self.latency.summary_us(),
            "controller": self.pair.counters_dict(),
        }
        if self.vehicle_clock is not None:
            out["vehicle_clock_rejected"] = self.vehicle_clock.rejected
        signed = {lk.name: lk.signing.stats.as_dict() for lk in (*self.cobots, self.gcs) if lk.signing}
        if signed:
            out["signing"] = signed
        return out

    def close(self) -> None:
        if self._selector is not None:
            self._selector.close()
        for link in (*self.cobots, self.gcs):
            link.close()
