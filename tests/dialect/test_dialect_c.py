"""C and Python agree on the dialect byte for byte, both directions (shared vectors, real gcc build).

``tests/dialect/c/vectors.c`` is compiled with gcc against
``mavlink_dialect/generated/c/shapeshifter/mavlink.h`` into a temporary directory. For every
vector in ``tests/dialect/vectors/dialect_vectors.json``:

* C packs the values; the frame must equal pymavlink's frame for the same sysid/compid/seq, and
  pymavlink must decode it back to the vector's values;
* pymavlink packs the values; C decodes the frame (CRC and CRC_EXTRA checked) and prints the fields,
  which must equal the vector's values.

gcc missing is a failure in CI (``CI`` or ``SHAPESHIFTER_REQUIRE_GCC`` set, as ``.ci/run`` does) and a
skip with the reason elsewhere.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
from vectors import Vector, f32, field_mismatches, load_vectors, pack_pymavlink

from mavlink_dialect import loader

ROOT = Path(__file__).resolve().parents[2]
C_SOURCE = Path(__file__).resolve().parent / "c" / "vectors.c"
C_INCLUDE = ROOT / "mavlink_dialect" / "generated" / "c"
VECTORS = load_vectors()
IDS = [v.id for v in VECTORS]
BY_ID = {v.id: v for v in VECTORS}


@pytest.fixture(scope="module")
def vectors_exe(tmp_path_factory: pytest.TempPathFactory) -> Path:
    gcc = shutil.which("gcc")
    if gcc is None:
        reason = "gcc not found: the dialect's C vectors need it (apt-get install gcc)"
        if os.environ.get("CI") or os.environ.get("SHAPESHIFTER_REQUIRE_GCC"):
            pytest.fail(reason)
        pytest.skip(reason)
    exe = tmp_path_factory.mktemp("dialect_c") / "vectors"
    cmd = [gcc, "-std=c99", "-pedantic", "-O1", "-Wall", "-Wextra", "-Wconversion", "-Werror",
           "-isystem", str(C_INCLUDE), "-o", str(exe), str(C_SOURCE)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, f"gcc failed:\n{proc.stderr}"
    return exe


def run_c(exe: Path, requests: list[str]) -> tuple[list[str], int]:
    """One request per line in, one answer per line out, and the exit status (= error count)."""
    proc = subprocess.run([str(exe)], input="".join(r + "\n" for r in requests), capture_output=True,
                          text=True, timeout=60, check=False)
    answers = proc.stdout.splitlines()
    assert len(answers) == len(requests), proc.stdout + proc.stderr
    return answers, proc.returncode


def _layout(v: Vector) -> list[tuple[str, str, int]]:
    """(name, C type, array length or 0) in the XML's field order, the order vectors.c expects."""
    cls = v.message_class
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths, strict=True))
    return [(n, t, lengths[n]) for n, t in zip(cls.fieldnames, cls.fieldtypes, strict=True)]


def c_pack_request(v: Vector) -> str:
    tokens = ["pack", str(v.sysid), str(v.compid), str(v.seq), v.message]
    for name, ctype, length in _layout(v):
        value = v.fields[name]
        items = value if length else [value]
        assert len(items) == max(length, 1), f"{v.id}.{name}: expected {max(length, 1)} values"
        for item in items:
            tokens.append(float(item).hex() if ctype in ("float", "double") else str(int(item)))
    return " ".join(tokens)


def parse_c_decoded(v: Vector, answer: str) -> tuple[tuple[int, int, int], dict[str, Any]]:
    """``msg NAME SYSID COMPID SEQ k=v ...`` -> header and typed fields."""
    words = answer.split()
    assert words[:2] == ["msg", v.message], answer
    header = (int(words[2]), int(words[3]), int(words[4]))
    types = {name: (ctype, length) for name, ctype, length in _layout(v)}
    fields: dict[str, Any] = {}
    for word in words[5:]:
        name, text = word.split("=", 1)
        ctype, length = types[name]
        conv = float.fromhex if ctype in ("float", "double") else int
        fields[name] = [conv(x) for x in text.split(",")] if length else conv(text)
    return header, fields


def expected_on_wire(v: Vector) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for name, ctype, _ in _layout(v):
        value = v.fields[name]
        if ctype == "float":
            value = [f32(x) for x in value] if isinstance(value, list) else f32(value)
        out[name] = value
    return out


