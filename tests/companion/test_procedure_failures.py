"""Every docking and undocking failure branch, driven by the messages the vehicles send.

The companion runs in-process on real UDP sockets between two scripted Cobots and a GCS
(``scripted_pair.py``, vehicle time); each case injects one fault in a vehicle (a refused or
unanswered command, a command accepted but not carried out, a message never sent, a Cobot that
cannot move, latch or lift, a link cut) and asserts what the operator receives (the STATUSTEXT
reason and its severity, the COMMAND_ACK result) and the configuration the pair ends in
(SHAPESHIFTER_CONFIGURATION), plus what the vehicles were told to do to end safely (the top back
in AUTO.LOITER, the base back on its feet, the PEMs holding again). The table of these branches:
docs/reliability.md ("Docking and undocking failures").
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import pytest
from scripted_pair import FACE_M, MODE_LOITER, MODE_OFFBOARD, ScriptedPair

from companion.pair.state import PairConfig
from mavlink_dialect import loader, px4_modes
from mavlink_dialect.generated import shapeshifter as d

C = PairConfig
DENIED, FAILED = d.MAV_RESULT_DENIED, d.MAV_RESULT_FAILED
TEMP = d.MAV_RESULT_TEMPORARILY_REJECTED
ERROR, CRITICAL = d.MAV_SEVERITY_ERROR, d.MAV_SEVERITY_CRITICAL
SET_MODE, ARM = d.MAV_CMD_DO_SET_MODE, d.MAV_CMD_COMPONENT_ARM_DISARM
PEM, PREPARE = loader.CMD_PEM, loader.CMD_DOCK_PREPARE


def _loiter_only(result: Any) -> Callable[[Any], Any]:
    """Answer ``result`` to DO_SET_MODE AUTO.LOITER, accept other modes."""

    def answer(m: Any) -> Any:
        mode = px4_modes.custom_mode(int(m.param2), int(m.param3))
        return result if mode == MODE_LOITER else d.MAV_RESULT_ACCEPTED

    return answer


@pytest.fixture
def pair() -> Iterator[ScriptedPair]:
    p = ScriptedPair()
    yield p
    p.close()


@dataclass(frozen=True)
class Case:
    name: str
    fault: Callable[[ScriptedPair], None]
    reason: str  # the STATUSTEXT (severity ERROR) that ends the procedure
    ends: PairConfig
    vehicle_s: float = 60.0  # how long (vehicle time) the procedure may take to fail
    from_start: bool = False  # the fault is there before the companion first hears the Cobots

    def __str__(self) -> str:
        return self.name


def _set(**kw: Any) -> Callable[[ScriptedPair], None]:
    """A fault: attributes of the top (``top_*``) or the base (``base_*``)."""

    def fault(p: ScriptedPair) -> None:
        for key, value in kw.items():
            who, attr = key.split("_", 1)
            setattr(p.top if who == "top" else p.base, attr, value)

    return fault


def _answer(who: str, command: int, how: Any) -> Callable[[ScriptedPair], None]:
    def fault(p: ScriptedPair) -> None:
        (p.top if who == "top" else p.base).answers[command] = how

    return fault


DOCKING = [
    Case("base refuses DOCK_PREPARE", _answer("base", PREPARE, DENIED),
         "docking failed: dock_prepare refused (MAV_RESULT 2)", C.SINGLE_FLIGHT),
    Case("base refuses DOCK_PREPARE for now, every time", _answer("base", PREPARE, TEMP),
         "docking failed: dock_prepare refused (MAV_RESULT 1)", C.SINGLE_FLIGHT),
    Case("base never answers DOCK_PREPARE", _answer("base", PREPARE, "ignore"),
         "docking failed: dock_prepare refused (no answer after retries)", C.SINGLE_FLIGHT),
    Case("base accepts but does not turn", _set(base_stuck_dock_pose=True),
         "docking failed: Cobot 2 not in dock pose after 15 s", C.SINGLE_FLIGHT),
    Case("top never sent LOCAL_POSITION_NED", _set(top_mute={"LOCAL_POSITION_NED"}),
         "docking failed: no position of Cobot 1", C.SINGLE_FLIGHT, from_start=True),
    Case("top refuses OFFBOARD", _answer("top", SET_MODE, DENIED),
         "docking failed: offboard refused (MAV_RESULT 2)", C.SINGLE_FLIGHT),
    Case("top accepts OFFBOARD but stays in its mode", _set(top_stuck_mode=True),
         "docking failed: Cobot 1 did not enter OFFBOARD", C.SINGLE_FLIGHT),
    Case("base never sent GLOBAL_POSITION_INT", _set(base_mute={"GLOBAL_POSITION_INT"}),
         "docking failed: positions of both Cobots not reported", C.SINGLE_FLIGHT, from_start=True),
    Case("top cannot move to the approach point", _set(top_speed_m_s=0.0),
         "docking failed: Cobot 1 not over the base after 40 s", C.SINGLE_FLIGHT, 80.0),
    Case("base fails the PEM engage", _answer("base", PEM, FAILED),
         "docking failed: pem_engage_base refused (MAV_RESULT 4)", C.SINGLE_FLIGHT),
    Case("top keeps the PEM engage in progress", _answer("top", PEM, "in_progress"),
         "docking failed: PEM engage not acknowledged", C.SINGLE_FLIGHT),
    Case("PEMs do not latch", _set(top_no_latch=True),
         "docking failed: no latch (PEMs did not hold); abort and retry", C.SINGLE_FLIGHT),
    Case("top settles 4 cm off the base's axis", _set(top_bias_ne_m=(0.04, 0.0)),
         "docking failed: Cobot 1 4.0 cm off the base's axis, not centred within 1.5 cm; abort and retry",
         C.SINGLE_FLIGHT),
]  # fmt: skip

UNDOCKING = [
    Case("pair tilted and wedged", lambda p: None,  # set up by the test (rolled by hand first)
         "undocking failed: pair not upright (off by 0.50 rad)", C.DOCKED),
    Case("top refuses the PEM release", _answer("top", PEM, DENIED),
         "undocking failed: pem_release_top refused (MAV_RESULT 2)", C.DOCKED),
    Case("base PEMs stay engaged", _set(base_stuck_pems=True),
         "undocking failed: PEMs did not release", C.DOCKED),
    Case("base refuses to disarm", _set(base_armed=True, base_answers={ARM: DENIED}),
         "undocking failed: disarm_base refused (MAV_RESULT 2)", C.DOCKED),
    Case("base stays armed", _set(base_armed=True, base_stuck_armed=True),
         "undocking failed: Cobot 2 did not disarm", C.DOCKED),
    Case("top does not lift off", _set(top_no_lift=True),
         "undocking failed: Cobot 1 did not lift off", C.DOCKED),
    Case("top refuses OFFBOARD once free", _answer("top", SET_MODE, DENIED),
         "undocking failed: offboard refused (MAV_RESULT 2)", C.SINGLE_FLIGHT),
    Case("top does not climb", _set(top_no_climb=True),
         "undocking failed: Cobot 1 did not climb", C.SINGLE_FLIGHT),
    Case("base refuses DOCK_PREPARE 0", _answer("base", PREPARE, DENIED),
         "undocking failed: dock_prepare_off refused (MAV_RESULT 2)", C.SINGLE_FLIGHT),
    Case("base does not turn back", _set(base_stuck_dock_pose=True),
         "undocking failed: Cobot 2 not back on its feet", C.SINGLE_FLIGHT),
    Case("top refuses AUTO.LOITER", _answer("top", SET_MODE, _loiter_only(DENIED)),
         "undocking failed: loiter refused (MAV_RESULT 2)", C.SINGLE_FLIGHT),
    Case("top keeps AUTO.LOITER in progress", _answer("top", SET_MODE, _loiter_only("in_progress")),
         "undocking failed: Cobot 1 did not take AUTO.LOITER", C.SINGLE_FLIGHT),
]  # fmt: skip


def _ended(p: ScriptedPair, case: Case, n_texts: int) -> None:
    p.run_until(lambda: bool(p.said(case.reason)), case.vehicle_s, f"'{case.reason}'")
    p.step(25)
    said = [(s, t) for s, t in p.texts[n_texts:] if "failed" in t or "aborted" in t]
    assert said[0] == (ERROR, case.reason), said
    assert p.configuration() == case.ends
    # The reason is in the transition's report too: the operator sees why the pair is where it is.
    assert p.said(f"-> {case.ends.name}: {case.reason}")


@pytest.mark.parametrize("case", DOCKING, ids=str)
def test_docking_failure(pair: ScriptedPair, case: Case) -> None:
    if case.from_start:
        case.fault(pair)
    pair.start()
    case.fault(pair)
    n = len(pair.texts)
    assert pair.request(C.DOCKED) == d.MAV_RESULT_ACCEPTED
    _ended(pair, case, n)
    # The abort leaves both Cobots free and safe: the top (if it went OFFBOARD) in AUTO.LOITER,
    # the base (if it turned) back on its feet; no PEM holds the top.
    top, base = pair.top, pair.base
    if top.mode == MODE_OFFBOARD or pair.commands_to(top, SET_MODE)[1:]:
        assert top.mode == MODE_LOITER or top.answers.get(SET_MODE) == DENIED or top.stuck_mode
    if not base.stuck_dock_pose:
        assert not base.dock_pose
    assert not (top.docked)
    assert not (base.docked)
    assert top.armed
    assert top.in_air


def test_a_base_still_turning_is_asked_again(pair: ScriptedPair) -> None:
    """DOCK_PREPARE 1 answered TEMPORARILY_REJECTED (as the SITL's base still turning back onto its
    feet after an undocking): sent again every 0.5 s; accepted the third time, the docking goes on."""
    pair.start()
    answers = iter([TEMP, TEMP])
    pair.base.answers[PREPARE] = lambda m: next(answers, d.MAV_RESULT_ACCEPTED)
    assert pair.request(C.DOCKED) == d.MAV_RESULT_ACCEPTED
    pair.run_until(lambda: pair.configuration() == C.DOCKED, 60.0, "DOCKED")
    sent = pair.commands_to(pair.base, PREPARE)
    assert len(sent) == 3
    assert not pair.said("docking failed")


def test_the_descent_waits_while_the_top_is_off_the_base_s_axis(pair: ScriptedPair) -> None:
    """Off the axis by more than the centring tolerance (a wind), the top holds its height over the
    base; once back on the axis it goes on down and docks."""
    pair.start()
    pair.top.bias_ne_m = (0.0, 0.04)
    assert pair.request(C.DOCKED) == d.MAV_RESULT_ACCEPTED
    pair.run_until(lambda: pair.top.pems and pair.base.pems, 60.0, "the PEMs engaged")
    z0 = pair.top.pos_ned_m[2]
    pair.step(200)  # 4 s: the descent would be 0.8 m down
    assert pair.top.pos_ned_m[2] == pytest.approx(z0, abs=0.02)
    assert pair.configuration() == C.DOCKING
    pair.top.bias_ne_m = (0.0, 0.01)  # within 1.5 cm: on down
    pair.run_until(lambda: pair.configuration() == C.DOCKED, 20.0, "DOCKED")
    assert pair.said("docking done: both Cobots report docked")


def test_a_top_on_the_face_without_a_latch_lifts_off_before_the_abort(pair: ScriptedPair) -> None:
    """Touching the base's face without a latch for 0.5 s, the top climbs 0.5 m off it, then the
    docking ends (the autopilot's land detector would disarm it on the face, and the base could
    not turn back onto its feet under it): the top in AUTO.LOITER up there, the base on its feet."""
    pair.start()
    pair.top.no_latch = True
    assert pair.request(C.DOCKED) == d.MAV_RESULT_ACCEPTED
    pair.run_until(lambda: pair.top.on_face, 60.0, "the top on the base's face")
    t_touch = pair.t_us
    pair.run_until(lambda: pair.configuration() == C.SINGLE_FLIGHT, 15.0, "the docking's end")
    assert (pair.t_us - t_touch) * 1e-6 < 10.0  # not the descent's 18 s timeout
    assert pair.said("touched the base without a latch; lifting off")
    assert pair.said("docking failed: no latch (PEMs did not hold); abort and retry")
    assert not pair.top.on_face
    assert pair.base.pos_ned_m[2] - FACE_M - pair.top.pos_ned_m[2] >= 0.5
    pair.run_until(lambda: pair.top.mode == MODE_LOITER and not pair.base.dock_pose, 5.0, "loiter, feet")


def test_docking_aborted_by_the_operator(pair: ScriptedPair) -> None:
    pair.start()
    pair.top.speed_m_s = 0.2
    assert pair.request(C.DOCKED) == d.MAV_RESULT_ACCEPTED
    pair.run_until(lambda: pair.top.mode == MODE_OFFBOARD and pair.base.dock_pose, 10.0, "on the way")
    assert pair.request(C.SINGLE_FLIGHT) == d.MAV_RESULT_ACCEPTED
    pair.step(50)
    assert pair.said("configuration DOCKING -> SINGLE_FLIGHT: docking aborted by the operator")
    assert pair.configuration() == C.SINGLE_FLIGHT
    assert pair.top.mode == MODE_LOITER  # the top hovers where it is
    assert not pair.base.dock_pose  # the base is back on its feet


@pytest.mark.parametrize(
    ("setup", "reason"),
    [
        (_set(base_in_air=True, base_armed=True), "dock refused: base Cobot 2 must be landed and disarmed"),
        (_set(top_in_air=False), "dock refused: top Cobot 1 must be flying (armed, in the air)"),
        (_set(base_battery_pct=10), "dock refused: Cobot 2 battery 10% is below the 20% reserve"),
    ],
    ids=["base not landed", "top not flying", "base battery low"],
)
def test_docking_refused(pair: ScriptedPair, setup: Callable[[ScriptedPair], None], reason: str) -> None:
    pair.start()
    setup(pair)
    pair.step(10)
    result = pair.request(C.DOCKED)
    pair.step(5)
    assert result in (d.MAV_RESULT_TEMPORARILY_REJECTED, DENIED)
    assert pair.said(reason), pair.texts[-3:]
    assert pair.configuration() == C.SINGLE_FLIGHT


@pytest.mark.parametrize("case", UNDOCKING, ids=str)
def test_undocking_failure(pair: ScriptedPair, case: Case) -> None:
    pair.start()
    pair.dock()
    if case.name == "pair tilted and wedged":
        pair.base.armed = True  # both armed: the rate loop may turn the pair
        pair.top.gyro_y_rad_s = -0.5  # rolled by hand: 0.5 rad about y_P (top FRD y = -y_P) in 1 s
        pair.step(50)
        pair.top.gyro_y_rad_s = 0.0  # ... and wedged: the motors cannot turn it back
        pair.step(25)
    case.fault(pair)
    n = len(pair.texts)
    assert pair.request(C.SINGLE_FLIGHT) == d.MAV_RESULT_ACCEPTED
    _ended(pair, case, n)
    top, base = pair.top, pair.base
    if case.ends == C.DOCKED:
        # Still latched: the PEMs hold again (a released interface must not be rolled), and the
        # companion keeps the rotors at zero.
        assert top.docked
        assert base.docked
        assert top.pems
        assert base.pems or base.stuck_pems
        speeds = [m.rotor_speed for m in top.received if m.get_type() == "SHAPESHIFTER_MOTOR_COMMAND"]
        assert speeds
        assert min(speeds[-1]) < 100.0  # not the lift's equal speeds: zero, or the rate loop's hold
    else:
        assert not (top.docked)
        assert not (base.docked)
        assert top.in_air
        assert top.armed


def test_undocking_refused_while_the_pair_turns(pair: ScriptedPair) -> None:
    pair.start()
    pair.dock()
    pair.top.gyro_y_rad_s = -0.5
    pair.step(10)
    assert pair.request(C.SINGLE_FLIGHT) == d.MAV_RESULT_TEMPORARILY_REJECTED
    assert pair.said("undock refused: pair turning at 0.50 rad/s, stop rolling first")
    pair.step(5)
    assert pair.configuration() == C.DOCKED


def test_a_cobot_link_cut_while_uprighting_stops_the_undocking(pair: ScriptedPair) -> None:
    """The rolling safety stop guards the uprighting: braked to rest on the IMU still there, then
    zero torque; DOCKED, the reason."""
    pair.start()
    pair.dock()
    pair.base.armed = True
    pair.top.gyro_y_rad_s = -0.5
    pair.step(50)
    pair.top.gyro_y_rad_s = 0.0
    pair.step(25)
    n = len(pair.texts)
    assert pair.request(C.SINGLE_FLIGHT) == d.MAV_RESULT_ACCEPTED
    pair.step(10)
    pair.base.ep.cut = True
    pair.run_until(lambda: bool(pair.said("safety stop: link to Cobot 2 quiet")), 2.0, "the safety stop")
    pair.run_until(lambda: bool(pair.said("safety stop: the pair is at rest")), 2.0, "the pair at rest")
    pair.step(25)
    stops = [(s, t) for s, t in pair.texts[n:] if t.startswith("safety stop")]
    assert all(sev == CRITICAL for sev, _ in stops)
    assert stops[0][1].endswith("braking to rest on Cobot 1's IMU")
    assert stops[1][1].endswith("zero torque to both")
    assert pair.configuration() == C.DOCKED
    assert pair.safety_stop
    assert pair.top.docked
    assert pair.base.docked
    zero = [m for m in pair.top.received if m.get_type() == "SHAPESHIFTER_MOTOR_COMMAND"][-1]
    assert zero.flags & d.SHAPESHIFTER_MOTOR_FLAG_ZERO_TORQUE
    assert max(zero.rotor_speed) == 0.0
