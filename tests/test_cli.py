"""The installed ``shapeshifter`` console script: subcommands listed, each ``--help`` works.

Runs the real console script (``.venv/bin/shapeshifter``, i.e. the one beside this interpreter) as a
subprocess. The test covers every name in ``shapeshifter.cli.SUBCOMMANDS``: a subcommand whose module
imports must give a working ``--help`` with the shared config options; one whose module does not
exist yet must say "not built yet" and exit 2. As modules land, they are covered without edits here.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from shapeshifter.cli import SUBCOMMANDS, build_parser

SCRIPT = Path(sys.executable).with_name("shapeshifter")
EXPECTED = ("sitl", "companion", "gcs", "demo", "energy", "replay", "config", "netem")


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


def _leaves(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> list[tuple[tuple[str, ...], Any]]:
    """Every runnable (sub)command below ``parser``: (path of names, its parser)."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        return [(path, parser)]
    out = []
    for action in subs:
        for name, child in action.choices.items():
            out += _leaves(child, (*path, name))
    return out


def _leaves_of(name: str) -> list[tuple[tuple[str, ...], Any]]:
    top = next(a for a in build_parser([name])._actions if isinstance(a, argparse._SubParsersAction))
    return _leaves(top.choices[name], (name,))


@pytest.mark.parametrize("name", list(SUBCOMMANDS))
def test_subcommand_help_works(name: str) -> None:
    """--help of the subcommand and of each of its own subcommands (e.g. energy optimum) exits 0;
    every runnable leaf carries the shared config options; an absent module says so."""
    module_name = SUBCOMMANDS[name][0]
    proc = shapeshifter(name, "--help")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"usage: shapeshifter {name}")
    if not _built(module_name):
        missing = shapeshifter(name)
        assert missing.returncode == 2
        assert "not built yet" in missing.stderr
        return
    assert "BROKEN" not in proc.stdout, proc.stdout
    for path, leaf in _leaves_of(name):
        if len(path) > 1:
            sub = shapeshifter(*path, "--help")
            assert sub.returncode == 0, (path, sub.stderr)
        options = {s for action in leaf._actions for s in action.option_strings}
        for option in ("--world", "--set", "--print-config"):
            assert option in options, f"shapeshifter {' '.join(path)} lacks {option}"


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
    """--print-config prints the effective configuration (leaves with required arguments such as
    ``replay TLOG`` or ``energy optimum --mode`` are left out: argparse wants those first)."""
    checked = 0
    for name, (module_name, _) in SUBCOMMANDS.items():
        if not _built(module_name):
            continue
        for path, leaf in _leaves_of(name):
            if any(a.required for a in leaf._actions):
                continue
            proc = shapeshifter(*path, "--print-config", "--set", "cobot.mass_kg=0.9")
            assert proc.returncode == 0, (path, proc.stderr)
            assert json.loads(proc.stdout)["parameters"]["cobot"]["mass_kg"] == 0.9, path
            checked += 1
    assert checked >= 1  # config itself, at least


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


def test_a_broken_module_is_reported_without_taking_the_others_down(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A module that exists but fails to import (here: a missing dependency) is BROKEN, exit 1."""
    from shapeshifter import cli

    (tmp_path / "ss_broken_subcommand.py").write_text("import ss_no_such_dependency\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(cli.SUBCOMMANDS, "broken", ("ss_broken_subcommand", "cannot import"))
    monkeypatch.setitem(cli.SUBCOMMANDS, "absent", ("ss_absent_subcommand", "not written yet"))
    assert cli.main(["config", "--set", "cobot.mass_kg=0.9"]) == 0
    assert json.loads(capsys.readouterr().out)["parameters"]["cobot"]["mass_kg"] == 0.9
    assert cli.main(["broken"]) == 1
    err = capsys.readouterr().err
    assert "is broken" in err
    assert "ss_no_such_dependency" in err
    assert cli.main(["absent"]) == 2
    assert "not built yet" in capsys.readouterr().err
    with pytest.raises(SystemExit) as help_exit:
        cli.main(["--help"])
    assert help_exit.value.code == 0
    assert "broken" in capsys.readouterr().out  # still listed; the import is tried only when used
    with pytest.raises(SystemExit) as sub_help:
        cli.main(["broken", "--help"])
    assert sub_help.value.code == 0
    assert "BROKEN" in capsys.readouterr().out
