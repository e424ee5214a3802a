#!/usr/bin/env python3
"""Forwarding throughput of the companion's router, with MAVProxy and mavlink-router as the peers,
in the same run.

    .venv/bin/python bench/forwarding.py [--quick]
    MAVLINK_ROUTERD=/path/to/mavlink-routerd .venv/bin/python bench/forwarding.py

A sender plays a Cobot streaming ATTITUDE (sysid 1) into the forwarder's vehicle port; a receiver
process counts the ATTITUDE frames that come out on the GCS side. For each forwarder
(``shapeshifter companion``; ``mavproxy.py --master udpin --out udpout``, no modules, in a venv of
its own that this bench creates under /tmp if needed) the offered rate climbs a geometric ladder,
then bisects, and the highest rate that every frame of a 2 s trial got through is reported
("with no loss"). ``cpu_us_per_msg``: the companion's CPU time (utime + stime from /proc) per
forwarded message at 10,000 messages a second.

mavlink-router (``$MAVLINK_ROUTERD``, else ``mavlink-routerd`` on PATH; build step in
docs/benchmarks.md) runs with a configuration of only ``[General] TcpServerPort = 0``, a UDP
server endpoint for the vehicle and a client endpoint for the GCS (``mavlink-routerd -c CONF
-d EMPTY_DIR -e GCS VEHICLE``). For ours and mavlink-router: the CPU per message and the loss in
3 s trials at 10,000 and 50,000 messages a second, and ``ratio_cpu_vs_mavlink_router`` (ours /
mavlink-router's CPU per message at 10,000/s); without the binary those keys are null and
``mavlink_router`` says why. Prints one JSON object as its last line.

``--signed``: the peer is the same companion unsigned, measured in the same run, against the
companion with MAVLink 2 signing on every link (the sender signs each frame as a signing Cobot
would; the companion checks it and re-signs it for the GCS); no MAVProxy, no mavlink-router.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import platform
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mavlink_dialect.loader import new_codec  # noqa: E402
from mavlink_dialect.signing import LinkSigning, SigningState  # noqa: E402

PY = ROOT / ".venv" / "bin" / "python"
MAVPROXY_VENV = Path("/tmp/shapeshifter-bench-mavproxy")
TRIAL_S = 2.0
RATES = (10000.0, 50000.0)  # the CPU-per-message and loss trials of ours and mavlink-router


def free_port() -> int:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = int(s.getsockname()[1])
    s.close()
    return port


def attitude_frames() -> list[bytes]:
    mav = new_codec(1, 1)
    return [bytes(mav.attitude_encode(k, 0.1, 0.2, 0.3, 0.01, 0.02, 0.03).pack(mav)) for k in range(256)]


def receiver(port: int, ready: Connection, results: Connection) -> None:
    """Count ATTITUDE (msgid 30) frames from sysid 1 until told to stop; report per trial."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 8 << 20)
    sock.bind(("127.0.0.1", port))
    sock.settimeout(0.05)
    ready.send("ok")
    count = 0
    while True:
        if results.poll():
            cmd = results.recv()
            if cmd == "stop":
                return
            if cmd == "reset":
                count = 0
            elif cmd == "count":
                results.send(count)
        try:
            data = sock.recv(65535)
        except TimeoutError:
            continue
        # One frame per datagram from both forwarders; check the header only.
        i = 0
        while i + 10 <= len(data):
            if data[i] != 0xFD:
                break
            plen = data[i + 1]
            signed = data[i + 2] & 1
            if data[i + 5] == 1 and data[i + 7] == 30 and data[i + 8] == 0 and data[i + 9] == 0:
                count += 1
            i += 12 + plen + (13 if signed else 0)


def send_at(
    sock: socket.socket,
    dest: tuple[str, int],
    frames: list[bytes],
    rate: float,
    seconds: float,
    signing: LinkSigning | None = None,
) -> int:
    """Send ATTITUDE frames at ``rate`` per second for ``seconds`` in 1 ms batches (each signed
    as it goes with ``signing``); returns count."""
    n_total = int(rate * seconds)
    t0 = time.perf_counter()
    sent = 0
    k = 0
    while sent < n_total:
        due = int((time.perf_counter() - t0) * rate) + 1
        due = min(due, n_total)
        while sent < due:
            frame = frames[k] if signing is None else signing.sign(frames[k]) or frames[k]
            try:
                sock.sendto(frame, dest)
            except BlockingIOError:
                time.sleep(0.0002)
                continue
            k = (k + 1) & 0xFF
            sent += 1
        time.sleep(0.0005)
    return sent


