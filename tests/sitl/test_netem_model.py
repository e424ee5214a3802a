"""The fault-injection model alone (``sitl_models.netem.Impairment``): explicit time, no sockets.

Statistical bounds are five standard deviations of the binomial (or of the sample mean / standard
deviation) for the count drawn; the draws are seeded, so each assertion is also reproducible.
"""

from __future__ import annotations

import itertools
import math
import statistics

import pytest

from sitl_models.netem import Direction, Impairment, NetemSettings, NetemSettingsError, Release

UP, DOWN = Direction.UP, Direction.DOWN


def _feed(
    m: Impairment, n: int, period_s: float, direction: Direction = UP, t0: float = 0.0
) -> list[Release]:
    """``n`` datagrams (payload = their number) every ``period_s``; everything due by the end."""
    out: list[Release] = []
    for k in range(n):
        t = t0 + k * period_s
        out += m.due(t)
        m.admit(direction, k.to_bytes(4, "big"), t)
    out += m.due(math.inf)
    return out


def _conserved(m: Impairment) -> None:
    for d, c in m.counters.items():
        assert c.received + c.duplicated == c.forwarded + c.dropped + c.cut + c.overflow + m.waiting(d)


def test_no_impairment_forwards_everything_at_once_in_order() -> None:
    m = Impairment(NetemSettings())
    out = _feed(m, 100, 0.001)
    assert [r.index for r in out] == list(range(100))
    assert all(r.due_s == r.arrived_s and r.delay_s == 0.0 for r in out)
    c = m.counters[UP]
    assert (c.received, c.forwarded, c.dropped, c.delayed) == (100, 100, 0, 0)
    _conserved(m)


def test_drop_rate_is_within_binomial_bounds_and_the_same_for_a_seed() -> None:
    n, p = 20_000, 0.10
    runs: dict[int, list[list[int]]] = {}
    for seed in (1, 1, 2):
        m = Impairment(NetemSettings(drop_pct=100 * p, seed=seed))
        runs.setdefault(seed, []).append([r.index for r in _feed(m, n, 0.001)])
        c = m.counters[UP]
        assert abs(c.dropped - n * p) < 5 * math.sqrt(n * p * (1 - p)), c.dropped
        assert c.forwarded == n - c.dropped
        _conserved(m)
    assert runs[1][0] == runs[1][1]  # the same datagrams lost for a seed
    assert runs[1][0] != runs[2][0]


def test_the_fate_of_a_datagram_depends_on_its_number_not_on_the_other_direction() -> None:
    s = NetemSettings(drop_pct=30, dup_pct=10, seed=5)
    alone = Impairment(s)
    a = _feed(alone, 500, 0.002)
    mixed = Impairment(s)
    out: list[Release] = []
    for k in range(500):  # the same up traffic with down traffic in between
        mixed.admit(DOWN, b"d", k * 0.002 - 0.001)
        mixed.admit(UP, k.to_bytes(4, "big"), k * 0.002)
    out = [r for r in mixed.due(math.inf) if r.direction is UP]
    assert [(r.index, r.copy) for r in out] == [(r.index, r.copy) for r in a]


def test_delay_and_jitter_follow_the_law_and_order_is_kept() -> None:
    n = 2000
    m = Impairment(NetemSettings(delay_ms=50, jitter_ms=20, seed=3))
    sparse = _feed(m, n, 1.0)  # 1 s apart: no datagram waits for an earlier one
    d_ms = [1e3 * r.delay_s for r in sparse]
    assert abs(statistics.fmean(d_ms) - 50.0) < 5 * 20 / math.sqrt(n)
    assert abs(statistics.stdev(d_ms) - 20.0) < 5 * 20 / math.sqrt(2 * n) + 0.5  # + the clip at 0
    assert all(r.due_s == pytest.approx(r.arrived_s + r.delay_s) for r in sparse)
    assert m.counters[UP].delayed == sum(r.delay_s > 0 for r in sparse)
    dense = Impairment(NetemSettings(delay_ms=50, jitter_ms=20, seed=3))
    out = _feed(dense, n, 0.002)  # 2 ms apart: jitter would reorder, the link keeps order
    assert [r.index for r in out] == list(range(n))
    assert all(b.due_s >= a.due_s for a, b in itertools.pairwise(out))
    assert all(r.due_s >= r.arrived_s + r.delay_s - 1e-12 for r in out)


def test_duplicates_and_reorders_are_counted_as_a_receiver_sees_them() -> None:
    m = Impairment(NetemSettings(dup_pct=5, reorder_pct=5, seed=11))
    out = _feed(m, 5000, 0.001)
    c = m.counters[UP]
    seen: set[int] = set()
    dups = inversions = highest = 0
    for r in out:
        if r.index in seen:
            dups += 1
            continue
        seen.add(r.index)
        inversions += r.index < highest
        highest = max(highest, r.index)
    assert seen == set(range(5000))
    assert dups == c.duplicated
    assert inversions == c.reordered
    assert abs(c.duplicated - 250) < 5 * math.sqrt(5000 * 0.05 * 0.95)
    assert abs(c.reordered - 250) < 5 * math.sqrt(5000 * 0.05 * 0.95)
    assert c.forwarded == 5000 + c.duplicated
    _conserved(m)


def test_a_held_datagram_goes_alone_after_the_hold_when_nothing_passes_it() -> None:
    m = Impairment(NetemSettings(reorder_pct=100, reorder_hold_ms=20))
    m.admit(UP, b"a", 0.0)
    assert m.due(0.019) == []
    assert m.next_due_s() == pytest.approx(0.020)
    (r,) = m.due(0.020)
    assert (r.index, r.reordered) == (0, False)
    assert m.counters[UP].reordered == 0


def test_a_cut_loses_one_direction_and_passes_the_other() -> None:
    m = Impairment(NetemSettings(delay_ms=10, cut_at_s=1.0, cut_for_s=0.5, cut_dir="up"), start_s=100.0)
    out = []
    for k in range(300):  # 0.005..2.995 s after the start, 10 ms apart, both directions
        t = 100.005 + 0.01 * k
        out += m.due(t)
        m.admit(UP, bytes([k % 256]), t)
        m.admit(DOWN, bytes([k % 256]), t)
    out += m.due(math.inf)
    up = [r for r in out if r.direction is UP]
    down = [r for r in out if r.direction is DOWN]
    assert len(down) == 300
    assert all(not (101.0 <= r.due_s < 101.5) for r in up)
    # 50 arrive during the cut; the one at 0.995 s is due at 1.005 s: lost too (in flight).
    assert m.counters[UP].cut == 51
    assert len(up) == 300 - 51
    assert m.counters[DOWN].cut == 0
    _conserved(m)


def test_a_cut_on_command_and_its_bounds() -> None:
    m = Impairment(NetemSettings())
    m.cut(5.0, 2.0, "down")
    assert not m.cutting(DOWN, 4.999)
    assert m.cutting(DOWN, 5.0)
    assert m.cutting(DOWN, 6.999)
    assert not m.cutting(DOWN, 7.0)
    assert not m.cutting(UP, 6.0)
    assert m.cuts() == [(5.0, 7.0, "down")]
    with pytest.raises(NetemSettingsError, match="a cut lasts a finite time > 0 s"):
        m.cut(0.0, math.nan)
    with pytest.raises(NetemSettingsError, match="direction must be one of up, down, both"):
        m.cut(0.0, 1.0, "sideways")


def test_a_cut_ended_on_command_in_one_direction_goes_on_in_the_other() -> None:
    m = Impairment(NetemSettings())
    m.cut(1.0, 10.0, "both")
    assert m.restore(2.0, "up") == 1
    assert not m.cutting(UP, 2.0)
    assert m.cutting(UP, 1.5)  # the past stays as it was
    assert m.cutting(DOWN, 2.0)
    assert m.cutting(DOWN, 10.9)
    assert m.restore(3.0) == 1
    assert not m.cutting(DOWN, 3.0)
    assert m.restore(4.0) == 0


def test_impairments_apply_only_to_the_directions_named() -> None:
    m = Impairment(NetemSettings(drop_pct=100, impair_dir="down"))
    m.admit(UP, b"u", 0.0)
    m.admit(DOWN, b"d", 0.0)
    assert [r.direction for r in m.due(0.0)] == [UP]
    assert (m.counters[UP].dropped, m.counters[DOWN].dropped) == (0, 1)


def test_overflow_is_counted() -> None:
    m = Impairment(NetemSettings(delay_ms=1000, max_queued=10))
    for k in range(15):
        m.admit(UP, b"x", 0.001 * k)
    assert m.counters[UP].overflow == 5
    assert len(m.due(math.inf)) == 10
    _conserved(m)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"drop_pct": -1.0}, "drop_pct must be a percentage in \\[0, 100\\], got -1.0"),
        ({"drop_pct": 100.5}, "drop_pct must be a percentage in \\[0, 100\\], got 100.5"),
        ({"dup_pct": math.nan}, "dup_pct must be a percentage in \\[0, 100\\], got nan"),
        ({"reorder_pct": math.inf}, "reorder_pct must be a percentage"),
        ({"delay_ms": -5.0}, "delay_ms must be a finite number of ms >= 0, got -5.0"),
        ({"jitter_ms": math.nan}, "jitter_ms must be a finite number of ms >= 0, got nan"),
        ({"delay_ms": math.inf}, "delay_ms must be a finite number of ms >= 0, got inf"),
        ({"drop_pct": "ten"}, "drop_pct must be a number, got 'ten'"),
        ({"cut_at_s": 1.0}, "cut_at_s needs cut_for_s"),
        ({"cut_at_s": -1.0, "cut_for_s": 1.0}, "cut_at_s must be a finite time >= 0 s"),
        ({"cut_for_s": 0.0}, "cut_for_s must be a finite time > 0 s, got 0.0"),
        ({"cut_for_s": math.nan}, "cut_for_s must be a finite time > 0 s, got nan"),
        ({"cut_dir": "left"}, "direction must be one of up, down, both; got 'left'"),
        ({"seed": 1.5}, "seed must be an integer"),
        ({"max_queued": 0}, "max_queued must be an integer >= 1"),
    ],
)
def test_bad_settings_are_refused_with_the_reason(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(NetemSettingsError, match=message):
        NetemSettings(**kwargs)  # type: ignore[arg-type]
