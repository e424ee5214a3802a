"""MAVLink 2 message signing on raw frames, one implementation for the SITL, the companion and the GCS.

The signature block (13 bytes after the CRC): ``link_id`` (1), ``timestamp`` (6, little endian, 10 us
units since 2015-01-01 00:00 UTC), ``signature`` = the first 6 bytes of
``sha256(key + frame[:-6])`` (header with incompat flag 0x01, payload, CRC, link id, timestamp).
Setting the flag changes the header, so an unsigned frame's CRC is computed again when it is signed.

Two objects:

* :class:`SigningState`, one per process: our timestamp (never below the wall clock, never below the
  last one we used or accepted) and the last timestamp of every stream ``(link id, sysid, compid)``
  we accepted. It is persisted to a file (atomically, every ``save_period_s`` from a background
  thread and on ``close``) so that after a restart our timestamps start above the old ones (the
  persisted value + ``margin_s``) and frames replayed from before the restart stay rejected.
* :class:`LinkSigning`, one per link: the key, our link id on that link, the policy for unsigned
  frames and the counters of what it signed, accepted and rejected (by reason).

Incoming frames (:meth:`LinkSigning.check`), in this order:

1. unsigned (MAVLink 1, or MAVLink 2 without the flag): accepted if the link accepts unsigned
   traffic (``accept_unsigned``, for MAVSDK which cannot sign) or the message is one PX4 always
   accepts unsigned (RADIO_STATUS, ADSB_VEHICLE, COLLISION: radios and transponders cannot sign);
   else rejected (``unsigned_rejected``);
2. the signature is not the key's: rejected (``bad_signature``), whatever the policy;
3. a known stream and a timestamp not newer than its last: rejected (``replayed``);
4. a new stream more than one minute behind our clock: rejected (``stale``), as pymavlink and the
   MAVLink C library; the stream's timestamp is recorded only after the signature checked out, so
   forged frames cannot block a stream.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, fields
from enum import IntEnum
from pathlib import Path

import fastcrc

from mavlink_dialect.generated import shapeshifter as _d
from mavlink_dialect.signing_key import TICKS_PER_S, unix_to_mavlink_ts

log = logging.getLogger("shapeshifter.signing")

STX_V2 = 0xFD
HEADER_LEN_V2 = 10
SIGNATURE_LEN = 13
INCOMPAT_SIGNED = 0x01
NEW_STREAM_WINDOW_TICKS = 60 * TICKS_PER_S  # a new stream may be this far behind our clock
# Accepted unsigned on every signed link, as PX4 (mavlink_sign_control.cpp: unsigned_messages).
ALWAYS_UNSIGNED = frozenset(
    {_d.MAVLINK_MSG_ID_RADIO_STATUS, _d.MAVLINK_MSG_ID_ADSB_VEHICLE, _d.MAVLINK_MSG_ID_COLLISION}
)
STATE_FORMAT = "shapeshifter-signing-state"
MAX_STREAMS = 1024  # persisted streams beyond this drop the oldest

_CRC_EXTRA: dict[int, int] = {msgid: cls.crc_extra for msgid, cls in _d.mavlink_map.items()}
_crc16 = fastcrc.crc16.mcrf4xx
Stream = tuple[int, int, int]  # (link id, sysid, compid)


class SigningError(ValueError):
    """A signing state file that cannot be used; the message names it and says what to do."""


class Verdict(IntEnum):
    """What :meth:`LinkSigning.check` made of a frame (false: rejected)."""

    REJECTED = 0
    EXEMPT = 1  # unsigned, one of ALWAYS_UNSIGNED: use it, but do not learn its sender as our peer
    UNSIGNED = 2  # unsigned, on a link that accepts unsigned traffic
    SIGNED = 3  # a valid, fresh signature


@dataclass(slots=True)
class SigningStats:
    signed_out: int = 0
    unsignable: int = 0  # outgoing MAVLink 1 (or unknown id) frames: cannot be signed, dropped
    accepted: int = 0  # valid signature
    unsigned_accepted: int = 0
    unsigned_rejected: int = 0
    bad_signature: int = 0  # wrong key or corrupted
    replayed: int = 0  # timestamp not newer than the stream's last
    stale: int = 0  # new stream more than a minute behind our clock

    @property
    def rejected(self) -> int:
        return self.unsigned_rejected + self.bad_signature + self.replayed + self.stale

    def as_dict(self) -> dict[str, int]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def default_state_path(key_path: str | Path, program: str) -> Path:
    """Where a program keeps its signing state by default: beside the key, one file per program
    (``cobots.key`` -> ``cobots.key.companion.state``), so processes sharing a key never share it."""
    p = Path(key_path)
    return p.with_name(f"{p.name}.{program}.state")


class SigningState:
    """Our signing clock and the accepted streams' timestamps, shared by the links of one process.

    ``path`` None keeps everything in memory (nothing survives a restart). With a path, an existing
    file is loaded (a bad one raises :class:`SigningError`) and ``start_autosave`` writes it every
    ``save_period_s`` from a daemon thread (file writes and fsync never stall the caller's loop);
    ``close`` writes it a last time. ``margin_s`` must exceed how far our timestamp can move
    between two saves (it follows the wall clock: one save period, plus a second of slack).
    """

    def __init__(
        self,
        path: str | Path | None = None,
        *,
        unix_clock: Callable[[], float] = time.time,
        save_period_s: float = 1.0,
        margin_s: float = 2.0,
    ) -> None:
        self.path = Path(path) if path is not None else None
        self._clock = unix_clock
        self.save_period_s = save_period_s
        self.margin_ticks = int(margin_s * TICKS_PER_S)
        self.timestamp = unix_to_mavlink_ts(unix_clock())
        self.streams: dict[Stream, int] = {}
        self.restored_timestamp: int | None = None  # what the file held at start
        self.saves = 0
        self.save_errors = 0
        self._saved_ts = -1
        self._saved_streams: dict[Stream, int] = {}
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._write_lock = threading.Lock()
        if self.path is not None and self.path.exists():
            self._load(self.path)

    # -- the clock ---------------------------------------------------------------------------

    def wall_timestamp(self) -> int:
        return unix_to_mavlink_ts(self._clock())

    def next_timestamp(self) -> int:
        """The timestamp of the next frame we sign: above every one used or accepted so far, and at
        least the wall clock (MAVLink 2 signing)."""
        ts = self.timestamp + 1
        wall = unix_to_mavlink_ts(self._clock())
        ts = max(ts, wall)
        self.timestamp = ts
        return ts

    # -- persistence -------------------------------------------------------------------------

    def _load(self, path: Path) -> None:
        hint = f"delete {path} to start afresh (then frames up to a minute old can be replayed once)"
        try:
            doc = json.loads(path.read_text())
            if doc.get("format") != STATE_FORMAT or doc.get("version") != 1:
                raise ValueError(f"not a {STATE_FORMAT} version 1 file")
            ts = int(doc["timestamp"])
            streams = {(int(s[0]), int(s[1]), int(s[2])): int(s[3]) for s in doc["streams"]}
        except (OSError, ValueError, KeyError, TypeError, IndexError) as exc:
            raise SigningError(f"signing state {path}: {exc}; {hint}") from None
        self.restored_timestamp = ts
        self.timestamp = max(self.timestamp, ts + self.margin_ticks)
        self.streams.update(streams)

    def snapshot(self) -> dict[str, object]:
        streams = dict(self.streams)  # one C-level copy: safe against the owner thread's updates
        if len(streams) > MAX_STREAMS:
            keep = sorted(streams.items(), key=lambda kv: kv[1])[-MAX_STREAMS:]
            streams = dict(keep)
        return {
            "format": STATE_FORMAT,
            "version": 1,
            "timestamp": self.timestamp,
            "saved_unix_s": round(self._clock(), 3),
            "streams": [[k[0], k[1], k[2], v] for k, v in sorted(streams.items())],
        }

    def save(self) -> bool:
        """Write the state now (temporary file, fsync, rename: a reader sees the old or the new
        file, never half of one). False if there is no path or the write failed (logged)."""
        if self.path is None:
            return False
        with self._write_lock:
            doc = self.snapshot()
            tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
                with os.fdopen(fd, "w") as f:
                    json.dump(doc, f)
                    f.flush()
                    os.fsync(f.fileno())
                os.replace(tmp, self.path)
            except OSError as exc:
                self.save_errors += 1
                if self.save_errors <= 3:
                    log.error("cannot write signing state %s: %s", self.path, exc)
                with contextlib.suppress(OSError):
                    tmp.unlink()
                return False
            self.saves += 1
            return True

    def check_writable(self) -> None:
        """Write the state once now; SigningError with the reason if that is impossible (at start,
        so a program refuses to run rather than lose its replay protection silently)."""
        if self.path is not None and not self.save():
            raise SigningError(
                f"signing state {self.path}: cannot write it; give --signing-state FILE in a writable place"
            )

    def _dirty(self) -> bool:
        return self.timestamp != self._saved_ts or self.streams != self._saved_streams

    def _autosave(self) -> None:
        while not self._stop.wait(self.save_period_s):
            if self._dirty():
                ts, streams = self.timestamp, dict(self.streams)
                if self.save():
                    self._saved_ts, self._saved_streams = ts, streams

    def start_autosave(self) -> SigningState:
        if self.path is not None and self._thread is None:
            self._thread = threading.Thread(target=self._autosave, name="signing-state", daemon=True)
            self._thread.start()
        return self

    def close(self) -> None:
        """Stop the autosave thread and write the state a last time (idempotent)."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        self.save()


class LinkSigning:
    """Signs the frames going out on one link and checks the frames coming in on it."""

    def __init__(
        self,
        key: bytes,
        link_id: int,
        state: SigningState,
        *,
        accept_unsigned: bool = False,
        name: str = "",
    ) -> None:
        if len(key) != 32:
            raise ValueError(f"a MAVLink 2 signing key is 32 bytes, got {len(key)}")
        if not 0 <= link_id <= 255:
            raise ValueError(f"a MAVLink 2 link id is 0..255, got {link_id}")
        self.key = key
        self._keyed = hashlib.sha256(key)  # copied per frame: the key is hashed once
        self.link_id = link_id
        self.state = state
        self.accept_unsigned = accept_unsigned
        self.name = name
        self.stats = SigningStats()

    def sign(self, raw: bytes | bytearray) -> bytes | None:
        """``raw`` signed with our key, link id and next timestamp (a signature it carries is
        replaced); None for a frame that cannot be signed (counted): MAVLink 1, or an unsigned
        frame of a message id this dialect does not know (its CRC cannot be redone)."""
        if not raw or raw[0] != STX_V2:
            self.stats.unsignable += 1
            return None
        end = HEADER_LEN_V2 + raw[1] + 2
        if raw[2] & INCOMPAT_SIGNED:
            body = bytearray(raw[:end])  # flag already set: the CRC stays
        else:
            extra = _CRC_EXTRA.get(raw[7] | raw[8] << 8 | raw[9] << 16)
            if extra is None:
                self.stats.unsignable += 1
                return None
            body = bytearray(raw[: end - 2])
            body[2] |= INCOMPAT_SIGNED
            body.append(extra)
            crc = _crc16(bytes(body[1:]))
            body[-1] = crc & 0xFF
            body.append(crc >> 8)
        body.append(self.link_id)
        body += self.state.next_timestamp().to_bytes(6, "little")
        h = self._keyed.copy()
        h.update(body)
        body += h.digest()[:6]
        self.stats.signed_out += 1
        return bytes(body)

    def check(self, raw: bytes | bytearray) -> Verdict:
        """Whether a frame that passed its CRC check may be used (see the module's rules)."""
        st = self.stats
        if raw[0] != STX_V2 or not raw[2] & INCOMPAT_SIGNED or len(raw) < HEADER_LEN_V2 + 2 + SIGNATURE_LEN:
            if self.accept_unsigned:
                st.unsigned_accepted += 1
                return Verdict.UNSIGNED
            msgid = raw[7] | raw[8] << 8 | raw[9] << 16 if raw[0] == STX_V2 else raw[5]
            if msgid in ALWAYS_UNSIGNED:
                st.unsigned_accepted += 1
                return Verdict.EXEMPT
            st.unsigned_rejected += 1
            self._log("unsigned", st.unsigned_rejected, raw)
            return Verdict.REJECTED
        h = self._keyed.copy()
        h.update(raw[:-6])
        if h.digest()[:6] != raw[-6:]:
            st.bad_signature += 1
            self._log("bad signature", st.bad_signature, raw)
            return Verdict.REJECTED
        ts = int.from_bytes(raw[-12:-6], "little")
        state = self.state
        stream = (raw[-13], raw[5], raw[6])
        last = state.streams.get(stream)
        if last is None:
            if ts + NEW_STREAM_WINDOW_TICKS < max(state.timestamp, state.wall_timestamp()):
                st.stale += 1
                self._log("stale", st.stale, raw)
                return Verdict.REJECTED
        elif ts <= last:
            st.replayed += 1
            self._log("replayed", st.replayed, raw)
            return Verdict.REJECTED
        state.streams[stream] = ts
        state.timestamp = max(state.timestamp, ts)
        st.accepted += 1
        return Verdict.SIGNED

    def _log(self, what: str, n: int, raw: bytes | bytearray) -> None:
        if n <= 3 or n % 1000 == 0:
            sysid, compid = (raw[5], raw[6]) if raw[0] == STX_V2 else (raw[3], raw[4])
            log.warning("%s: rejected a frame from %d/%d: %s (#%d)", self.name, sysid, compid, what, n)
