"""Typed wrapper around ``numba.njit`` for the hot physics step.

The step of the SITL runs at 1 kHz for several bodies; in CPython it costs tens of microseconds,
compiled with numba about one (docs/benchmarks.md). The functions decorated here are plain Python
on scalar floats and float64 arrays, so they also run uncompiled (``SHAPESHIFTER_NO_JIT=1``), which
is how a failing numba build is diagnosed. ``cache=True`` keeps compiled code in ``__pycache__``.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, TypeVar, cast

F = TypeVar("F", bound=Callable[..., Any])

_DISABLED = os.environ.get("SHAPESHIFTER_NO_JIT", "") not in ("", "0")

try:  # pragma: no cover - exercised by the import itself
    import numba as _numba
except ImportError:  # pragma: no cover - numba is a declared dependency
    _numba = None

JIT_ENABLED = _numba is not None and not _DISABLED


def jit(fn: F) -> F:
    """Compile ``fn`` with numba (nopython, cached, no fastmath: results are bit-reproducible)."""
    if not JIT_ENABLED:
        return fn
    return cast(F, _numba.njit(cache=True, fastmath=False, nogil=True)(fn))
