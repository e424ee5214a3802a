"""Lockstep with the real ``shapeshifter sitl`` subprocess: simulated time advances one 4 ms tick per
TIMESYNC reply, free-runs when the client goes quiet, locks again when it answers, and is
deterministic for a seed; plus the time modes (``--speed``) and the CLI's ready/stopped lines."""

from __future__ import annotations

import itertools
import select
import socket
import time
from collections.abc import Callable
from typing import Any

import pytest

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.sitl_process import SitlProcess

pytestmark = pytest.mark.sitl
TICK_NS = 4_000_000


class LockstepClient:
    """Answers TIMESYNC(tc1=0) on every API link, as the companion does; records telemetry."""

    def __init__(self, n: int) -> None:
        self.socks = []
        for _ in range(n):
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
            s.bind(("127.0.0.1", 0))
            s.setblocking(False)
            self.socks.append(s)
        self.mav = [mavlink.MAVLink(None, srcSystem=190, srcComponent=191) for _ in range(n)]
        self.peer: list[tuple[str, int] | None] = [None] * n
        self.requests: list[list[int]] = [[] for _ in range(n)]
        self.telemetry: list[list[tuple[str, tuple[float, ...]]]] = [[] for _ in range(n)]
        self.datagrams: list[list[list[Any]]] = [[] for _ in range(n)]  # the frames of each one
        self.sent = [0] * n
        self.answer = True

    @property
    def ports(self) -> list[int]:
        return [s.getsockname()[1] for s in self.socks]

    def send(self, i: int, msg: Any) -> None:
        peer = self.peer[i]
        assert peer is not None
        self.socks[i].sendto(msg.pack(self.mav[i]), peer)
        self.mav[i].seq = (self.mav[i].seq + 1) % 256
        self.sent[i] += 1

    def pump(
        self, seconds: float, on_request: Callable[[int, int], None] | None = None, until: int | None = None
    ) -> None:
        """Serve for ``seconds`` of wall time (or until every link saw a request for ``until`` ns)."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until is not None and all(r and r[-1] >= until for r in self.requests):
                return
            ready, _, _ = select.select(self.socks, [], [], 0.05)
            for s in ready:
                i = self.socks.index(s)
                while True:
                    try:
                        data, addr = s.recvfrom(65535)
                    except BlockingIOError:
                        break
                    self.peer[i] = addr
                    frames = self.mav[i].parse_buffer(data) or []
                    self.datagrams[i].append(frames)
                    for m in frames:
                        self._on(i, m, on_request)

    def _on(self, i: int, m: Any, on_request: Callable[[int, int], None] | None) -> None:
        t = m.get_type()
        if t == "TIMESYNC" and m.tc1 == 0:
            self.requests[i].append(m.ts1)
            if on_request is not None:
                on_request(i, m.ts1)
            if self.answer:
                self.send(i, mavlink.MAVLink_timesync_message(time.monotonic_ns(), m.ts1))
        elif t == "HIGHRES_IMU":
            self.telemetry[i].append((t, (m.time_usec, m.xacc, m.yacc, m.zacc, m.xgyro, m.ygyro, m.zgyro)))
        elif t == "LOCAL_POSITION_NED":
            self.telemetry[i].append((t, (m.time_boot_ms, m.x, m.y, m.z, m.vx, m.vy, m.vz)))

    def close(self) -> None:
        for s in self.socks:
            s.close()


def _sitl(client: LockstepClient, *extra: str, timeout_s: float = 0.5) -> SitlProcess:
    """A lockstep SITL whose links free-run after ``timeout_s`` of wall time without a reply."""
    return SitlProcess(
        cobots=len(client.socks),
        speed=1.0,
        lockstep=True,
        api_remote_ports=client.ports,
        gcs_link=False,
        extra_args=["--lockstep-timeout", str(timeout_s), *extra],
    )


def test_time_advances_one_tick_per_reply_then_free_runs_then_locks_again() -> None:
    client = LockstepClient(2)
    sitl = _sitl(client, "--seed", "1", timeout_s=2.0)
    try:
        sitl.start()
        client.pump(120.0, until=400 * TICK_NS)
        for reqs in client.requests:
            distinct = sorted(set(reqs))
            assert distinct[0] == TICK_NS  # the first tick is 4 ms
            assert all(b - a == TICK_NS for a, b in itertools.pairwise(distinct))
            assert distinct[-1] >= 400 * TICK_NS
        # IMU samples: one per tick, never ahead of the tick being confirmed
        imu_t = [v[0] for k, v in client.telemetry[0] if k == "HIGHRES_IMU"]
        assert imu_t == sorted(imu_t)
        assert max(imu_t) * 1000 <= max(client.requests[0])
        # a short silence (below the timeout): time does not move
        client.answer = False
        before = max(client.requests[0])
        client.pump(0.5)
        assert max(client.requests[0]) <= before + TICK_NS  # the tick our last reply released
        before = max(client.requests[0])
        # a long silence: after the timeout (2 s) the SITL free-runs, time goes on without us
        # (at --speed 1; how close to it in wall time is bench/sitl_vehicle.py's business)
        client.pump(5.0)
        assert max(client.requests[0]) > before + 10 * TICK_NS
        # answering again locks it again: requests are again one tick apart
        client.answer = True
        mark = len(client.requests[0])
        client.pump(120.0, until=max(client.requests[0]) + 80 * TICK_NS)
        late = sorted(set(client.requests[0][mark + 5 :]))
        assert len(late) > 50
        assert all(b - a == TICK_NS for a, b in itertools.pairwise(late))
    finally:
        stopped = sitl.stop()
        client.close()
    assert stopped["loop"]["lockstep_timeouts"] >= 2  # both links timed out once
    assert stopped["loop"]["lockstep_waits"] > 400


def _deterministic_run(seed: int) -> list[tuple[str, tuple[float, ...]]]:
    client = LockstepClient(2)
    # A timeout no scheduling stall reaches: one free-run tick would move the commands' vehicle time.
    sitl = _sitl(client, "--seed", str(seed), timeout_s=60.0)
    sent = {"arm": False, "takeoff": False}

    def script(i: int, ts1: int) -> None:
        # commands at fixed vehicle times, sent before the reply that lets time go on
        if i == 0 and ts1 >= 200_000_000 and not sent["arm"]:
            client.send(0, mavlink.MAVLink_command_long_message(1, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0))
            sent["arm"] = True
        if i == 0 and ts1 >= 400_000_000 and not sent["takeoff"]:
            nan = float("nan")
            client.send(0, mavlink.MAVLink_command_long_message(1, 1, 22, 0, 0, 0, 0, nan, nan, nan, nan))
            sent["takeoff"] = True

    try:
        sitl.start()
        client.pump(120.0, on_request=script, until=int(4.0e9))
    finally:
        stopped = sitl.stop()
        client.close()
    assert stopped["loop"]["lockstep_timeouts"] == 0  # every tick waited for its reply
    out = [x for x in client.telemetry[0] if x[1][0] <= (3_900_000 if x[0] == "HIGHRES_IMU" else 3900)]
    # it took off (after PX4's spool-up, COM_SPOOLUP_TIME 1 s from arming, and the thrust ramp)
    assert any(k == "LOCAL_POSITION_NED" and v[3] < -1.0 for k, v in out)
    return out


def test_lockstep_costs_one_round_trip_per_tick() -> None:
    """Each tick's telemetry and its TIMESYNC request leave an API link in one datagram (the request
    last, after everything the client must handle first); the client answers with one."""
    client = LockstepClient(2)
    sitl = _sitl(client, "--seed", "3")
    try:
        sitl.start()
        client.pump(120.0, until=300 * TICK_NS)
    finally:
        sitl.stop()
        client.close()
    for i in range(2):
        dgs = client.datagrams[i]
        first = next(k for k, frames in enumerate(dgs) if any(m.get_type() == "TIMESYNC" for m in frames))
        seen: set[int] = set()
        for frames in dgs[first:]:  # from the first tick on, every datagram is a tick's, or a resend
            requests = [m for m in frames if m.get_type() == "TIMESYNC" and m.tc1 == 0]
            assert len(requests) == 1
            assert frames[-1] is requests[0]
            ts1 = requests[0].ts1
            assert ts1 not in seen or len(frames) == 1  # a repeat is a resend of the request alone
            seen.add(ts1)
        assert len(seen) >= 300


@pytest.mark.slow
def test_lockstep_is_deterministic_for_a_seed() -> None:
    a = _deterministic_run(11)
    b = _deterministic_run(11)
    assert len(a) > 300  # 3.9 s of HIGHRES_IMU (50 Hz) and LOCAL_POSITION_NED (30 Hz)
    assert a == b
    c = _deterministic_run(12)
    assert [x for x in c if x[0] == "HIGHRES_IMU"] != [x for x in a if x[0] == "HIGHRES_IMU"]


def test_speed_runs_for_its_duration_and_reports_counters() -> None:
    """--speed 4 --duration 4: four seconds of vehicle time, the loop's counters in the stop report
    (how fast that is in wall time is bench/sitl_vehicle.py's business, not a test's)."""
    with SitlProcess(cobots=2, speed=4.0, gcs_link=False, extra_args=["--duration", "4"]) as sitl:
        assert [c["sysid"] for c in sitl.ready["cobots"]] == [1, 2]
        assert sitl.ready["cobots"][1]["base"] is True
        assert sitl.proc is not None
        sitl.proc.wait(timeout=30)  # --duration ends it after 4 s of vehicle time
    loop = sitl.stopped["loop"]
    assert loop["sim_s"] == pytest.approx(4.0, abs=0.01)
    assert loop["ticks"] == 1000
    assert loop["realtime_factor"] > 0.0
    assert sitl.stopped["vehicles"][0]["links"]["cobot0-api"]["tx_messages"] > 1000


def test_a_lost_timesync_reply_costs_a_resend_not_the_timeout() -> None:
    """The client drops its replies to one request (as a lossy link would): the SITL asks again
    after ``--lockstep-resend`` and goes on in lockstep, with no timeout (which here is 3 s)."""
    client = LockstepClient(2)
    sitl = SitlProcess(
        cobots=2,
        speed=1.0,
        lockstep=True,
        api_remote_ports=client.ports,
        gcs_link=False,
        extra_args=["--lockstep-timeout", "3.0", "--lockstep-resend", "0.05", "--seed", "1"],
    )
    lost_ns = 300 * TICK_NS
    seen: dict[int, float] = {}  # request ts1 -> wall time it was first seen on link 0

    def drop_once(i: int, ts1: int) -> None:
        if i == 0:
            seen.setdefault(ts1, time.monotonic())
            client.answer = not (ts1 == lost_ns and client.requests[0].count(ts1) == 1)

    try:
        sitl.start()
        client.pump(120.0, on_request=drop_once, until=400 * TICK_NS)
        client.answer = True
    finally:
        stopped = sitl.stop()
        client.close()
    assert client.requests[0].count(lost_ns) >= 2  # asked again
    distinct = sorted(set(client.requests[0]))
    assert distinct[-1] >= 400 * TICK_NS
    assert all(b - a == TICK_NS for a, b in itertools.pairwise(distinct))  # still one tick per reply
    stall_s = seen[lost_ns + TICK_NS] - seen[lost_ns]
    loop = stopped["loop"]
    assert loop["lockstep_timeouts"] == 0  # a resend, not the 3 s timeout
    assert loop["lockstep_resends"] >= 1
    print(f"lost reply: next tick {stall_s * 1000:.0f} ms later, {loop['lockstep_resends']} resends")
