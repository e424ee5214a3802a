"""MAVLink 2 signing on raw frames (mavlink_dialect.signing) and key files (``shapeshifter keygen``):
pymavlink accepts our signatures and we accept its; unsigned, wrong-key, replayed and stale frames
are rejected and counted by reason; the state survives a restart (our timestamps start above the
persisted ones, the streams' last timestamps come back) and is written atomically, mode 0600."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from mavlink_dialect.loader import new_codec
from mavlink_dialect.signing import (
    NEW_STREAM_WINDOW_TICKS,
    LinkSigning,
    SigningError,
    SigningState,
    Verdict,
    default_state_path,
)
from mavlink_dialect.signing_key import TICKS_PER_S, load_key, unix_to_mavlink_ts, write_key_file

ROOT = Path(__file__).resolve().parents[2]
KEY = bytes(range(32))
VEH = new_codec(1, 1)


def _hb() -> bytes:
    return bytes(VEH.heartbeat_encode(2, 12, 0, 0, 4).pack(VEH))


def _cmd() -> bytes:
    return bytes(VEH.command_long_encode(2, 1, 400, 0, 1, 0, 0, 0, 0, 0, 0).pack(VEH))


def _pair(key: bytes = KEY) -> tuple[LinkSigning, LinkSigning]:
    return LinkSigning(key, 3, SigningState(), name="tx"), LinkSigning(key, 0, SigningState(), name="rx")


def test_pymavlink_accepts_ours_and_we_accept_pymavlinks() -> None:
    tx, rx = _pair()
    signed = tx.sign(_cmd())
    assert signed is not None
    assert signed[2] & 1
    assert len(signed) == len(_cmd()) + 13
    mav = new_codec(255, 190)
    mav.signing.secret_key = KEY
    mav.signing.timestamp = unix_to_mavlink_ts(time.time())
    msg = mav.decode(bytearray(signed))
    assert msg.get_type() == "COMMAND_LONG"
    assert msg.get_signed()
    assert msg.command == 400
    assert mav.signing.goodsig_count == 1
    peer = new_codec(2, 1)
    peer.signing.secret_key = KEY
    peer.signing.sign_outgoing = True
    peer.signing.link_id = 7
    peer.signing.timestamp = unix_to_mavlink_ts(time.time())
    theirs = bytes(peer.attitude_encode(1, 0, 0, 0, 0, 0, 0).pack(peer))
    assert rx.check(theirs) is Verdict.SIGNED
    assert rx.state.streams[(7, 2, 1)] == int.from_bytes(theirs[-12:-6], "little")
    # A signed frame re-signed (as the companion forwards one) keeps its CRC and checks out.
    again = tx.sign(theirs)
    assert again is not None
    assert again[:-13] == theirs[:-13]
    assert again[-13] == 3
    assert rx.check(again) is Verdict.SIGNED


def test_rejections_are_counted_by_reason() -> None:
    tx, rx = _pair()
    good = tx.sign(_cmd())
    forged = LinkSigning(os.urandom(32), 3, SigningState()).sign(_cmd())
    old = LinkSigning(KEY, 4, SigningState(unix_clock=lambda: time.time() - 3600)).sign(_cmd())
    assert good is not None
    assert forged is not None
    assert old is not None
    corrupted = bytearray(good)
    corrupted[-1] ^= 1
    verdicts = [rx.check(f) for f in (_cmd(), forged, bytes(corrupted), good, good, old)]
    assert verdicts == [Verdict.REJECTED] * 3 + [Verdict.SIGNED] + [Verdict.REJECTED] * 2
    s = rx.stats
    assert (s.unsigned_rejected, s.bad_signature, s.accepted, s.replayed, s.stale) == (1, 2, 1, 1, 1)
    assert s.rejected == 5
    # A forged frame does not move its stream: the genuine next frame still gets through.
    ahead = LinkSigning(os.urandom(32), 3, SigningState(unix_clock=lambda: time.time() + 99))
    forged_ahead = ahead.sign(_cmd())
    assert forged_ahead is not None
    assert rx.check(forged_ahead) is Verdict.REJECTED
    nxt = tx.sign(_cmd())
    assert nxt is not None
    assert rx.check(nxt) is Verdict.SIGNED
    # A new stream just inside the one-minute window is taken (clock skew between machines).
    skew = LinkSigning(KEY, 5, SigningState(unix_clock=lambda: time.time() - 50)).sign(_cmd())
    assert skew is not None
    assert rx.check(skew) is Verdict.SIGNED


def test_unsigned_policy() -> None:
    _, rx = _pair()
    radio = bytes(VEH.radio_status_encode(200, 190, 90, 80, 5, 0, 0).pack(VEH))
    assert rx.check(radio) is Verdict.EXEMPT  # as PX4: radios cannot sign
    assert rx.check(_hb()) is Verdict.REJECTED  # a heartbeat could steer our replies: no
    open_rx = LinkSigning(KEY, 0, SigningState(), accept_unsigned=True)
    assert open_rx.check(_hb()) is Verdict.UNSIGNED
    wrong = LinkSigning(os.urandom(32), 3, SigningState()).sign(_hb())
    assert wrong is not None
    assert open_rx.check(wrong) is Verdict.REJECTED
    v1 = bytes(VEH.heartbeat_encode(2, 12, 0, 0, 4).pack(VEH, force_mavlink1=True))
    assert v1[0] == 0xFE
    assert open_rx.check(v1) is Verdict.UNSIGNED
    assert rx.check(v1) is Verdict.REJECTED
    assert (open_rx.stats.unsigned_accepted, open_rx.stats.bad_signature) == (2, 1)
    assert rx.sign(v1) is None
    assert rx.stats.unsignable == 1


def test_timestamps_increase_and_follow_the_wall_clock() -> None:
    clock = [1.7e9]
    st = SigningState(unix_clock=lambda: clock[0])
    a = st.next_timestamp()
    assert a - unix_to_mavlink_ts(clock[0]) in (0, 1)
    assert st.next_timestamp() == a + 1  # same wall time: +1 tick
    clock[0] += 10.0
    assert st.next_timestamp() == unix_to_mavlink_ts(clock[0])
    clock[0] -= 100.0  # the wall clock steps back: never below what we used
    assert st.next_timestamp() > unix_to_mavlink_ts(clock[0] + 100.0)


def test_state_survives_a_restart(tmp_path: Path) -> None:
    path = tmp_path / "link.state"
    tx, _ = _pair()
    st = SigningState(path)
    rx = LinkSigning(KEY, 0, st)
    frames = [tx.sign(_cmd()) for _ in range(3)]
    assert all(f is not None and rx.check(f) is Verdict.SIGNED for f in frames)
    used = max(st.next_timestamp() for _ in range(5))
    st.check_writable()
    st.close()
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    doc = json.loads(path.read_text())
    assert doc["timestamp"] == used
    assert len(doc["streams"]) == 1
    # Restarted: every frame from before is a replay; ours start above the old ones plus the margin.
    st2 = SigningState(path)
    rx2 = LinkSigning(KEY, 0, st2)
    assert [rx2.check(f) for f in frames if f is not None] == [Verdict.REJECTED] * 3
    assert rx2.stats.replayed == 3
    assert st2.restored_timestamp == used
    assert st2.next_timestamp() > used + st2.margin_ticks
    nxt = tx.sign(_cmd())
    assert nxt is not None
    assert rx2.check(nxt) is Verdict.SIGNED
    # A restart with the wall clock far behind (no RTC) still continues above.
    st3 = SigningState(path, unix_clock=lambda: time.time() - 86400)
    assert st3.next_timestamp() > used


def test_autosave_writes_periodically(tmp_path: Path) -> None:
    path = tmp_path / "auto.state"
    st = SigningState(path, save_period_s=0.05).start_autosave()
    tx, _ = _pair()
    rx = LinkSigning(KEY, 0, st)
    f = tx.sign(_cmd())
    assert f is not None
    assert rx.check(f) is Verdict.SIGNED
    end = time.monotonic() + 5.0
    while time.monotonic() < end and not (path.exists() and json.loads(path.read_text())["streams"]):
        time.sleep(0.02)
    assert json.loads(path.read_text())["streams"][0][:3] == [3, 1, 1]  # as if killed now
    st.close()
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_bad_state_file_is_refused_with_the_reason(tmp_path: Path) -> None:
    path = tmp_path / "bad.state"
    path.write_text("{not json")
    with pytest.raises(SigningError, match=r"bad\.state.*delete"):
        SigningState(path)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):
            pytest.skip("running as root: the directory stays writable")
        with pytest.raises(SigningError, match="--signing-state"):
            SigningState(ro / "x.state").check_writable()
    finally:
        ro.chmod(0o700)


def test_default_state_path_is_beside_the_key_per_program() -> None:
    assert default_state_path("/etc/ss/cobots.key", "companion") == Path("/etc/ss/cobots.key.companion.state")


def test_new_stream_window_is_one_minute() -> None:
    assert NEW_STREAM_WINDOW_TICKS == 60 * TICKS_PER_S


def test_keygen(tmp_path: Path) -> None:
    path = tmp_path / "k.key"
    key = write_key_file(path)
    assert load_key(path) == key
    assert len(key) == 32
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    with pytest.raises(FileExistsError):
        write_key_file(path)
    assert load_key(path) == key
    key2 = write_key_file(path, force=True)
    assert key2 != key
    assert load_key(path) == key2
    assert stat.S_IMODE(path.stat().st_mode) == 0o600


def test_keygen_cli(tmp_path: Path) -> None:
    path = tmp_path / "cli.key"
    cmd = [sys.executable, "-m", "shapeshifter.cli", "keygen", str(path)]
    first = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    assert first.returncode == 0, first.stderr
    assert "--key" in first.stdout
    assert str(path) in first.stdout
    key = load_key(path)
    again = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    assert again.returncode == 1
    assert "--force" in again.stderr
    assert load_key(path) == key
    forced = subprocess.run([*cmd, "--force"], capture_output=True, text=True, cwd=ROOT, check=False)
    assert forced.returncode == 0
    assert load_key(path) != key
