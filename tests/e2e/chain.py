"""The processes of an end-to-end test, on free ports: the SITL (``SitlProcess``), companions and
any other program (a GCS, a netem proxy), all started through the one launcher
(``shapeshifter.children.spawn``: their own process group, gone with this process) and stopped
together, newest first, by :meth:`Chain.close` (the ``chain`` fixture of ``conftest.py`` closes
its chain after the test; a module fixture uses ``with Chain(directory) as chain``).

Each program's stderr goes to ``NAME.err`` in the chain's directory (``Chain.log`` reads it back for
an assertion's message). A companion is started before the SITL that sends to it: ``companion``
returns once it has said its sysid (its links are open), so the SITL's first frames find it.
"""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

from shapeshifter.children import Child, spawn
from sitl_models.sitl_process import SitlProcess

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable


def free_ports(n: int) -> list[int]:
    """``n`` distinct UDP ports nobody holds right now (all bound at once, then released)."""
    socks = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        socks.append(s)
    ports = [int(s.getsockname()[1]) for s in socks]
    for s in socks:
        s.close()
    return ports


class Chain:
    def __init__(self, directory: Path) -> None:
        self.dir = directory
        self._files = contextlib.ExitStack()
        self._started: list[SitlProcess | Child] = []  # oldest first

    # ---- starting ----------------------------------------------------------------------------
    def sitl(
        self,
        cobots: int = 2,
        *,
        lockstep: bool = True,
        speed: float = 0.0,
        api_remote_ports: Sequence[int] | None = None,
        gcs_remote_port: int | None = None,
        args: Sequence[str] = (),
    ) -> SitlProcess:
        """A SITL, once it said it is ready (every port bound; ``.ready``). Lockstep at full speed
        by default; ``gcs_remote_port`` turns its GCS links on, sending there."""
        sitl = SitlProcess(
            cobots=cobots,
            speed=speed,
            lockstep=lockstep,
            api_remote_ports=api_remote_ports,
            gcs_remote_port=gcs_remote_port,
            gcs_link=gcs_remote_port is not None,
            extra_args=args,
            ready_timeout_s=120.0,  # bounds a hang: a loaded machine, the numba cache empty
        )
        self._started.append(sitl)
        sitl.start()
        return sitl

    def companion(
        self,
        cobot_ports: Sequence[int],
        gcs_port: int,
        *,
        lockstep: bool = True,
        args: Sequence[str] = (),
        name: str = "companion",
    ) -> Child:
        """``shapeshifter companion`` listening for the two Cobots on ``cobot_ports``, sending to
        the GCS on ``gcs_port``; returns once its links are open."""
        p0, p1 = cobot_ports
        child = self.spawn(
            [PY, "-m", "shapeshifter.cli", "companion", "--cobot0", f"udpin:127.0.0.1:{p0}",
             "--cobot1", f"udpin:127.0.0.1:{p1}", "--gcs", f"udpout:127.0.0.1:{gcs_port}",
             *(("--lockstep",) if lockstep else ()), *args],
            name,
        )  # fmt: skip
        end = time.monotonic() + 120.0  # bounds a hang
        while "shapeshifter companion: sysid" not in self.log(name):
            assert child.running(), self.log(name)
            assert time.monotonic() < end, f"{name} did not start: {self.log(name)}"
            time.sleep(0.05)
        return child

    def spawn(
        self, argv: Sequence[str], name: str, *, stdout: int | IO[Any] | None = None, **kw: Any
    ) -> Child:
        """Any program, its stderr to ``NAME.err`` (stdout to /dev/null unless given)."""
        err = self._files.enter_context(open(self.dir / f"{name}.err", "ab"))  # noqa: SIM115
        out = subprocess.DEVNULL if stdout is None else stdout
        child = spawn(argv, name=name, cwd=ROOT, stdout=out, stderr=err, **kw)
        self._started.append(child)
        return child

    # ---- reading and stopping ----------------------------------------------------------------
    def log(self, name: str) -> str:
        """What ``name`` wrote to stderr so far (a SITL's is kept in memory: ``stderr_lines``)."""
        path = self.dir / f"{name}.err"
        return path.read_text(errors="replace") if path.exists() else ""

    def close(self) -> None:
        """Stop everything started, newest first (each: SIGTERM to its group, SIGKILL after the
        grace period; one stopped before is left as it is); idempotent."""
        while self._started:
            self._started.pop().stop()
        self._files.close()

    def __enter__(self) -> Chain:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