class Harness:
    def __init__(self) -> None:
        self.out_port = free_port()
        self.parent, child = mp.Pipe()
        ready_parent, ready_child = mp.Pipe()
        self.proc = mp.Process(target=receiver, args=(self.out_port, ready_child, child), daemon=True)
        self.proc.start()
        ready_parent.recv()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 8 << 20)
        self.sock.bind(("127.0.0.1", 0))
        self.frames = attitude_frames()
        self.signing: LinkSigning | None = None  # set: the sender signs (--signed)

    def trial(self, dest: tuple[str, int], rate: float, seconds: float = TRIAL_S) -> tuple[int, int]:
        self.parent.send("reset")
        time.sleep(0.05)
        sent = send_at(self.sock, dest, self.frames, rate, seconds, self.signing)
        # Count once the output has stopped growing (a forwarder may lag behind under load).
        got, stable_since, end = -1, time.monotonic(), time.monotonic() + 5.0
        while time.monotonic() < end:
            time.sleep(0.1)
            self.parent.send("count")
            now_got = int(self.parent.recv())
            if now_got != got:
                got, stable_since = now_got, time.monotonic()
            elif now_got >= sent or time.monotonic() - stable_since >= 0.4:
                break
        return sent, got

    def close(self) -> None:
        self.parent.send("stop")
        self.proc.join(2)
        self.sock.close()


def max_rate_no_loss(
    trial: Callable[[float], tuple[int, int]], start: float, limit: float
) -> tuple[float, list[dict[str, float]]]:
    """Climb x1.5 until a trial loses a frame, then bisect twice; the best lossless rate."""
    log: list[dict[str, float]] = []
    good, bad = 0.0, None
    rate = start
    while rate <= limit:
        sent, got = trial(rate)
        log.append({"rate": rate, "sent": sent, "received": got})
        if got >= sent:
            good = rate
            rate *= 1.5
        else:
            bad = rate
            break
    if bad is not None and good > 0.0:
        for _ in range(2):
            mid = 0.5 * (good + bad)
            sent, got = trial(mid)
            log.append({"rate": mid, "sent": sent, "received": got})
            if got >= sent:
                good = mid
            else:
                bad = mid
    return good, log


def cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def ensure_mavproxy() -> Path:
    exe = MAVPROXY_VENV / "bin" / "mavproxy.py"
    if not exe.exists():
        subprocess.run([sys.executable, "-m", "venv", str(MAVPROXY_VENV)], check=True)
        subprocess.run([str(MAVPROXY_VENV / "bin" / "pip"), "install", "-q", "MAVProxy==1.8.75"], check=True)
    return exe


def start_companion(in_port: int, out_port: int, *extra: str) -> subprocess.Popen[bytes]:
    other = free_port()
    proc = subprocess.Popen(
        [str(PY), "-m", "shapeshifter.cli", "companion", "--cobot0", f"udpin:127.0.0.1:{in_port}",
         "--cobot1", f"udpin:127.0.0.1:{other}", "--gcs", f"udpout:127.0.0.1:{out_port}", *extra],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
    )  # fmt: skip
    # Trials start once it is up (its start line; a loaded machine takes seconds to import it),
    # its output drained meanwhile so that the pipe never blocks it.
    assert proc.stdout is not None
    out = proc.stdout
    up = threading.Event()

    def drain() -> None:
        for line in out:
            if line.startswith(b"shapeshifter companion: sysid"):
                up.set()
        up.set()  # it exited: the trials will show it

    threading.Thread(target=drain, name="companion-out", daemon=True).start()
    up.wait(60.0)
    return proc


