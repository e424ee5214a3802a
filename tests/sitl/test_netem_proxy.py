"""The fault-injection proxy over real UDP sockets on free ports (``NetemProxy`` in a thread, and
``shapeshifter netem`` as a process).

Every test waits on conditions (the proxy's counters, what a receiver got), with wall caps that
only bound a hang; delays are judged on the times the proxy stamps on its own clock, never on
how long the test took. Datagrams carry their number (4 bytes, big-endian), so a receiver can
count losses, copies and inversions.
"""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from sitl_models.netem import Address, Direction, Impairment, NetemProxy, NetemSettings

ROOT = Path(__file__).resolve().parents[2]
UP, DOWN = Direction.UP, Direction.DOWN


class Peer:
    """A UDP socket on a free loopback port that remembers what it received, in order."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4 << 20)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.02)
        self.got: list[int] = []
        self.last_from: Address | None = None

    @property
    def address(self) -> Address:
        host, port = self.sock.getsockname()[:2]
        return str(host), int(port)

    def send(self, k: int, to: Address) -> None:
        self.sock.sendto(k.to_bytes(4, "big"), to)

    def pump(self) -> None:
        """Everything that arrives within 20 ms, then everything already there."""
        self.sock.settimeout(0.02)
        while True:
            try:
                data, addr = self.sock.recvfrom(65535)
            except (TimeoutError, BlockingIOError):
                return
            self.got.append(int.from_bytes(data, "big"))
            self.last_from = (str(addr[0]), int(addr[1]))
            self.sock.setblocking(False)

    def close(self) -> None:
        self.sock.close()


def _wait(cond: Callable[[], bool], what: str, pump: tuple[Peer, ...] = (), wall_s: float = 20.0) -> None:
    end = time.monotonic() + wall_s
    while not cond():
        for p in pump:
            p.pump()
        if not pump:
            time.sleep(0.005)
        if time.monotonic() > end:
            raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture
def peers() -> Iterator[tuple[Peer, Peer]]:
    client, target = Peer(), Peer()
    yield client, target
    client.close()
    target.close()


def _send_up(p: NetemProxy, client: Peer, target: Peer, ks: range, burst: int = 50) -> None:
    """Send ``ks`` client -> target in bursts; each burst waits until the proxy has read it."""
    base = p.counters[UP].received
    for start in range(ks.start, ks.stop, burst):
        chunk = range(start, min(start + burst, ks.stop))
        for k in chunk:
            client.send(k, p.address)
        want = base + chunk.stop - ks.start

        def read(want: int = want) -> bool:
            return p.counters[UP].received >= want

        _wait(read, "the proxy to read a burst", (target,))


def _settled(p: NetemProxy, direction: Direction, receiver: Peer) -> Callable[[], bool]:
    """Nothing left waiting in the proxy and the receiver has every datagram forwarded."""

    def done() -> bool:
        c = p.counters[direction]
        left = c.received + c.duplicated - (c.forwarded + c.dropped + c.cut + c.overflow + c.no_client)
        return left == 0 and len(receiver.got) >= c.forwarded - c.send_errors

    return done


def _predicted(settings: NetemSettings, n: int) -> list[int]:
    """The datagram numbers the model lets through, for ``n`` arrivals (no delay, no cut)."""
    m = Impairment(settings)
    for k in range(n):
        m.admit(UP, k.to_bytes(4, "big"), 0.0)
    return [int.from_bytes(r.data, "big") for r in m.due(math.inf)]


@pytest.mark.parametrize("seed", [7, 8])
def test_drop_rate_for_a_seed_is_in_bounds_and_the_same_each_run(peers: tuple[Peer, Peer], seed: int) -> None:
    client, target = peers
    n, pct = 2000, 10.0
    settings = NetemSettings(drop_pct=pct, seed=seed)
    with NetemProxy(target.address, settings) as p:
        _send_up(p, client, target, range(n))
        _wait(_settled(p, UP, target), "every datagram forwarded", (target,))
        c = p.counters[UP]
    assert target.got == _predicted(settings, n)  # exactly the datagrams the seed lets through
    assert c.received == n
    assert c.forwarded == len(target.got) == n - c.dropped
    p_drop = pct / 100
    assert abs(c.dropped - n * p_drop) < 5 * math.sqrt(n * p_drop * (1 - p_drop)), c.dropped
    assert (c.cut, c.overflow, c.send_errors, c.duplicated) == (0, 0, 0, 0)


def test_delay_and_jitter_on_the_proxy_clock_keep_order(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    n = 400
    with NetemProxy(target.address, NetemSettings(delay_ms=30, jitter_ms=10, seed=2), trace_limit=n) as p:
        _send_up(p, client, target, range(n), burst=20)
        _wait(_settled(p, UP, target), "every datagram forwarded", (target,))
        sent = p.deliveries()
        c = p.counters[UP]
    assert target.got == list(range(n))  # jitter does not reorder
    assert [d.index for d in sent] == list(range(n))
    delays_ms = [1e3 * d.release.delay_s for d in sent]
    assert abs(statistics.fmean(delays_ms) - 30.0) < 5 * 10 / math.sqrt(n)
    assert abs(statistics.stdev(delays_ms) - 10.0) < 5 * 10 / math.sqrt(2 * n)
    for d in sent:  # stamped on the proxy's clock: never sent before it is due
        r = d.release
        assert r.due_s >= r.arrived_s + r.delay_s - 1e-9
        assert d.sent_s >= r.due_s
    held_ms = sorted(1e3 * (d.sent_s - d.release.arrived_s) for d in sent)
    assert held_ms[n // 2] >= 30.0 - 5 * 10 / math.sqrt(n)  # the median wait at least the law's
    assert c.delayed == sum(d.release.delay_s > 0 for d in sent)


def test_duplicates_and_reorders_are_seen_by_the_receiver_as_counted(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    n = 1000
    with NetemProxy(target.address, NetemSettings(dup_pct=5, reorder_pct=5, seed=9)) as p:
        _send_up(p, client, target, range(n), burst=25)
        _wait(_settled(p, UP, target), "every datagram forwarded", (target,))
        c = p.counters[UP]
    seen: set[int] = set()
    dups = inversions = highest = 0
    for k in target.got:
        if k in seen:
            dups += 1
            continue
        seen.add(k)
        inversions += k < highest
        highest = max(highest, k)
    assert seen == set(range(n))
    assert dups == c.duplicated > 0
    assert inversions == c.reordered > 0
    assert len(target.got) == c.forwarded == n + c.duplicated


def test_a_cut_in_one_direction_passes_the_other_and_replies_reach_the_client(
    peers: tuple[Peer, Peer],
) -> None:
    client, target = peers
    with NetemProxy(target.address, NetemSettings()) as p:
        _send_up(p, client, target, range(50))
        _wait(lambda: len(target.got) == 50, "50 up", (target,))
        assert target.last_from == p.target_side_address  # the target sees the proxy as its client
        for k in range(50):  # replies go to the client's last address
            target.send(1000 + k, p.target_side_address)
        _wait(lambda: len(client.got) == 50, "50 down", (client,))
        p.cut(60.0, "up")  # far longer than the rest of the test: it is in force throughout
        _send_up(p, client, target, range(50, 100))
        for k in range(50, 100):
            target.send(1000 + k, p.target_side_address)
        _wait(lambda: p.counters[DOWN].received == 100, "the proxy to read 100 down", (client, target))
        _wait(_settled(p, DOWN, client), "down settled", (client, target))
        target.pump()
        up, down = p.counters[UP], p.counters[DOWN]
    assert target.got == list(range(50))  # nothing crossed up during the cut
    assert client.got == [1000 + k for k in range(100)]  # down passed throughout
    assert (up.received, up.forwarded, up.cut) == (100, 50, 50)
    assert (down.received, down.forwarded, down.cut) == (100, 100, 0)


def test_a_cut_ends_on_the_proxy_clock_and_both_directions_pass_again(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    with NetemProxy(target.address, NetemSettings()) as p:
        _send_up(p, client, target, range(10))
        _wait(lambda: len(target.got) == 10, "10 up", (target,))
        p.cut(0.3, "both")
        ends = p.now_s() + 0.3
        target.send(500, p.target_side_address)
        _wait(lambda: p.counters[DOWN].received == 1, "the proxy to read 1 down", (client,))
        _wait(lambda: p.now_s() > ends, "the cut to end on the proxy's clock")
        _send_up(p, client, target, range(10, 20))
        target.send(501, p.target_side_address)
        _wait(lambda: len(target.got) == 20 and len(client.got) == 1, "after the cut", (client, target))
        up, down = p.counters[UP], p.counters[DOWN]
    assert client.got == [501]
    assert target.got == list(range(20))
    assert (up.cut, down.cut, down.forwarded) == (0, 1, 1)


def test_a_cut_ended_on_command_lets_both_directions_pass(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    with NetemProxy(target.address, NetemSettings()) as p:
        p.cut(600.0, "both")
        _send_up(p, client, target, range(5))
        assert p.restore() == 1
        _send_up(p, client, target, range(5, 10))
        target.send(9, p.target_side_address)
        _wait(lambda: len(target.got) == 5 and client.got == [9], "after the restore", (client, target))
        assert p.counters[UP].cut == 5
    assert target.got == list(range(5, 10))


def test_down_before_any_client_is_counted_not_sent(peers: tuple[Peer, Peer]) -> None:
    _, target = peers
    with NetemProxy(target.address, NetemSettings()) as p:
        target.send(1, p.target_side_address)
        _wait(lambda: p.counters[DOWN].no_client == 1, "no_client counted")
        assert p.counters[DOWN].forwarded == 0


# ---- the command line ----------------------------------------------------------------------------
def _netem(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "shapeshifter.cli", "netem", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )


def _listening(proc: subprocess.Popen[str]) -> Address:
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.startswith("netem: listening on "), line + (proc.stderr.read() if proc.stderr else "")
    host, _, port = line.split()[3].rpartition(":")
    return host, int(port)


def _report(proc: subprocess.Popen[str]) -> tuple[dict[str, object], str]:
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    lines = out.strip().splitlines()
    return json.loads(lines[-1]), out


def test_cli_prints_its_counters_as_json_and_they_match_the_receiver(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    n = 600
    tx, ty = target.address
    proc = _netem("--listen", "127.0.0.1:0", "--target", f"{tx}:{ty}", "--drop", "20", "--dup", "3",
                  "--seed", "4", "--delay-ms", "5", "--jitter-ms", "2")  # fmt: skip
    try:
        listen = _listening(proc)
        expected = _predicted(NetemSettings(drop_pct=20, dup_pct=3, seed=4), n)
        for k in range(n):
            client.send(k, listen)
            if k % 50 == 49:  # pace: the burst before this one has arrived
                earlier = sum(e <= k - 50 for e in expected)

                def arrived(earlier: int = earlier) -> bool:
                    return len(target.got) >= earlier

                _wait(arrived, "a burst", (target,))
        _wait(lambda: len(target.got) == len(expected), "all survivors", (target,))
        report, _ = _report(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert target.got == expected  # the seed decides, the process or the thread alike
    up = report["up"]
    assert isinstance(up, dict)
    assert up["received"] == n
    assert up["forwarded"] == len(target.got)
    assert up["duplicated"] == len(target.got) - len(set(target.got))
    assert up["dropped"] == n - len(set(target.got))
    assert (
        report["settings"] == NetemSettings(drop_pct=20, dup_pct=3, seed=4, delay_ms=5, jitter_ms=2).as_dict()
    )


def test_cli_cuts_on_sigusr1_and_at_a_time(peers: tuple[Peer, Peer]) -> None:
    client, target = peers
    tx, ty = target.address
    proc = _netem("--listen", "127.0.0.1:0", "--target", f"{tx}:{ty}", "--cut-at", "600", "--cut-for", "60",
                  "--cut-dir", "up")  # fmt: skip
    try:
        listen = _listening(proc)
        client.send(1, listen)
        _wait(lambda: target.got == [1], "one up", (target,))
        os.kill(proc.pid, signal.SIGUSR1)
        assert proc.stdout is not None
        said = proc.stdout.readline()
        assert said.startswith("netem: cut up from "), said
        client.send(2, listen)
        target.send(7, target.last_from or ("127.0.0.1", 0))
        _wait(lambda: client.got == [7], "the reply down during the up cut", (client,))
        report, _ = _report(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert target.got == [1]
    assert report["up"]["cut"] == 1  # type: ignore[index]
    assert report["down"]["forwarded"] == 1  # type: ignore[index]
    cuts = report["cuts"]
    assert isinstance(cuts, list)
    assert cuts[0] == [600.0, 660.0, "up"]
    assert cuts[1][2] == "up"
    assert cuts[1][1] - cuts[1][0] == pytest.approx(60.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--drop", "150"), "netem: --drop must be a percentage in [0, 100], got 150.0"),
        (("--dup", "-1"), "netem: --dup must be a percentage in [0, 100], got -1.0"),
        (("--delay-ms", "nan"), "netem: --delay-ms must be a finite number of ms >= 0, got nan"),
        (("--jitter-ms", "-3"), "netem: --jitter-ms must be a finite number of ms >= 0, got -3.0"),
        (("--reorder", "inf"), "netem: --reorder must be a percentage in [0, 100], got inf"),
        (("--cut-at", "1"), "netem: --cut-at needs --cut-for"),
        (("--cut-for", "0"), "netem: --cut-for must be a finite time > 0 s"),
        (("--target", "nowhere"), "netem: address 'nowhere': expected HOST:PORT"),
        (("--target", "127.0.0.1:70000"), "port 70000 out of range"),
        (("--duration", "-1"), "netem: --duration must be > 0 s, got -1.0"),
    ],
)
def test_cli_refuses_bad_settings_in_one_line(args: tuple[str, ...], message: str) -> None:
    base = {"--listen": "127.0.0.1:0", "--target": "127.0.0.1:9"}
    extra = dict(zip(args[::2], args[1::2], strict=True))
    argv = [x for kv in {**base, **extra}.items() for x in kv]
    proc = subprocess.run([sys.executable, "-m", "shapeshifter.cli", "netem", *argv], capture_output=True,
                          text=True, timeout=60, cwd=ROOT, check=False)  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr
