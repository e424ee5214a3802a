"""What the fault-injection link does to the datagrams it carries: one frozen, validated value.

Directions are named from the proxy's client (whoever sends to its listening port): ``up`` is
client -> target, ``down`` is target -> client (the replies). Percentages are in [0, 100], delays
in milliseconds, cut times in seconds of the proxy's own clock from its start.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from enum import StrEnum
from typing import Any


class Direction(StrEnum):
    UP = "up"  # client -> target
    DOWN = "down"  # target -> client (to the client's last address)


DIRECTIONS: tuple[Direction, Direction] = (Direction.UP, Direction.DOWN)
WHICH = ("up", "down", "both")


class NetemSettingsError(ValueError):
    """A setting the link cannot use; the message names it, its range and the value given."""


def directions_of(which: str) -> frozenset[Direction]:
    """``"up"``, ``"down"`` or ``"both"`` as the set of directions it names."""
    if which == "both":
        return frozenset(DIRECTIONS)
    if which in ("up", "down"):
        return frozenset({Direction(which)})
    raise NetemSettingsError(f"netem: direction must be one of up, down, both; got {which!r}")


def _number(name: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise NetemSettingsError(f"netem: {name} must be a number, got {value!r}")
    return float(value)


def _percent(name: str, value: object) -> None:
    v = _number(name, value)
    if not (math.isfinite(v) and 0.0 <= v <= 100.0):
        raise NetemSettingsError(f"netem: {name} must be a percentage in [0, 100], got {value!r}")


def _non_negative_ms(name: str, value: object) -> None:
    v = _number(name, value)
    if not (math.isfinite(v) and v >= 0.0):
        raise NetemSettingsError(f"netem: {name} must be a finite number of ms >= 0, got {value!r}")


@dataclass(frozen=True, slots=True)
class NetemSettings:
    """The impairment of a link (the same law in each direction ``impair_dir`` names).

    * ``drop_pct``: each datagram is lost with this probability.
    * ``delay_ms``, ``jitter_ms``: each datagram is held a delay drawn from a normal law
      N(delay, jitter) clipped at 0; order is kept (a datagram never leaves before one that arrived
      before it in the same direction), so jitter alone does not reorder.
    * ``dup_pct``: a datagram is sent twice (the copy right after the original) with this probability.
    * ``reorder_pct``: a datagram is held back and sent right after the next one in its direction
      (held at most ``reorder_hold_ms`` past its due time; then it goes alone, not reordered).
    * A cut loses everything in its directions: ``cut_for_s`` seconds from ``cut_at_s`` (proxy
      clock from the start; None: only on command) in ``cut_dir``; on-command cuts use
      ``cut_for_s`` as their default length.
    * ``seed``: the random draws; each direction has its own generator and each datagram takes the
      same four draws whatever happens to it, so for a seed the fate of the k-th datagram of a
      direction depends only on k (and on the cuts' timing).
    * ``max_queued``: datagrams waiting per direction; beyond it they are lost and counted.
    """

    drop_pct: float = 0.0
    delay_ms: float = 0.0
    jitter_ms: float = 0.0
    dup_pct: float = 0.0
    reorder_pct: float = 0.0
    reorder_hold_ms: float = 20.0
    cut_at_s: float | None = None
    cut_for_s: float | None = None
    cut_dir: str = "both"
    impair_dir: str = "both"
    seed: int = 0
    max_queued: int = 10_000

    def __post_init__(self) -> None:
        for name in ("drop_pct", "dup_pct", "reorder_pct"):
            _percent(name, getattr(self, name))
        for name in ("delay_ms", "jitter_ms", "reorder_hold_ms"):
            _non_negative_ms(name, getattr(self, name))
        if self.cut_at_s is not None:
            at = _number("cut_at_s", self.cut_at_s)
            if not (math.isfinite(at) and at >= 0.0):
                raise NetemSettingsError(
                    f"netem: cut_at_s must be a finite time >= 0 s, got {self.cut_at_s!r}"
                )
            if self.cut_for_s is None:
                raise NetemSettingsError("netem: cut_at_s needs cut_for_s (how long the cut lasts)")
        if self.cut_for_s is not None:
            length = _number("cut_for_s", self.cut_for_s)
            if not (math.isfinite(length) and length > 0.0):
                raise NetemSettingsError(
                    f"netem: cut_for_s must be a finite time > 0 s, got {self.cut_for_s!r}"
                )
        directions_of(self.cut_dir)
        directions_of(self.impair_dir)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int):
            raise NetemSettingsError(f"netem: seed must be an integer, got {self.seed!r}")
        if isinstance(self.max_queued, bool) or not isinstance(self.max_queued, int) or self.max_queued < 1:
            raise NetemSettingsError(f"netem: max_queued must be an integer >= 1, got {self.max_queued!r}")

    @property
    def cut_directions(self) -> frozenset[Direction]:
        return directions_of(self.cut_dir)

    @property
    def impaired_directions(self) -> frozenset[Direction]:
        return directions_of(self.impair_dir)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)
