#!/usr/bin/env python3
"""One-command set-up and entry points for a fresh machine with only python3.

    python3 dev.py demo    # create .venv, install, run the full simulated Titan mission
    python3 dev.py test    # create .venv, install, run ruff, mypy, the dialect check and pytest
                           # (pytest on 2 workers; `python3 dev.py test -n 0` runs it serially);
                           # a short SITL run fills the numba cache beside ruff and mypy
    python3 dev.py setup   # only create .venv and install
    python3 dev.py run ARGS...   # run `shapeshifter ARGS...` inside .venv

Set-up is idempotent: it reinstalls only when pyproject.toml changed since the last install.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import tempfile
import venv
from pathlib import Path
from typing import IO

ROOT = Path(__file__).resolve().parent
VENV = Path(os.environ.get("SHAPESHIFTER_VENV", ROOT / ".venv"))
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
PY = BIN / "python"
STAMP = VENV / ".shapeshifter-installed"


def _sh(*cmd: str | Path, check: bool = True) -> int:
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], cwd=ROOT, check=check).returncode


def setup() -> None:
    digest = hashlib.sha256((ROOT / "pyproject.toml").read_bytes()).hexdigest()
    if STAMP.exists() and STAMP.read_text() == digest and PY.exists():
        return
    if not PY.exists():
        print(f"creating virtual environment in {VENV}", flush=True)
        venv.EnvBuilder(with_pip=True, clear=False).create(VENV)
    # The venv's own pip (no upgrade: a round trip to the index and a reinstall), and no byte-compiling
    # of every installed module: Python compiles what it imports, once. 82 s instead of 195 s on a
    # warm pip cache (docs/benchmarks.md).
    _sh(PY, "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-compile", "-e", ".[dev]")
    STAMP.write_text(digest)


def _typed_dirs() -> list[str]:
    """The code folders mypy checks strictly (bench/ once it holds scripts)."""
    dirs = ["shapeshifter", "companion", "gcs", "sitl_models", "mavlink_dialect", "bench"]
    return [d for d in dirs if any((ROOT / d).rglob("*.py"))]


def _parallel(extra: list[str]) -> list[str]:
    """pytest-xdist on two workers, one test file each at a time (module fixtures run once), unless
    the caller chose (-n / -p no:xdist). Every test takes free ports, so files run side by side.
    Files go out in collection order (tests/conftest.py: the slow files first), not xdist's
    default of the files with the most tests first."""
    if any(a == "-n" or a.startswith(("-n", "--numprocesses")) or a == "no:xdist" for a in extra):
        return []
    return ["-n", "2", "--dist", "loadfile", "--no-loadscope-reorder"]


def _warm_jit(log: IO[bytes]) -> subprocess.Popen[bytes]:
    """Start filling the SITL's numba cache (``__pycache__`` in this clone): one second of vehicle
    time of a two-Cobot SITL as fast as it runs, sending to the discard port. In a fresh clone
    that compiles every kernel (~35 CPU seconds); it runs beside ruff and mypy, so that the test
    processes (each SITL, the physics tests) load the kernels instead of each compiling them while
    the cache is still empty. With the cache filled it takes a few seconds."""
    cmd = [PY, "-m", "sitl_models.cli", "--cobots", "2", "--speed", "0", "--duration", "1", "--no-gcs-link",
           "--api-bind-ports", "0,0", "--api-remote-ports", "9,9", "--log-level", "ERROR"]  # fmt: skip
    print("+", " ".join(str(c) for c in cmd), "&", flush=True)
    return subprocess.Popen([str(c) for c in cmd], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=log)


def test(extra: list[str]) -> int:
    steps: list[tuple[str, list[str | Path]]] = [
        ("ruff", [BIN / "ruff", "check", "."]),
        ("mypy", [BIN / "mypy", *_typed_dirs()]),
        ("dialect", [PY, "-m", "mavlink_dialect.generate", "--check"]),
        ("pytest", [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider", *_parallel(extra), *extra]),
    ]
    with tempfile.TemporaryFile() as log:
        warm = _warm_jit(log)
        try:
            for name, cmd in steps:
                if name == "pytest" and warm.wait(timeout=900) != 0:
                    log.seek(0)
                    print(log.read().decode(errors="replace")[-3000:], flush=True)
                    print(f"FAILED: numba warm-up (exit {warm.returncode})", flush=True)
                    return 1
                rc = _sh(*cmd, check=False)
                if rc == 5 and name == "pytest":
                    print("pytest collected no tests: that is a failure here", flush=True)
                    return 1
                if rc != 0:
                    print(f"FAILED: {name} (exit {rc})", flush=True)
                    return rc
        finally:
            if warm.poll() is None:
                warm.kill()
                warm.wait()
    return 0


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    what, rest = argv[0], argv[1:]
    setup()
    if what == "setup":
        return 0
    if what == "test":
        return test(rest)
    if what == "demo":
        return _sh(BIN / "shapeshifter", "demo", *rest, check=False)
    if what == "run":
        return _sh(BIN / "shapeshifter", *rest, check=False)
    print(f"unknown command {what!r}\n{__doc__}")
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
