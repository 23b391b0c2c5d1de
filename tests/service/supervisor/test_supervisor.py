"""The supervisor driven by typed events and a fake clock: every transition of its table, and its timers."""

from __future__ import annotations

import pytest

from auv_npc.protocol.ids import (
    MAV_CMD_COMPONENT_ARM_DISARM,
    MAV_CMD_DO_SET_MODE,
    MODE_MANUAL,
    MODE_STABILIZE,
)
from auv_npc.service.actions import (
    Answer,
    Emit,
    Engage,
    FetchMission,
    Finish,
    RequestParams,
    RestartController,
    SendCommand,
    SendHeartbeat,
    SendNeutral,
    SendTimesync,
)
from auv_npc.service.flight.intake import Intake, Verdict
from auv_npc.service.supervisor.phases import TRANSITIONS, Phase
from auv_npc.service.supervisor.supervisor import Supervisor, SupervisorConfig

PERIOD = 0.05


def _sup(arm: bool = False, duration: float | None = None, resume: bool = True) -> Supervisor:
    """--engage on-arm: these tests are about what follows engagement (test_engagement.py is about the
    operator's start)."""
    cfg = SupervisorConfig(255, arm, PERIOD, 0.5, 30.0, duration, resume=resume, engage_on_arm=True)
    return _preflight_passes(Supervisor(cfg, 0.0))


def _preflight_passes(s: Supervisor) -> Supervisor:
    """The preflight (test_preflight.py) clear, so these tests see the rules after it."""
    s.preflight.problems = lambda now: ()  # type: ignore[method-assign]
    return s


def _names(actions: list) -> list[str]:
    return [a.name for a in actions if isinstance(a, Emit)]


def _state(t: float, verdict: Verdict = Verdict.OK) -> Intake:
    return Intake(verdict, t, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))


def _standby(s: Supervisor, armed: bool = True, mode: int = MODE_MANUAL) -> None:
    s.on_heartbeat(0.0, armed, mode, 12)
    s.on_param(0.1, "SYSID_MYGCS", 255.0)
    assert s.phase is Phase.READY  # on-arm: started by itself


def _engaged(s: Supervisor, t: float = 10.0) -> None:
    _standby(s)
    answer, actions = s.on_state(1.0, _state(t))
    assert answer is Answer.FLY and s.phase is Phase.ENGAGED
    assert any(isinstance(a, Engage) for a in actions)  # the mission laid out, the controller afresh


def test_heartbeats_go_out_every_second_from_the_start() -> None:
    s = _sup()
    assert any(isinstance(a, SendHeartbeat) for a in s.tick(0.0))
    assert not any(isinstance(a, SendHeartbeat) for a in s.tick(0.5))
    assert any(isinstance(a, SendHeartbeat) for a in s.tick(1.0))


def test_no_vehicle_in_time_is_exit_1() -> None:
    s = _sup()
    assert s.tick(29.0) and s.exit_code is None
    actions = s.tick(30.5)
    assert s.phase is Phase.DONE and s.exit_code == 1 and "no_vehicle" in _names(actions)
    assert any(isinstance(a, Finish) for a in actions)


def test_the_autopilot_is_asked_for_its_gcs_id_and_a_mismatch_is_exit_2() -> None:
    s = _sup()
    s.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    assert s.phase is Phase.CHECK_SYSID
    assert any(isinstance(a, RequestParams) for a in s.tick(0.0))
    actions = s.on_param(0.2, "SYSID_MYGCS", 254.0)
    assert s.exit_code == 2 and "sysid_mismatch" in _names(actions)
    assert "--sysid 254" in s.stop_reason


def test_no_gcs_id_after_five_tries_is_exit_1() -> None:
    s = _sup()
    s.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    for k in range(6):
        s.tick(float(k))
    assert s.exit_code == 1 and "SYSID_MYGCS" in s.stop_reason


def test_never_arms_unless_asked_and_asks_for_the_streams() -> None:
    s = _sup(arm=False)
    s.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    actions = s.on_param(0.1, "MAV_GCS_SYSID", 255.0)
    commands = [a.command for a in actions if isinstance(a, SendCommand)]
    assert MAV_CMD_COMPONENT_ARM_DISARM not in commands and MAV_CMD_DO_SET_MODE not in commands
    # SET_MESSAGE_INTERVAL for ATTITUDE, LOCAL_POSITION_NED and GPS_RAW_INT (a USBL's fixes)
    assert commands == [511, 511, 511] and s.phase is Phase.READY and not s.we_armed


