"""Where the recording goes: an ``.rrd`` file, a native viewer, or rerun's web viewer on loopback.

A viewer is a child process started by the one launcher (:func:`shapeshifter.children.spawn`): its
own process group, so that ``ViewerProcess.stop()`` ends it and everything it started (SIGTERM, then
SIGKILL after 3 s), and on Linux SIGKILLed by the kernel when the GCS dies (``PR_SET_PDEATHSIG``;
the viewer cannot watch the launcher's parent pipe, so on other systems it outlives a SIGKILLed
GCS). It is the rerun binary itself (``rerun_cli/rerun`` in rerun's wheel), not the ``rerun``
console script: that is a Python wrapper that runs the binary as its own child, and a death signal
would end only the wrapper. The web viewer is ``rerun --serve-web --bind 127.0.0.1``: its gRPC proxy
buffers the data for viewers that connect late, and its HTTP server serves the web viewer that ships
in rerun's wheel.
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.parse
from dataclasses import dataclass
from pathlib import Path

import rerun as rr
import rerun.blueprint as rrb

from shapeshifter.children import Child, SpawnError, spawn


class ViewerError(RuntimeError):
    """The viewer could not be started; the message says why and what to try."""


def free_tcp_port(host: str = "127.0.0.1") -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def rerun_executable() -> str:
    """The rerun viewer binary: ``$RERUN_CLI_PATH``, else the one in rerun's wheel (``rerun_cli/``),
    else the ``rerun`` command beside this interpreter or on PATH."""
    override = os.environ.get("RERUN_CLI_PATH")
    if override:
        return override
    spec = importlib.util.find_spec("rerun_cli")
    if spec is not None and spec.origin is not None:
        binary = Path(spec.origin).with_name("rerun")
        if binary.is_file() and os.access(binary, os.X_OK):
            return str(binary)
    beside = Path(sys.executable).with_name("rerun")
    if beside.exists():
        return str(beside)
    found = shutil.which("rerun")
    if found is None:
        raise ViewerError("the `rerun` command is not installed (pip install rerun-sdk)")
    return found


def _start(cmd: list[str], stderr: int) -> Child:
    try:
        return spawn(
            cmd,
            name="rerun",
            stdout=subprocess.DEVNULL,
            stderr=stderr,
            death_signal=signal.SIGKILL,  # gone at once with the GCS: nothing of it to save
            parent_pipe=False,  # the binary would not read it
        )
    except SpawnError as exc:
        raise ViewerError(str(exc)) from exc


def _wait_for_port(host: str, port: int, child: Child, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        code = child.exit_code()
        if code is not None:
            raise ViewerError(f"rerun exited with code {code} before listening on {host}:{port}")
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.settimeout(0.2)
            if s.connect_ex((host, port)) == 0:
                return
        time.sleep(0.05)
    raise ViewerError(f"rerun did not listen on {host}:{port} within {timeout_s:.0f} s")


@dataclass
class ViewerProcess:
    """A rerun child process: the gRPC URL to log to and, for the web viewer, the page to open."""

    child: Child
    grpc_url: str
    web_url: str | None = None

    @property
    def proc(self) -> subprocess.Popen[bytes]:
        proc: subprocess.Popen[bytes] = self.child.proc
        return proc

    def running(self) -> bool:
        return self.child.running()

    def stop(self, timeout_s: float = 3.0) -> None:
        """Stop the viewer's whole process group (SIGTERM, SIGKILL after ``timeout_s``); idempotent."""
        self.child.stop(grace_s=timeout_s, kill_wait_s=timeout_s)


def _grpc_url(port: int) -> str:
    return f"rerun+http://127.0.0.1:{port}/proxy"


def serve_web(grpc_port: int = 0, web_port: int = 0, timeout_s: float = 20.0) -> ViewerProcess:
    """Start ``rerun --serve-web`` bound to 127.0.0.1 (0: pick free ports)."""
    grpc_port = grpc_port or free_tcp_port()
    web_port = web_port or free_tcp_port()
    cmd = [
        rerun_executable(),
        "--serve-web",
        "--bind",
        "127.0.0.1",
        "--port",
        str(grpc_port),
        "--web-viewer-port",
        str(web_port),
        "--server-memory-limit",
        "1GiB",
    ]
    child = _start(cmd, subprocess.DEVNULL)
    viewer = ViewerProcess(child, _grpc_url(grpc_port))
    try:
        _wait_for_port("127.0.0.1", grpc_port, child, timeout_s)
        _wait_for_port("127.0.0.1", web_port, child, timeout_s)
    except ViewerError:
        viewer.stop()
        raise
    viewer.web_url = f"http://127.0.0.1:{web_port}/?url={urllib.parse.quote(viewer.grpc_url, safe='')}"
    return viewer


def spawn_native(grpc_port: int = 0, timeout_s: float = 20.0) -> ViewerProcess:
    """Start the native viewer (needs a display) listening on 127.0.0.1."""
    grpc_port = grpc_port or free_tcp_port()
    cmd = [
        rerun_executable(),
        "--port",
        str(grpc_port),
        "--bind",
        "127.0.0.1",
        "--memory-limit",
        "25%",
        "--expect-data-soon",
    ]
    child = _start(cmd, subprocess.DEVNULL)
    viewer = ViewerProcess(child, _grpc_url(grpc_port))
    try:
        _wait_for_port("127.0.0.1", grpc_port, child, timeout_s)
    except ViewerError as exc:
        viewer.stop()
        raise ViewerError(f"{exc}; without a display use --save FILE.rrd or --serve-web") from None
    return viewer


def open_recording(
    application_id: str,
    blueprint: rrb.Blueprint,
    *,
    save: Path | None = None,
    viewer: ViewerProcess | None = None,
    recording_id: str | None = None,
    batcher_config: rr.ChunkBatcherConfig | None = None,
) -> rr.RecordingStream:
    """A recording stream with its sinks: the ``.rrd`` file and/or the viewer (neither: in memory
    only, dropped). The default timelines log_time/log_tick are off: only vehicle and wall time.
    ``batcher_config``: rerun's batcher for ``rr.log`` rows (None: rerun's default; see
    ``batching.py``)."""
    rec = rr.RecordingStream(application_id, recording_id=recording_id, batcher_config=batcher_config)
    rec.set_log_time_enabled(False)
    rec.set_log_tick_enabled(False)
    sinks: list[rr.FileSink | rr.GrpcSink] = []
    if save is not None:
        sinks.append(rr.FileSink(str(save)))
    if viewer is not None:
        sinks.append(rr.GrpcSink(viewer.grpc_url))
    if sinks:
        rec.set_sinks(*sinks, default_blueprint=blueprint)
    else:
        rec.memory_recording()
    return rec
