"""``shapeshifter sitl`` as a user runs it: help, config printing, refused options, the ready line,
and a signed GCS link checked with pymavlink holding the key."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mavlink_dialect.generated import shapeshifter as mavlink
from sitl_models.sitl_process import ROOT, SitlProcess, free_udp_port

pytestmark = pytest.mark.sitl
SHAPESHIFTER = Path(sys.executable).parent / "shapeshifter"


def _run(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sitl_models.cli", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


def test_help_lists_the_options_through_the_console_script() -> None:
    exe = [str(SHAPESHIFTER)] if SHAPESHIFTER.exists() else [sys.executable, "-m", "shapeshifter.cli"]
    out = subprocess.run(
        [*exe, "sitl", "--help"], capture_output=True, text=True, timeout=60, check=True
    ).stdout
    for opt in ("--cobots", "--world", "--set", "--speed", "--lockstep", "--seed", "--key", "--no-gcs-link"):
        assert opt in out


def test_print_config_and_refusals(tmp_path: Path) -> None:
    cfg = _run("--print-config", "--set", "cobot.mass_kg=0.9")
    assert cfg.returncode == 0
    assert json.loads(cfg.stdout)["parameters"]["cobot"]["mass_kg"] == 0.9
    bad_key = tmp_path / "key"
    bad_key.write_text("too short")
    r = _run("--key", str(bad_key), "--duration", "0.1")
    assert r.returncode == 2
    assert "32 raw bytes" in r.stderr
    assert _run("--set", "cobot.nope=1", "--duration", "0.1").returncode == 2
    assert _run("--cobots", "2", "--api-bind-ports", "0", "--duration", "0.1").returncode == 2
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(("127.0.0.1", 0))
        port = busy.getsockname()[1]
        r = _run("--cobots", "1", "--api-bind-ports", str(port), "--duration", "0.1")
        assert r.returncode == 2
        assert "in use" in r.stderr.lower()


def test_signed_gcs_link_from_the_command_line(tmp_path: Path) -> None:
    key = bytes(range(100, 132))
    key_file = tmp_path / "gcs.key"
    key_file.write_bytes(key)
    gcs_port = free_udp_port()
    listener = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    listener.bind(("127.0.0.1", gcs_port))
    listener.settimeout(5.0)
    try:
        with SitlProcess(
            cobots=2, speed=1.0, gcs_remote_port=gcs_port, extra_args=["--key", str(key_file)]
        ) as sitl:
            assert all(c["signed"] for c in sitl.ready["cobots"])
            mav = mavlink.MAVLink(None, srcSystem=250, srcComponent=190)
            mav.signing.secret_key = key
            mav.signing.sign_outgoing = True
            mav.signing.timestamp = int((time.time() - 1420070400) * 1e5)
            seen: set[int] = set()
            end = time.monotonic() + 5.0
            while time.monotonic() < end and seen != {1, 2}:
                data, _ = listener.recvfrom(65535)
                for m in mav.parse_buffer(data) or []:
                    if m.get_type() == "HEARTBEAT":
                        assert m._signed  # signed, and the signature checked out with the key
                        seen.add(m.get_srcSystem())
            assert seen == {1, 2}
            assert mav.signing.badsig_count == 0
    finally:
        listener.close()
