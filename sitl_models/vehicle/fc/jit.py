"""``jit`` for the flight core, with its own cache guard (``physics.jit`` explains both).

The compiled functions of ``vehicle.fc`` (and the compiled telemetry, ``vehicle/mavlink/jit_*.py``)
call each other across files and read the physics' column layout, so a change to any of those
sources empties their numba caches (``physics.jit.guard_cache``). ``SHAPESHIFTER_NO_JIT=1``
runs them as plain Python, as for the physics.
"""

from __future__ import annotations

from pathlib import Path

from sitl_models.physics.jit import JIT_ENABLED, guard_cache, jit

__all__ = ["JIT_ENABLED", "jit"]

_FC = Path(__file__).resolve().parent

if JIT_ENABLED:
    _MAV = _FC.parent / "mavlink"  # its compiled telemetry (jit_telemetry.py) reads fc.layout
    guard_cache(
        (
            *sorted(_FC.glob("*.py")),
            *sorted(_MAV.glob("jit_*.py")),
            _FC.parent.parent / "physics" / "layout.py",
        ),
        (_FC / "__pycache__", _MAV / "__pycache__"),
    )
