"""The installed ``shapeshifter`` console script: subcommands listed, each ``--help`` works.

Runs the real console script (``.venv/bin/shapeshifter``, i.e. the one beside this interpreter) as a
subprocess. The test covers every name in ``companion.cli.SUBCOMMANDS``: a subcommand whose module
imports must give a working ``--help`` with the shared config options; one whose module does not
exist yet must say "not built yet" and exit 2. As modules land, they are covered without edits here.
"""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from companion.cli import SUBCOMMANDS

SCRIPT = Path(sys.executable).with_name("shapeshifter")
EXPECTED = ("sitl", "companion", "gcs", "demo", "energy", "replay", "config")


def shapeshifter(*args: str, timeout_s: float = 60.0) -> subprocess.CompletedProcess[str]:
    assert SCRIPT.exists(), f"{SCRIPT} missing: run python3 dev.py setup"
    return subprocess.run([str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout_s,
                          check=False)


def _built(module_name: str) -> bool:
    try:
        return importlib.util.find_spec(module_name) is not None
    except ModuleNotFoundError:  # a parent package is missing
        return False


def test_help_lists_every_subcommand() -> None:
    proc = shapeshifter("--help")
    assert proc.returncode == 0, proc.stderr
    assert set(EXPECTED) <= set(SUBCOMMANDS)
    for name in SUBCOMMANDS:
        assert f"    {name} " in proc.stdout or f"    {name}\n" in proc.stdout, name


def test_no_subcommand_prints_help_and_fails() -> None:
    proc = shapeshifter()
    assert proc.returncode == 2
    assert "COMMAND" in proc.stdout


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_subcommand_help_works(name: str) -> None:
    module_name = SUBCOMMANDS[name][0]
    proc = shapeshifter(name, "--help")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: shapeshifter {name}")
    if _built(module_name):
        for option in ("--world", "--set", "--print-config"):
            assert option in proc.stdout, f"shapeshifter {name} --help lacks {option}"
    else:
        missing = shapeshifter(name)
        assert missing.returncode == 2
        assert "not built yet" in missing.stderr


def test_config_set_prints_the_override_and_what_derives_from_it() -> None:
    proc = shapeshifter("config", "--set", "cobot.arm_length_m=0.113")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["parameters"]["cobot"]["arm_length_m"] == 0.113
    assert out["derived"]["c_m"] == pytest.approx(0.113 / math.sqrt(2.0))
    earth = json.loads(shapeshifter("config", "--world", "earth", "--set", "cobot.arm_length_m=0.2").stdout)
    assert earth["parameters"]["world"]["name"] == "earth"
    assert earth["derived"]["c_m"] == pytest.approx(0.2 / math.sqrt(2.0))


def test_print_config_works_for_every_built_subcommand() -> None:
    for name, (module_name, _) in SUBCOMMANDS.items():
        if not _built(module_name):
            continue
        proc = shapeshifter(name, "--print-config", "--set", "cobot.mass_kg=0.9")
        assert proc.returncode == 0, (name, proc.stderr)
        assert json.loads(proc.stdout)["parameters"]["cobot"]["mass_kg"] == 0.9, name


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--set", "cobot.arm_lenght_m=0.1"), "unknown parameter"),
        (("--set", "cobot.mass_kg=heavy"), "expected float"),
        (("--set", "cobot.mass_kg"), "KEY=VALUE"),
    ],
)
def test_bad_override_is_one_clear_line_not_a_traceback(args: tuple[str, ...], message: str) -> None:
    proc = shapeshifter("config", *args)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stdout == ""


def test_unknown_world_is_refused_by_argparse() -> None:
    proc = shapeshifter("config", "--world", "mars")
    assert proc.returncode == 2
    assert "invalid choice" in proc.stderr
