"""Typed wrapper around ``numba.njit`` for the hot physics step.

The step of the SITL runs at 1 kHz for several bodies; in CPython it costs tens of microseconds,
compiled with numba about one (docs/benchmarks.md). The functions decorated here are plain Python
on scalar floats and float64 arrays, so they also run uncompiled (``SHAPESHIFTER_NO_JIT=1``), which
is how a failing numba build is diagnosed. ``cache=True`` keeps compiled code in ``__pycache__``.

numba's cache is keyed on the source file of each function only, so a kernel that inlines a
function from another file would keep stale code after that file changes. ``guard_cache`` hashes
every source the compiled step uses and empties their numba cache files when the hash changes.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])

_DISABLED = os.environ.get("SHAPESHIFTER_NO_JIT", "") not in ("", "0")

try:  # pragma: no cover - exercised by the import itself
    import numba as _numba
except ImportError:  # pragma: no cover - numba is a declared dependency
    _numba = None

JIT_ENABLED = _numba is not None and not _DISABLED

_PHYSICS = Path(__file__).resolve().parent
_SOURCES = (*sorted(_PHYSICS.glob("*.py")), _PHYSICS.parent / "terrain.py")
_CACHES = (_PHYSICS / "__pycache__", _PHYSICS.parent / "__pycache__")


def guard_cache(sources: Sequence[Path], caches: Sequence[Path]) -> None:
    """Drop the numba cache files of ``sources`` in ``caches`` when any of them changed (module doc).

    The hash of every source is kept in ``caches[0]/shapeshifter-jit.stamp``; another compiled
    package (``vehicle.fc``) guards its own sources with its own cache folder."""
    digest = hashlib.sha256()
    for src in sources:
        with contextlib.suppress(OSError):
            digest.update(src.name.encode() + src.read_bytes())
    stamp_text = digest.hexdigest()
    stamp = caches[0] / "shapeshifter-jit.stamp"
    try:
        if stamp.read_text() == stamp_text:
            return
    except OSError:
        pass
    names = {src.stem for src in sources}
    for cache in caches:
        if not cache.is_dir():
            continue
        for f in cache.iterdir():
            if f.suffix in (".nbi", ".nbc") and f.name.split(".", 1)[0] in names:
                with contextlib.suppress(OSError):  # another process may have removed it
                    f.unlink()
    with contextlib.suppress(OSError):
        caches[0].mkdir(exist_ok=True)
        tmp = stamp.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(stamp_text)
        tmp.replace(stamp)


if JIT_ENABLED:
    guard_cache(_SOURCES, _CACHES)


def jit(fn: F) -> F:
    """Compile ``fn`` with numba (nopython, cached, no fastmath: results are bit-reproducible)."""
    if not JIT_ENABLED:
        return fn
    return cast(F, _numba.njit(cache=True, fastmath=False, nogil=True)(fn))
