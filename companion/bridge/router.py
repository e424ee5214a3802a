"""mavlink-router-like forwarding between the two Cobots and the GCS, on checked raw frames.

Rules (targets read from the frame by :mod:`companion.bridge.framing`, payloads never decoded here):

* From a Cobot: to the GCS, unless the frame targets the companion itself (then it is only
  handled locally) or is a message the companion answers in the vehicle's place
  (``local_msgids_from_cobots``, by default TIMESYNC: the companion is the vehicle's time-sync
  peer, and a second responder could release a lockstep tick before the motor commands). Those
  are counted per source (``withheld``) and reported to the GCS, which would otherwise count each
  as a lost packet (a gap in the source's sequence). A frame that targets the other Cobot also
  goes to it.
* From the GCS: ``target_system`` 0 (or no target field) goes to both Cobots and is handled
  locally; the companion's own sysid is handled locally only; a Cobot's sysid goes to that Cobot.
  An unknown target is dropped and counted (``no_route``).

What the router sends is queued on the links (``Link.queue``) and leaves with
:meth:`Router.flush_cobots` (the companion's loop calls it as soon as a pass's Cobot input is
handled: the motor commands and the lockstep's answers) and :meth:`Router.flush` (at the end of the
pass: the rest, the GCS link's too), so a pass's frames for one link share one datagram.

Signing is the links' business (:mod:`companion.bridge.links`): a signed link hands the router only
the frames its policy accepted and re-signs what the router sends on it.

Which sysids live behind each Cobot link is learnt from the frames that arrive on it, seeded with
the expected sysid so that commands can go out before the first heartbeat.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from mavlink_dialect.generated import shapeshifter as _d

from .framing import Frame
from .links import Link

MSG_TIMESYNC = _d.MAVLINK_MSG_ID_TIMESYNC


@dataclass(slots=True)
class RouterStats:
    to_gcs: int = 0
    to_cobot: list[int] = field(default_factory=lambda: [0, 0])
    no_route: int = 0
    local_only: int = 0
    # Frames from a Cobot link not sent to the GCS on purpose, per source (sysid, compid): the GCS
    # subtracts them from the sequence gaps it counts as lost (SHAPESHIFTER_CONFIGURATION).
    withheld: dict[tuple[int, int], int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        return {
            "to_gcs": self.to_gcs,
            "to_cobot": list(self.to_cobot),
            "no_route": self.no_route,
            "local_only": self.local_only,
            "withheld": {f"{s}/{c}": n for (s, c), n in sorted(self.withheld.items())},
        }


class Router:
    """Forwarding decisions and the sends they imply; returns whether the companion handles a frame."""

    def __init__(
        self,
        cobots: Sequence[Link],
        gcs: Link,
        own_sysid: int,
        expected_sysids: Sequence[int],
        local_msgids_from_cobots: frozenset[int] = frozenset({MSG_TIMESYNC}),
    ) -> None:
        if len(cobots) != len(expected_sysids):
            raise ValueError("one expected sysid per Cobot link")
        self.cobots = list(cobots)
        self.gcs = gcs
        self.own_sysid = own_sysid
        self.local_msgids = local_msgids_from_cobots
        self.sysid_to_cobot: dict[int, int] = {s: i for i, s in enumerate(expected_sysids)}
        self.stats = RouterStats(to_cobot=[0] * len(self.cobots))

    def send_to_gcs(self, raw: bytes) -> bool:
        ok = self.gcs.queue(raw)
        if ok:
            self.stats.to_gcs += 1
        return ok

    def withheld(self, sysid: int, compid: int) -> int:
        return self.stats.withheld.get((sysid, compid), 0)

    def send_to_cobot(self, index: int, raw: bytes) -> bool:
        ok = self.cobots[index].queue(raw)
        if ok:
            self.stats.to_cobot[index] += 1
        return ok

    def flush_cobots(self) -> None:
        """Send what is queued for the Cobots (a datagram per link)."""
        for link in self.cobots:
            link.flush()

    def flush(self) -> None:
        """Send everything queued: the Cobots' links first, then the GCS's."""
        self.flush_cobots()
        self.gcs.flush()

    def from_cobot(self, index: int, frame: Frame) -> bool:
        """Route a frame that arrived on Cobot link ``index``; True if the companion should handle it."""
        if frame.sysid not in self.sysid_to_cobot and frame.sysid != self.own_sysid:
            self.sysid_to_cobot[frame.sysid] = index
        tsys = frame.target_system
        if tsys == self.own_sysid or frame.msgid in self.local_msgids:
            self.stats.local_only += 1
            key = (frame.sysid, frame.compid)
            self.stats.withheld[key] = self.stats.withheld.get(key, 0) + 1
            return True
        self.send_to_gcs(frame.raw)
        if tsys:
            other = self.sysid_to_cobot.get(tsys)
            if other is not None and other != index:
                self.send_to_cobot(other, frame.raw)
        return True

    def from_gcs(self, frame: Frame) -> bool:
        """Route a frame from the GCS; True if the companion should handle it too."""
        tsys = frame.target_system
        if tsys == 0:
            for i in range(len(self.cobots)):
                self.send_to_cobot(i, frame.raw)
            return True
        if tsys == self.own_sysid:
            self.stats.local_only += 1
            return True
        index = self.sysid_to_cobot.get(tsys)
        if index is None:
            self.stats.no_route += 1
            return False
        self.send_to_cobot(index, frame.raw)
        return False
