"""The companion installs and starts alone: its entry point loads nothing of the simulator or the GCS.

The companion flies on the Cobots' companion computer with ``pip install .[companion]`` (pymavlink
and numpy). ``companion/ruff.toml`` bans the imports statically (TID251); these tests check what
a real process loads: the entry point imported in a fresh interpreter, running ``--print-config``
(the airframe read from package data), and a fresh virtual environment with only the companion's
packages in it.
"""

from __future__ import annotations

import importlib.metadata
import json
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# Modules the companion must never load (the GCS's, the SITL's, tools', test peers', the umbrella);
# of shapeshifter/ it may use the stdlib-only process plumbing (parent_watch, stop_signals).
FORBIDDEN = ("rerun", "numba", "matplotlib", "mavsdk", "tqdm", "scipy", "sitl_models", "gcs")
FORBIDDEN_MODULES = ("shapeshifter.cli", "shapeshifter.keygen", "shapeshifter.children")

_PROBE = """
import contextlib, io, json, sys
import companion.cli
import companion.mainloop
with contextlib.redirect_stdout(io.StringIO()) as out:
    rc = companion.cli.main(["--print-config"])
json.loads(out.getvalue())
print(json.dumps({"rc": rc, "modules": sorted(sys.modules)}))
"""


def test_companion_entry_point_loads_nothing_of_the_simulator_or_the_gcs() -> None:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120, check=False, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    report = json.loads(proc.stdout.splitlines()[-1])
    assert report["rc"] == 0
    loaded = {name.split(".")[0] for name in report["modules"]}
    assert "companion" in loaded
    assert "mavlink_dialect" in loaded
    assert not loaded & set(FORBIDDEN), sorted(loaded & set(FORBIDDEN))
    assert not set(report["modules"]) & set(FORBIDDEN_MODULES)


def _run(cmd: list[str], timeout_s: float) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False, cwd=ROOT)


@pytest.mark.slow
def test_companion_installs_alone_in_a_fresh_venv(tmp_path: Path) -> None:
    """``pip install --no-deps`` of this repository with pymavlink, fastcrc and numpy only (the
    versions of this environment, so pip takes them from its cache; ``--no-compile``: Python
    compiles what the companion imports, not pip all of pymavlink's dialects), then the console
    script."""
    src = tmp_path / "src"  # a copy, so that the build writes nothing into the work tree
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(
        ".git", ".venv*", "build", "*.egg-info", "__pycache__", ".*_cache", ".hypothesis", "mission_out",
        "tests", "bench", "docs"))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    pins = [f"{name}=={importlib.metadata.version(name)}" for name in ("pymavlink", "fastcrc", "numpy")]
    pip = _run(
        [str(py), "-m", "pip", "install", "--quiet", "--no-deps", "--disable-pip-version-check",
         "--no-compile", str(src), *pins],
        timeout_s=600,
    )
    if pip.returncode != 0 and any(
        s in pip.stderr for s in ("Could not fetch", "NewConnectionError", "No matching distribution")
    ):
        pytest.skip(f"the package index is unreachable: {pip.stderr.strip().splitlines()[-1]}")
    assert pip.returncode == 0, pip.stderr
    installed = _run([str(py), "-m", "pip", "list", "--format=json"], timeout_s=60)
    names = {p["name"].lower() for p in json.loads(installed.stdout)}
    assert names <= {"shapeshifter", "pymavlink", "fastcrc", "numpy", "pip", "setuptools"}, names

    script = env_dir / "bin" / "shapeshifter-companion"
    helped = _run([str(script), "--help"], timeout_s=60)
    assert helped.returncode == 0, helped.stderr
    assert "--cobot0" in helped.stdout
    assert "--world" in helped.stdout
    printed = _run([str(script), "--print-config"], timeout_s=60)
    assert printed.returncode == 0, printed.stderr
    assert json.loads(printed.stdout)["parameters"]["cobot"]["mass_kg"] > 0.0
