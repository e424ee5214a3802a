"""MAVLink 2 signing basics shared by the SITL, the companion and the GCS.

A key file holds the 32-byte secret as 32 raw bytes or 64 hex digits (whitespace ignored).
Signing timestamps count 10 us units since 2015-01-01 00:00 UTC (MAVLink 2 signing spec, as
pymavlink's ``setup_signing``).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from pathlib import Path

EPOCH_2015_UNIX_S = 1420070400.0
TICKS_PER_S = 100_000  # one timestamp unit is 10 us


def load_key(path: str | Path) -> bytes:
    """The 32-byte key in ``path``; ValueError names the file and the rule it breaks."""
    data = Path(path).read_bytes()
    if len(data) == 32:
        return data
    text = data.decode("ascii", errors="replace").strip()
    try:
        key = bytes.fromhex(text)
    except ValueError:
        raise ValueError(f"{path}: a signing key is 32 raw bytes or 64 hex digits") from None
    if len(key) != 32:
        raise ValueError(f"{path}: a signing key is 32 bytes, got {len(key)}")
    return key


def unix_to_mavlink_ts(unix_s: float) -> int:
    """A Unix time as a MAVLink 2 signing timestamp (10 us units since 2015-01-01)."""
    return int((unix_s - EPOCH_2015_UNIX_S) * TICKS_PER_S)


def write_key_file(path: str | Path, *, force: bool = False) -> bytes:
    """Write a new random 32-byte key to ``path`` as 64 hex digits, mode 0600; returns the key.

    An existing file is kept (FileExistsError) unless ``force``: then the new key replaces it in one
    rename, so a reader sees the old key or the new one, never a partial file.
    """
    p = Path(path)
    key = secrets.token_bytes(32)
    text = (key.hex() + "\n").encode("ascii")
    if not force:
        fd = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "wb") as f:
            f.write(text)
        return key
    tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    return key