@pytest.fixture(scope="module")
def c_answers(vectors_exe: Path) -> dict[tuple[str, str], str]:
    """All pack and decode requests in one run of the C program."""
    requests = [c_pack_request(v) for v in VECTORS]
    requests += ["decode " + pack_pymavlink(v).hex() for v in VECTORS]
    answers, rc = run_c(vectors_exe, requests)
    assert rc == 0, "\n".join(a for a in answers if a.startswith("error"))
    n = len(VECTORS)
    out = {("pack", v.id): answers[i] for i, v in enumerate(VECTORS)}
    out.update({("decode", v.id): answers[n + i] for i, v in enumerate(VECTORS)})
    return out


def test_vectors_cover_the_dialect_and_are_exact() -> None:
    messages = {getattr(loader.mavlink, f"MAVLINK_MSG_ID_{v.message}") for v in VECTORS}
    assert set(loader.DIALECT_MESSAGE_IDS) <= messages
    commands = {v.fields["command"] for v in VECTORS if v.message == "COMMAND_LONG"}
    assert set(loader.DIALECT_COMMAND_IDS) <= commands
    assert len(set(IDS)) == len(IDS), "vector ids must be unique"
    for v in VECTORS:
        assert list(v.fields) == list(v.message_class.fieldnames), f"{v.id}: fields in XML order, all of them"
        for name, ctype, _ in _layout(v):
            values = v.fields[name] if isinstance(v.fields[name], list) else [v.fields[name]]
            if ctype == "float":
                for x in values:
                    assert math.isnan(x) or f32(x) == x, f"{v.id}.{name}={x} is not float32-exact"


@pytest.mark.parametrize("vector_id", IDS)
def test_c_packs_the_bytes_pymavlink_packs(c_answers: dict[tuple[str, str], str], vector_id: str) -> None:
    v = BY_ID[vector_id]
    answer = c_answers[("pack", vector_id)]
    assert answer.startswith("frame "), answer
    frame_c = bytes.fromhex(answer.split()[1])
    assert frame_c.hex() == pack_pymavlink(v).hex()
    decoded = loader.new_codec().parse_buffer(frame_c)
    assert decoded is not None
    assert len(decoded) == 1
    msg = decoded[0]
    assert msg.get_type() == v.message
    assert (msg.get_srcSystem(), msg.get_srcComponent(), msg.get_seq()) == (v.sysid, v.compid, v.seq)
    got = {name: getattr(msg, name) for name in v.fields}
    assert field_mismatches(expected_on_wire(v), got) == []


@pytest.mark.parametrize("vector_id", IDS)
def test_c_decodes_the_frames_pymavlink_packs(c_answers: dict[tuple[str, str], str], vector_id: str) -> None:
    v = BY_ID[vector_id]
    header, fields = parse_c_decoded(v, c_answers[("decode", vector_id)])
    assert header == (v.sysid, v.compid, v.seq)
    assert field_mismatches(expected_on_wire(v), fields) == []


def test_both_sides_reject_a_corrupted_frame(vectors_exe: Path) -> None:
    """A flipped bit anywhere after the start byte fails the CRC (or the id) in C and in pymavlink."""
    requests = []
    for v in VECTORS[:4]:
        frame = bytearray(pack_pymavlink(v))
        for i in range(1, len(frame)):
            bad = bytearray(frame)
            bad[i] ^= 0x10
            requests.append("decode " + bad.hex())
            types = [m.get_type() for m in loader.new_codec().parse_buffer(bytes(bad)) or []]
            assert all(t == "BAD_DATA" or t.startswith("UNKNOWN_") for t in types), (v.id, i, types)
    answers, rc = run_c(vectors_exe, requests)
    assert all(a.startswith("error") for a in answers), [a for a in answers if not a.startswith("error")]
    assert rc == min(len(requests), 100)


def test_c_refuses_bad_requests_and_counts_them(vectors_exe: Path) -> None:
    good = c_pack_request(VECTORS[0])
    requests = [
        "pack 1 1 0 NO_SUCH_MESSAGE 1 2 3",
        good.replace(f" {VECTORS[0].message} 123456789012 1 ", f" {VECTORS[0].message} 123456789012 256 ", 1),
        good.rsplit(" ", 1)[0],  # one value short
        good + " 7",  # one value too many
        "decode 0g",
        "decode " + pack_pymavlink(VECTORS[0]).hex() + "00",  # bytes after the frame
        "launch",
        good,
    ]
    assert requests[1] != good
    answers, rc = run_c(vectors_exe, requests)
    assert [a.split()[0] for a in answers] == ["error"] * 7 + ["frame"]
    assert "unknown message" in answers[0]
    assert "out-of-range" in answers[1]
    assert "out-of-range" in answers[2]
    assert "too many values" in answers[3]
    assert rc == 7