def start_mavproxy(exe: Path, in_port: int, out_port: int, state_dir: Path) -> subprocess.Popen[bytes]:
    state_dir.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen(
        [str(exe), f"--master=udpin:127.0.0.1:{in_port}", f"--out=udpout:127.0.0.1:{out_port}",
         "--daemon", "--non-interactive", "--nowait", "--default-modules=", f"--state-basedir={state_dir}"],
        cwd=state_dir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    time.sleep(4.0)
    return proc


def find_mavlink_routerd() -> tuple[Path | None, str]:
    """The binary, or None and why not."""
    env = os.environ.get("MAVLINK_ROUTERD")
    if env:
        exe = Path(env)
        if exe.is_file() and os.access(exe, os.X_OK):
            return exe, f"$MAVLINK_ROUTERD={exe}"
        return None, f"$MAVLINK_ROUTERD={env} is not an executable file"
    found = shutil.which("mavlink-routerd")
    if found:
        return Path(found), f"PATH: {found}"
    return None, "skipped: no mavlink-routerd ($MAVLINK_ROUTERD or PATH); build step in docs/benchmarks.md"


def start_mavlink_router(exe: Path, in_port: int, out_port: int, state_dir: Path) -> subprocess.Popen[bytes]:
    state_dir.mkdir(parents=True, exist_ok=True)
    conf = state_dir / "main.conf"  # nothing but the General section: no TCP server, no logs
    conf.write_text("[General]\nTcpServerPort = 0\n")
    (state_dir / "conf.d").mkdir(exist_ok=True)  # empty: no system-wide overrides
    proc = subprocess.Popen(
        [str(exe), "-c", str(conf), "-d", str(state_dir / "conf.d"),
         "-e", f"127.0.0.1:{out_port}", f"127.0.0.1:{in_port}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    time.sleep(1.0)
    if proc.poll() is not None:
        raise RuntimeError(f"mavlink-routerd exited with code {proc.returncode} at start")
    return proc


def cpu_and_loss(h: Harness, dest: tuple[str, int], pid: int, rates: tuple[float, ...]) -> dict[str, object]:
    """CPU microseconds per forwarded message and the loss, one 3 s trial per rate."""
    out: dict[str, object] = {}
    for rate in rates:
        c0 = cpu_s(pid)
        sent, got = h.trial(dest, rate, 3.0)
        c1 = cpu_s(pid)
        key = f"{rate / 1000:g}k"
        out[f"cpu_us_per_msg_{key}"] = round((c1 - c0) / max(got, 1) * 1e6, 2)
        out[f"loss_{key}"] = round(1.0 - got / sent, 4) if sent else None
        out[f"sent_received_{key}"] = [sent, got]
    return out


def stop(proc: subprocess.Popen[bytes]) -> None:
    proc.terminate()
    try:
        proc.wait(5)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(5)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="shorter trials (1 s), for a smoke run")
    ap.add_argument("--signed", action="store_true", help="peer: the companion unsigned, vs signed")
    args = ap.parse_args()
    global TRIAL_S
    if args.quick:
        TRIAL_S = 1.0
    if args.signed:
        return signed_main()
    h = Harness()
    result: dict[str, object] = {}
    try:
        in_port = free_port()
        comp = start_companion(in_port, h.out_port)
        dest = ("127.0.0.1", in_port)
        try:
            h.trial(dest, 1000.0, 0.5)  # warm-up: the companion learns the vehicle's address
            ours, ours_log = max_rate_no_loss(lambda r: h.trial(dest, r, TRIAL_S), 4000.0, 200000.0)
            ours_at = cpu_and_loss(h, dest, comp.pid, RATES)
        finally:
            stop(comp)
        cpu_us = float(ours_at["cpu_us_per_msg_10k"])  # type: ignore[arg-type]
        sent_got: list[int] = ours_at["sent_received_10k"]  # type: ignore[assignment]
        sent, got = sent_got
        mr_exe, mr_note = find_mavlink_routerd()
        mr: dict[str, object] = {"mavlink_router": mr_note}
        if mr_exe is not None:
            in_port = free_port()
            mr_dir = Path("/tmp/shapeshifter-bench-mavlink-router")
            mr_proc = start_mavlink_router(mr_exe, in_port, h.out_port, mr_dir)
            dest = ("127.0.0.1", in_port)
            try:
                h.trial(dest, 1000.0, 0.5)
                mr_rate, mr_log = max_rate_no_loss(lambda r: h.trial(dest, r, TRIAL_S), 4000.0, 200000.0)
                mr_at = cpu_and_loss(h, dest, mr_proc.pid, RATES)
            finally:
                stop(mr_proc)
            mr_cpu = float(mr_at["cpu_us_per_msg_10k"])  # type: ignore[arg-type]
            mr.update(
                mavlink_router_msg_s=round(mr_rate),
                mavlink_router_at=mr_at,
                mavlink_router_trials=mr_log,
                ratio_cpu_vs_mavlink_router=round(cpu_us / mr_cpu, 2) if mr_cpu > 0 else None,
            )
        else:
            mr.update(mavlink_router_msg_s=None, mavlink_router_at=None, ratio_cpu_vs_mavlink_router=None)
        exe = ensure_mavproxy()
        in_port = free_port()
        mp_proc = start_mavproxy(exe, in_port, h.out_port, Path("/tmp/shapeshifter-bench-mavproxy-state"))
        dest = ("127.0.0.1", in_port)
        try:
            h.trial(dest, 500.0, 0.5)
            peer, peer_log = max_rate_no_loss(lambda r: h.trial(dest, r, TRIAL_S), 500.0, 50000.0)
            m0 = cpu_s(mp_proc.pid)
            _msent, mgot = h.trial(dest, min(peer, 1000.0) or 500.0, 2.0)
            m1 = cpu_s(mp_proc.pid)
        finally:
            stop(mp_proc)
        result = {
            "ours_msg_s": round(ours),
            "mavproxy_msg_s": round(peer),
            "ratio_vs_mavproxy": round(ours / peer, 2) if peer > 0 else None,
            "cpu_us_per_msg": round(cpu_us, 2),
            "cpu_at_10k_sent_received": [sent, got],
            "ours_at": ours_at,
            **mr,
            "mavproxy_cpu_us_per_msg": round((m1 - m0) / max(mgot, 1) * 1e6, 1),
            "trial_s": TRIAL_S,
            "ours_trials": ours_log,
            "mavproxy_trials": peer_log,
            "machine": f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}",
        }
    finally:
        h.close()
    print(json.dumps(result))
    return 0


def measure_companion(h: Harness, *extra: str) -> tuple[float, float, dict[str, object]]:
    """Lossless rate, CPU us per message at 10,000/s, and the trials, of one companion configuration."""
    in_port = free_port()
    comp = start_companion(in_port, h.out_port, *extra)
    dest = ("127.0.0.1", in_port)
    try:
        h.trial(dest, 1000.0, 0.5)  # warm-up: the companion learns the vehicle's address
        rate, log = max_rate_no_loss(lambda r: h.trial(dest, r, TRIAL_S), 4000.0, 200000.0)
        c0 = cpu_s(comp.pid)
        sent, got = h.trial(dest, 10000.0, 3.0)
        c1 = cpu_s(comp.pid)
    finally:
        stop(comp)
    cpu_us = (c1 - c0) / max(got, 1) * 1e6
    return rate, cpu_us, {"cpu_at_10k_sent_received": [sent, got], "trials": log}


def signed_main() -> int:
    """The companion unsigned (the peer) and with every link signed, in the same run."""
    import tempfile

    h = Harness()
    try:
        plain_rate, plain_cpu, plain = measure_companion(h)
        with tempfile.TemporaryDirectory() as tmp:
            key = Path(tmp) / "bench.key"
            secret = bytes(range(32))
            key.write_text(secret.hex())
            h.signing = LinkSigning(secret, 1, SigningState())
            signed_rate, signed_cpu, signed = measure_companion(h, "--key", str(key))
    finally:
        h.close()
    result = {
        "signed_msg_s": round(signed_rate),
        "unsigned_msg_s": round(plain_rate),
        "ratio_signed_vs_unsigned": round(signed_rate / plain_rate, 2) if plain_rate > 0 else None,
        "signed_cpu_us_per_msg": round(signed_cpu, 2),
        "unsigned_cpu_us_per_msg": round(plain_cpu, 2),
        "signed": signed,
        "unsigned": plain,
        "trial_s": TRIAL_S,
        "machine": f"{platform.machine()} {os.cpu_count()} cpu, load {os.getloadavg()[0]:.2f}",
    }
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
