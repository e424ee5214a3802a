"""Start ``shapeshifter sitl`` as a real subprocess on free ports, for tests and tools.

``SitlProcess`` runs ``python -m sitl_models.cli`` through the one launcher
(:func:`shapeshifter.children.spawn`: its own process group, gone within 2 s if this process dies),
reads the ``{"event": "ready", ...}`` line (every bound port), and on ``stop`` stops the group
(SIGTERM, wait, SIGKILL) and returns the ``{"event": "stopped", ...}`` counters. Clients listen on
the *remote* ports (the SITL sends there first, as PX4 SITL sends to 14540+N): pass the ports your
client binds, or let ``free_udp_port`` pick them.
"""

from __future__ import annotations

import fcntl
import json
import os
import socket
import subprocess
import sys
import threading
import time
import venv
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from shapeshifter.children import Child, SpawnError, spawn

ROOT = Path(__file__).resolve().parent.parent
MAVPROXY_VERSION = "1.8.75"


def free_udp_port(host: str = "127.0.0.1") -> int:
    """A UDP port nobody holds right now (bind port 0 and release it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


class SitlError(RuntimeError):
    """The SITL did not start or exited with an error; the message carries its stderr."""


class SitlProcess:
    def __init__(
        self,
        cobots: int = 2,
        speed: float = 1.0,
        lockstep: bool = False,
        api_remote_ports: Sequence[int] | None = None,
        gcs_remote_port: int | None = None,
        gcs_link: bool = True,
        extra_args: Sequence[str] = (),
        log_level: str = "WARNING",
        ready_timeout_s: float = 30.0,
    ) -> None:
        self.cobots = cobots
        self.api_remote_ports = list(api_remote_ports or [free_udp_port() for _ in range(cobots)])
        self.gcs_remote_port = gcs_remote_port if gcs_remote_port is not None else free_udp_port()
        args = [
            sys.executable,
            "-m",
            "sitl_models.cli",
            "--cobots",
            str(cobots),
            "--speed",
            str(speed),
            "--api-bind-ports",
            ",".join("0" * cobots),
            "--api-remote-ports",
            ",".join(str(p) for p in self.api_remote_ports),
            "--gcs-bind-ports",
            ",".join("0" * cobots),
            "--gcs-remote-port",
            str(self.gcs_remote_port),
            "--log-level",
            log_level,
        ]
        if lockstep:
            args.append("--lockstep")
        if not gcs_link:
            args.append("--no-gcs-link")
        self.args = [*args, *extra_args]
        self.ready_timeout_s = ready_timeout_s
        self.child: Child | None = None
        self.proc: subprocess.Popen[str] | None = None
        self.ready: dict[str, Any] = {}
        self.stopped: dict[str, Any] = {}
        self.stderr_lines: list[str] = []
        self._stdout_lines: list[str] = []
        self._pumps: list[threading.Thread] = []

    def _pump_stderr(self) -> None:
        assert self.proc is not None
        assert self.proc.stderr is not None
        for line in self.proc.stderr:
            self.stderr_lines.append(line)

    def _pump_stdout(self) -> None:
        assert self.proc is not None
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self._stdout_lines.append(line)

    def start(self) -> dict[str, Any]:
        env = dict(os.environ, PYTHONUNBUFFERED="1")
        try:
            self.child = spawn(
                self.args,
                name="sitl",
                cwd=ROOT,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                text=True,
                env=env,
            )
        except SpawnError as exc:
            raise SitlError(str(exc)) from exc
        self.proc = self.child.proc
        self._pumps = [
            threading.Thread(target=self._pump_stderr, daemon=True),
            threading.Thread(target=self._pump_stdout, daemon=True),
        ]
        for t in self._pumps:
            t.start()
        deadline = time.monotonic() + self.ready_timeout_s
        while time.monotonic() < deadline:
            for line in list(self._stdout_lines):
                if line.startswith("{") and '"ready"' in line:
                    self.ready = json.loads(line)
                    return self.ready
            if self.proc.poll() is not None:
                break
            time.sleep(0.02)
        self.stop()
        raise SitlError(f"SITL not ready (exit {self.proc.returncode}): {''.join(self.stderr_lines)[-2000:]}")

    def cobot(self, index: int) -> dict[str, Any]:
        return dict(self.ready["cobots"][index])

    def stop(self, timeout_s: float = 10.0) -> dict[str, Any]:
        """SIGTERM the process group, then SIGKILL; returns the final counters if printed."""
        if self.child is None:
            return {}
        self.child.stop(grace_s=timeout_s, kill_wait_s=timeout_s)
        for t in self._pumps:  # the last lines, up to the pipes' end-of-file
            t.join(timeout=2.0)
        for line in self._stdout_lines:
            if line.startswith("{") and '"stopped"' in line:
                self.stopped = json.loads(line)
        return self.stopped

    def __enter__(self) -> SitlProcess:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def mavproxy_executable(timeout_s: float = 600.0) -> Path:
    """``mavproxy.py`` from a venv of its own (MAVProxy pulls in opencv, vtk, wx-less matplotlib).

    The venv lives in ``$SHAPESHIFTER_MAVPROXY_VENV`` or ``<repo>/.venv-mavproxy`` and is created
    (``pip install mavproxy==MAVPROXY_VERSION``, about a minute) on first use, under a file lock so
    that parallel runs share it. Raises ``SitlError`` with pip's output if it cannot be installed.
    """
    where = Path(os.environ.get("SHAPESHIFTER_MAVPROXY_VENV", ROOT / ".venv-mavproxy"))
    exe = where / "bin" / "mavproxy.py"
    where.parent.mkdir(parents=True, exist_ok=True)
    with open(str(where) + ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if exe.exists():
            return exe
        venv.EnvBuilder(with_pip=True, clear=True).create(where)
        pip = [
            str(where / "bin" / "python"),
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-compile",  # Python compiles what MAVProxy imports, not pip all of opencv & co.
            f"mavproxy=={MAVPROXY_VERSION}",
        ]
        try:
            done = subprocess.run(pip, capture_output=True, text=True, timeout=timeout_s, check=False)
        except subprocess.TimeoutExpired as exc:
            raise SitlError(f"pip install mavproxy timed out after {timeout_s:.0f} s") from exc
        if done.returncode != 0 or not exe.exists():
            raise SitlError(f"pip install mavproxy failed ({done.returncode}): {done.stderr[-1500:]}")
    return exe
