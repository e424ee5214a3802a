"""MAVLink 2 signing of the GCS link against the real SITL (``shapeshifter sitl --key``): with the
key the GCS hears both Cobots and its commands are accepted; with another key, or none, nothing
gets through in either direction and every rejected frame is counted."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.link.signing import load_key

pytestmark = [pytest.mark.sitl]
ROOT = Path(__file__).resolve().parents[2]
KEY = bytes(range(1, 33))


def _ports(n: int) -> list[int]:
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    out = [int(s.getsockname()[1]) for s in socks]
    for s in socks:
        s.close()
    return out


@pytest.fixture
def sitl(tmp_path: Path) -> Iterator[int]:
    """A signed SITL sending its GCS link to the port it yields."""
    key = tmp_path / "key.hex"
    key.write_text(KEY.hex() + "\n")
    gcs_port, *p = _ports(7)
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "sitl_models.cli",
            "--cobots",
            "2",
            "--speed",
            "2",
            "--duration",
            "300",
            "--key",
            str(key),
            "--gcs-remote-port",
            str(gcs_port),
            "--api-bind-ports",
            f"{p[0]},{p[1]}",
            "--gcs-bind-ports",
            f"{p[2]},{p[3]}",
            "--api-remote-ports",
            f"{p[4]},{p[5]}",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        cwd=ROOT,
    )
    try:
        assert proc.stdout is not None
        assert '"ready"' in proc.stdout.readline()
        yield gcs_port
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=30)


def test_key_file_formats(tmp_path: Path) -> None:
    (tmp_path / "raw").write_bytes(KEY)
    (tmp_path / "hex").write_text(f"  {KEY.hex()}\n")
    (tmp_path / "short").write_text("abcd")
    assert load_key(tmp_path / "raw") == KEY
    assert load_key(tmp_path / "hex") == KEY
    with pytest.raises(ValueError, match="32 bytes, got 2"):
        load_key(tmp_path / "short")


def test_signed_link_works_with_the_key(sitl: int) -> None:
    with open_gcs(load_airframe(), GcsOptions(connect=f"udpin:127.0.0.1:{sitl}", signing_key=KEY)) as gcs:
        assert gcs.wait_for_cobots((1, 2), timeout_s=15)
        res = gcs.command("arm", 1)
        assert res.accepted, res
        assert gcs.decoder.counters.signature_rejected == 0
        assert gcs.decoder.counters.messages > 20


@pytest.mark.parametrize("key", [bytes(32), None], ids=["wrong key", "no key"])
def test_without_the_key_nothing_gets_through(sitl: int, key: bytes | None) -> None:
    with open_gcs(load_airframe(), GcsOptions(connect=f"udpin:127.0.0.1:{sitl}", signing_key=key)) as gcs:
        heard = gcs.wait_for_cobots((1, 2), timeout_s=3)
        c = gcs.decoder.counters
        if key is not None:  # we check their signatures: every frame refused, counted
            assert not heard
            assert c.signature_rejected > 10
            assert c.messages == 0
        else:  # we do not check, so we hear them; but they refuse our unsigned commands
            assert heard
            res = gcs.command("arm", 1)
            assert not res.accepted
            assert res.result_name == "NO_ACK"
