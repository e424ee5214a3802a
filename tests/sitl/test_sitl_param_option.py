"""``shapeshifter sitl --param NAME=VALUE`` sets a vehicle parameter of every Cobot at boot."""

from __future__ import annotations

import socket
import subprocess
import sys
import time

import pytest

from mavlink_dialect.loader import mavlink_connection

pytestmark = [pytest.mark.sitl, pytest.mark.timeout(120)]


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def test_param_option_is_read_back_over_mavlink() -> None:
    port = _free_port()
    gcs = mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, source_component=190)
    proc = subprocess.Popen(
        [
            sys.executable, "-m", "sitl_models.cli", "--cobots", "1", "--no-gcs-link",
            "--api-bind-ports", "0", "--api-remote-ports", str(port),
            "--param", "COM_OF_LOSS_T=4.5", "--param", "MPC_XY_CRUISE=0.7", "--duration", "60",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )  # fmt: skip
    try:
        assert gcs.wait_heartbeat(timeout=60) is not None
        got: dict[str, float] = {}
        deadline = time.monotonic() + 20.0
        while len(got) < 2 and time.monotonic() < deadline:
            for name in ("COM_OF_LOSS_T", "MPC_XY_CRUISE"):
                if name not in got:
                    gcs.mav.param_request_read_send(1, 1, name.encode(), -1)
            msg = gcs.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
            if msg is not None:
                got[msg.param_id] = msg.param_value
        assert got["COM_OF_LOSS_T"] == pytest.approx(4.5)
        assert got["MPC_XY_CRUISE"] == pytest.approx(0.7)
    finally:
        proc.terminate()
        proc.wait(timeout=10)
        gcs.close()


@pytest.mark.parametrize(
    ("arg", "message"),
    [("NO_SUCH_PARAM=1", "unknown parameter"), ("COM_OF_LOSS_T", "expected NAME=VALUE")],
)
def test_bad_param_option_is_refused_with_the_reason(arg: str, message: str) -> None:
    out = subprocess.run(
        [sys.executable, "-m", "sitl_models.cli", "--cobots", "1", "--no-gcs-link", "--api-bind-ports", "0",
         "--api-remote-ports", str(_free_port()), "--param", arg, "--duration", "0.1"],
        check=False,
        capture_output=True,
        text=True,
        timeout=60,
    )  # fmt: skip
    assert out.returncode == 2
    assert message in out.stderr
