"""The staleness check (``python -m mavlink_dialect.generate --check``, run by dev.py test) catches
every way the committed bindings can drift from the XML, on a copy of the dialect folder."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from mavlink_dialect import generate


@pytest.fixture
def dialect_copy(tmp_path: Path) -> tuple[Path, Path]:
    """A copy of mavlink_dialect/'s XML files and generated/ bindings: (xml, generated)."""
    folder = tmp_path / "mavlink_dialect"
    folder.mkdir()
    for xml in generate.XML.parent.glob("*.xml"):
        shutil.copy2(xml, folder / xml.name)
    shutil.copytree(generate.OUT, folder / "generated", ignore=shutil.ignore_patterns("__pycache__"))
    return folder / generate.XML.name, folder / "generated"


def test_untouched_copy_is_up_to_date(dialect_copy: tuple[Path, Path]) -> None:
    xml, out = dialect_copy
    assert generate.stale_files(xml, out) == []
    assert generate.main(["--check", "--xml", str(xml), "--out", str(out)]) == 0


def test_changed_xml_makes_the_bindings_stale_until_regenerated(dialect_copy: tuple[Path, Path]) -> None:
    xml, out = dialect_copy
    text = xml.read_text(encoding="utf-8")
    old = 'display="bitmask">Command flags.</field>'
    changed = text.replace(old, old.replace("Command flags.", "Command flag bits."))
    assert changed != text
    xml.write_text(changed, encoding="utf-8")
    problems = generate.stale_files(xml, out)
    assert any(p.startswith("stale:") and p.endswith("shapeshifter.py") for p in problems), problems
    assert any(p.endswith("mavlink_msg_shapeshifter_motor_command.h") for p in problems), problems
    assert generate.main(["--check", "--xml", str(xml), "--out", str(out)]) == 1
    generate.generate(out, xml)
    assert generate.stale_files(xml, out) == []


def test_a_new_field_is_caught_by_the_command_line_check(dialect_copy: tuple[Path, Path]) -> None:
    xml, out = dialect_copy
    text = xml.read_text(encoding="utf-8")
    anchor = '<field type="uint8_t" name="dock_pose">'
    xml.write_text(text.replace(anchor, '<field type="uint8_t" name="spare">Spare.</field>\n      ' + anchor),
                   encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "mavlink_dialect.generate", "--check", "--xml", str(xml), "--out", str(out)],
        capture_output=True, text=True, timeout=120, check=False,
    )
    assert proc.returncode == 1
    assert "stale" in proc.stderr
    assert "mavlink_msg_shapeshifter_dock_status.h" in proc.stderr


def test_hand_edits_extra_and_missing_files_are_caught(dialect_copy: tuple[Path, Path]) -> None:
    xml, out = dialect_copy
    header = out / "c" / "shapeshifter" / "mavlink_msg_shapeshifter_energy_status.h"
    header.write_text(header.read_text(encoding="utf-8") + "\n// edited by hand\n", encoding="utf-8")
    (out / "c" / "shapeshifter" / "leftover.h").write_text("// no longer generated\n", encoding="utf-8")
    (out / "c" / "shapeshifter" / "version.h").unlink()
    problems = generate.stale_files(xml, out)
    assert f"stale: {header}" in problems
    assert any(p.startswith("only in committed:") and p.endswith("leftover.h") for p in problems)
    assert any(p.startswith("missing") and p.endswith("version.h") for p in problems)
    shutil.rmtree(out)
    assert generate.stale_files(xml, out)[0].startswith("missing:")
