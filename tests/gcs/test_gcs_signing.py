"""MAVLink 2 signing of the GCS link against the real SITL (``shapeshifter sitl --key``): with the
key the GCS hears both Cobots and its commands are accepted; with another key, or none, nothing
gets through in either direction and every rejected frame is counted."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import pytest

from companion.airframe import load_airframe
from gcs.app import GcsOptions, open_gcs
from gcs.link.signing import load_key
from sitl_models.sitl_process import SitlProcess

pytestmark = [pytest.mark.sitl]
KEY = bytes(range(1, 33))
REFUSED = 500  # frames: ~4 s of vehicle time of both Cobots' GCS links (~125 a second), heartbeats at 1 Hz


@pytest.fixture
def sitl(tmp_path: Path) -> Iterator[int]:
    """A signed SITL (2x real time) sending its GCS link to the port it yields."""
    key = tmp_path / "key.hex"
    key.write_text(KEY.hex() + "\n")
    with SitlProcess(cobots=2, speed=2.0, extra_args=["--key", str(key)]) as proc:
        yield proc.gcs_remote_port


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
        assert gcs.wait_for_cobots((1, 2), timeout_s=120)  # the cap bounds a hang only
        res = gcs.command("arm", 1)
        assert res.accepted, res
        assert gcs.decoder.counters.signature_rejected == 0
        assert gcs.decoder.counters.messages > 20


@pytest.mark.parametrize("key", [bytes(32), None], ids=["wrong key", "no key"])
def test_without_the_key_nothing_gets_through(sitl: int, key: bytes | None) -> None:
    with open_gcs(load_airframe(), GcsOptions(connect=f"udpin:127.0.0.1:{sitl}", signing_key=key)) as gcs:
        c = gcs.decoder.counters
        if key is not None:  # we check their signatures: every frame refused, counted
            # Seconds of both Cobots' telemetry (heartbeats among it) refused, on a condition.
            assert gcs.wait_until(lambda _f: c.signature_rejected > REFUSED, math.inf, wall_timeout_s=120)
            assert not gcs.fleet.cobots
            assert c.messages == 0
        else:  # we do not check, so we hear them; but they refuse our unsigned commands
            assert gcs.wait_for_cobots((1, 2), timeout_s=120)
            res = gcs.command("arm", 1)
            assert not res.accepted
            assert res.result_name == "NO_ACK"