def test_arm_asks_for_manual_and_arming_and_waits_for_the_heartbeat() -> None:
    s = _sup(arm=True)
    s.on_heartbeat(0.0, False, MODE_STABILIZE, 12)
    actions = s.on_param(0.1, "SYSID_MYGCS", 255.0)
    assert {a.name for a in actions if isinstance(a, SendCommand)} == {"arm", "mode"}
    assert s.phase is Phase.ARMING and s.we_armed
    s.on_command_result(0.2, "arm", 0)
    s.on_command_result(0.2, "mode", 0)
    assert s.phase is Phase.ARMING  # accepted, but not armed in MANUAL yet
    actions = s.on_heartbeat(0.3, True, MODE_MANUAL, 12)
    assert s.phase is Phase.READY and any(isinstance(a, SendCommand) for a in actions)


def test_a_refused_arm_is_exit_1_and_nothing_to_disarm() -> None:
    s = _sup(arm=True)
    s.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    s.on_param(0.1, "SYSID_MYGCS", 255.0)
    s.on_command_result(0.2, "arm", 4)
    assert s.exit_code == 1 and "FAILED" in s.stop_reason and not s.we_armed


def test_silent_until_armed_in_a_flight_mode_then_flies_on_mission_time() -> None:
    s = _sup()
    _standby(s, armed=False)
    assert s.on_state(1.0, _state(5.0))[0] is Answer.SILENT  # the pilot's joystick is the only one
    s.on_heartbeat(1.1, True, MODE_MANUAL, 12)
    answer, actions = s.on_state(1.2, _state(7.0))
    assert answer is Answer.FLY and s.mission_time == 0.0 and "guidance_engaged" in _names(actions)
    assert s.on_state(1.25, _state(7.05))[0] is Answer.FLY and s.mission_time == pytest.approx(0.05)


def test_disengaging_sends_a_short_neutral_burst_then_nothing() -> None:
    s = _sup()
    _engaged(s)
    actions = s.on_heartbeat(2.0, True, MODE_STABILIZE, 12)  # the operator takes over
    assert s.phase is Phase.READY and "guidance_disengaged" in _names(actions)
    neutrals = sum(isinstance(a, SendNeutral) for k in range(40) for a in s.tick(2.0 + 0.05 * k + 1e-6))
    assert neutrals == 5
    assert s.on_state(3.0, _state(11.0))[0] is Answer.SILENT


def test_the_burst_answers_the_states_that_come_and_the_timer_sends_the_rest() -> None:
    """In lockstep states come far faster than the wall clock: the burst lands on them, in simulated time."""
    s = _sup()
    _engaged(s)
    s.on_heartbeat(2.0, True, MODE_STABILIZE, 12)
    answers = [s.on_state(2.0 + 1e-4 * k, _state(11.0 + 0.05 * k))[0] for k in range(2)]
    assert answers == [Answer.NEUTRAL, Answer.NEUTRAL]
    assert not any(isinstance(a, SendNeutral) for a in s.tick(2.0 + 0.04))  # a period after the last one
    timer = sum(isinstance(a, SendNeutral) for k in range(40) for a in s.tick(2.06 + 0.05 * k))
    assert timer == 3 and s.on_state(4.5, _state(12.0))[0] is Answer.SILENT


def test_stale_state_holds_with_neutral_every_period_and_fresh_state_resumes_the_same_mission() -> None:
    s = _sup()
    _engaged(s, t=10.0)
    s.on_state(1.05, _state(10.05))
    actions = s.tick(1.6)
    assert s.phase is Phase.HELD and "state_stale" in _names(actions)
    assert any(isinstance(a, SendNeutral) for a in actions)  # at once, then every period
    neutrals = sum(isinstance(a, SendNeutral) for k in range(1, 11) for a in s.tick(1.6 + 0.05 * k + 1e-6))
    assert neutrals == 10
    answer, actions = s.on_state(2.5, _state(13.0))
    assert answer is Answer.FLY and s.mission_time == pytest.approx(3.0)  # not restarted at 0
    assert "state_fresh" in _names(actions) and any(isinstance(a, RestartController) for a in actions)


@pytest.mark.parametrize("verdict", [Verdict.INVALID, Verdict.IMPLAUSIBLE, Verdict.UNCONFIRMED])
def test_a_doubtful_state_is_answered_with_neutral_and_an_event(verdict: Verdict) -> None:
    s = _sup()
    _engaged(s)
    answer, actions = s.on_state(1.1, _state(10.05, verdict))
    assert answer is Answer.NEUTRAL and f"state_{verdict.value}" in _names(actions)
    assert s.on_state(1.15, _state(10.1))[0] is Answer.FLY


