"""The dialect's ids collide with nothing in pymavlink's all.xml, and its messages round-trip."""

from __future__ import annotations

import re
from pathlib import Path

import pymavlink

from mavlink_dialect import loader

ALL_XML = Path(pymavlink.__file__).parent / "dialects" / "v20" / "all.xml"


def _ids_in(xml_dir: Path) -> tuple[set[int], set[int]]:
    msgs: set[int] = set()
    cmds: set[int] = set()
    for f in xml_dir.glob("*.xml"):
        text = f.read_text(encoding="utf-8", errors="replace")
        msgs |= {int(x) for x in re.findall(r'<message id="(\d+)"', text)}
        for block in re.findall(r'<enum name="MAV_CMD"(.*?)</enum>', text, re.S):
            cmds |= {int(x) for x in re.findall(r'value="(\d+)"', block)}
    return msgs, cmds


def test_all_xml_exists_and_includes_what_we_scan() -> None:
    assert ALL_XML.exists()
    includes = re.findall(r"<include>([^<]+)</include>", ALL_XML.read_text())
    assert "common.xml" in includes
    assert len(includes) > 10


def test_message_and_command_ids_are_free_in_all_xml() -> None:
    msgs, cmds = _ids_in(ALL_XML.parent)
    assert len(msgs) > 200
    assert len(cmds) > 100
    assert not set(loader.DIALECT_MESSAGE_IDS) & msgs
    assert not set(loader.DIALECT_COMMAND_IDS) & cmds


def test_every_field_has_a_description_and_a_unit_where_physical() -> None:
    text = loader.XML_PATH.read_text()
    fields = re.findall(r"<field ([^>]*)>([^<]*)</field>", text)
    assert len(fields) >= 25
    for attrs, desc in fields:
        assert desc.strip(), attrs
        name = re.search(r'name="([^"]+)"', attrs)
        assert name
        unitless = {"target_system", "target_component", "seq", "flags", "pem_state", "contact",
                    "partner_sysid", "docked", "dock_pose", "configuration", "imu_sysid",
                    "base_sysid", "top_sysid", "link_ok", "safety_stop", "cobot_sysid", "frames_withheld",
                    "crr", "crr_sigma", "samples"}
        if name.group(1) not in unitless:
            assert "units=" in attrs or re.search(r"\[(N|J|hJ)", desc), attrs


def test_mavutil_connection_decodes_dialect_messages(tmp_path: Path) -> None:
    mav = loader.new_codec(1, 1)
    raw = mav.shapeshifter_dock_status_encode(10, [1, 0], [1, 1], [90.0, 0.0], 2, 0, 1).pack(mav)
    path = tmp_path / "one.raw"
    path.write_bytes(raw)
    conn = loader.mavlink_connection(str(path), notimestamps=True)
    msg = conn.recv_match(type="SHAPESHIFTER_DOCK_STATUS", blocking=False)
    assert msg is not None
    assert list(msg.pem_state) == [1, 0]
    assert msg.holding_force_n[0] == 90.0
    assert msg.partner_sysid == 2