def test_a_reboot_keeps_mission_time_running_and_restarts_the_controller() -> None:
    s = _sup()
    _engaged(s, t=100.0)
    for k in range(1, 100):
        s.on_state(1.0 + 0.05 * k, _state(100.0 + 0.05 * k))
    assert s.mission_time == pytest.approx(4.95)
    s.on_state(6.0, _state(0.0, Verdict.UNCONFIRMED))  # the clock restarted: believed at the next state
    answer, actions = s.on_state(6.05, _state(0.05, Verdict.REBOOT))
    assert answer is Answer.FLY and s.mission_time == pytest.approx(5.05)  # the time that really passed
    assert "state_reboot" in _names(actions) and any(isinstance(a, RestartController) for a in actions)
    assert s.on_state(6.1, _state(0.1))[0] is Answer.FLY and s.mission_time == pytest.approx(5.1)


@pytest.mark.parametrize(("resume", "mission_time"), [(True, 30.0), (False, 0.0)])
def test_after_a_takeover_the_mission_resumes_or_restarts(resume: bool, mission_time: float) -> None:
    s = _sup(resume=resume)
    _engaged(s, t=10.0)
    s.on_heartbeat(2.0, True, MODE_STABILIZE, 12)
    s.on_heartbeat(3.0, True, MODE_MANUAL, 12)
    s.on_state(3.1, _state(40.0))
    assert s.mission_time == pytest.approx(mission_time) and s.engagements == 2


def test_duration_of_vehicle_time_ends_the_mission() -> None:
    s = _sup(duration=1.0)
    _engaged(s, t=10.0)
    s.on_state(1.5, _state(10.5))
    answer, actions = s.on_state(2.0, _state(11.0))
    assert answer is Answer.FLY and s.exit_code == 0 and "mission_complete" in _names(actions)


def test_timesync_only_once_running_and_the_next_deadline() -> None:
    s = _sup()
    assert not any(isinstance(a, SendTimesync) for a in s.tick(0.0))
    _standby(s)
    assert any(isinstance(a, SendTimesync) for a in s.tick(0.2))
    assert s.next_deadline() == pytest.approx(1.0)


def test_every_transition_in_the_table_is_exercised() -> None:
    """The table is the whole machine: each (from, event) names one target."""
    keys = [(src, ev) for src, ev, _, _ in TRANSITIONS]
    assert len(keys) == len(set(keys))
    assert {dst for _, _, dst, _ in TRANSITIONS} == set(Phase) - {Phase.WAIT_VEHICLE}


def test_a_mission_from_the_vehicle_is_fetched_before_arming_and_a_failure_is_exit_1() -> None:
    cfg = SupervisorConfig(255, True, PERIOD, 0.5, 30.0, None, fetch_mission=True, engage_on_arm=True)
    s = _preflight_passes(Supervisor(cfg, 0.0))
    s.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    actions = s.on_param(0.1, "SYSID_MYGCS", 255.0)
    assert s.phase is Phase.MISSION and any(isinstance(a, FetchMission) for a in actions)
    assert not any(
        isinstance(a, SendCommand) for a in actions
    )  # nothing is armed before the mission is known
    actions = s.on_mission(0.5, None)
    assert s.phase is Phase.ARMING and {a.name for a in actions if isinstance(a, SendCommand)} == {
        "arm",
        "mode",
    }
    failed = Supervisor(cfg, 0.0)
    failed.on_heartbeat(0.0, False, MODE_MANUAL, 12)
    failed.on_param(0.1, "SYSID_MYGCS", 255.0)
    failed.on_mission(0.5, "the vehicle has no mission items")
    assert failed.exit_code == 1 and "no mission items" in failed.stop_reason and not failed.we_armed


def test_a_mode_the_service_does_not_fly_is_said_once() -> None:
    s = _sup()
    _standby(s, armed=True, mode=MODE_STABILIZE)
    events = [n for k in range(5) for n in _names(s.on_heartbeat(1.0 + k, True, 2, 12))]  # ALT_HOLD
    assert events.count("mode_not_flown") == 1


def test_the_mission_ends_at_its_end() -> None:
    s = _sup()
    _engaged(s, t=10.0)
    s.mission_end = 1.0
    s.on_state(1.5, _state(10.5))
    answer, actions = s.on_state(2.0, _state(11.0))
    assert answer is Answer.FLY and s.exit_code == 0 and "mission_complete" in _names(actions)


def test_restarting_the_mission_disengages_and_engages_again_at_mission_time_0() -> None:
    """on_mission_change = follow: the vehicle's new mission, laid out afresh from the next state."""
    s = _sup()
    _engaged(s)
    for i in range(1, 40):
        s.on_state(1.0 + 0.05 * i, _state(10.0 + 0.05 * i))
    assert s.mission_time is not None and s.mission_time > 1.0
    out = s.restart_mission(3.0, "the vehicle's new mission")
    assert s.phase is Phase.READY and "guidance_disengaged" in _names(out)
    answer, actions = s.on_state(3.05, _state(12.05))
    assert answer is Answer.FLY and any(isinstance(a, Engage) for a in actions)
    assert s.mission_time == 0.0 and s.engagements == 2
