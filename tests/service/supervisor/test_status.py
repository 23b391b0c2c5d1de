"""The status record from the supervisor's situation: what it says in each phase, and the link's ages."""

from __future__ import annotations

import math

from auv_npc.protocol.ids import MODE_MANUAL, MODE_STABILIZE
from auv_npc.protocol.messages import CommandLong
from auv_npc.protocol.state import VehicleState
from auv_npc.protocol.telemetry import encode
from auv_npc.service.flight.intake import Intake, Verdict
from auv_npc.service.supervisor.operator_commands import Intent, command_for, operator_command
from auv_npc.service.supervisor.phases import Phase
from auv_npc.service.supervisor.status import Progress, situation, status_record
from auv_npc.service.supervisor.supervisor import Supervisor, SupervisorConfig

US, GCS = (255, 191), (255, 190)


def _sup() -> Supervisor:
    s = Supervisor(SupervisorConfig(255, False, 0.05, 0.5, 30.0, 100.0), 0.0)
    s.preflight.problems = lambda now: ()  # type: ignore[method-assign]
    return s


def _state(t: float) -> Intake:
    return Intake(Verdict.OK, t, (3.0, -4.0, 0.0), (0.0, 0.0, 0.0))


def _command(intent: Intent) -> CommandLong:
    cmd = operator_command(command_for(intent, US), GCS, US, 1)
    assert cmd is not None
    return cmd


def _record(s: Supervisor, now: float, state: VehicleState | None = None, **counters: int):
    return status_record(s, now, 1e9, "host:1:2", state, Progress(2, 5, 1.5), counters, False, 0.5)


def test_before_the_first_heartbeat_nothing_of_the_vehicle_is_claimed() -> None:
    s = _sup()
    r = _record(s, 1.0)
    assert (r.phase, r.engaged, r.armed, r.mode) == ("wait_vehicle", False, None, None)
    assert r.heartbeat_age_s is None
    assert r.why == "waiting for the vehicle's HEARTBEAT" and r.position is None and r.time_to_go_s is None
    assert encode(r)  # a record JSON can carry, nulls and all


def test_standby_says_what_it_waits_for_and_the_ages_grow_with_the_clock() -> None:
    s = _sup()
    s.on_heartbeat(0.0, False, MODE_STABILIZE, 12)
    s.on_param(0.1, "SYSID_MYGCS", 255.0)
    s.on_state(0.2, _state(1.0))
    assert s.phase is Phase.STANDBY
    r = _record(s, 3.2)
    assert r.armed is False and r.mode == "STABILIZE"
    assert math.isclose(r.heartbeat_age_s, 3.2) and math.isclose(r.state_age_s, 3.0)
    assert r.why == "waiting for the operator's start (auv-npc engage)"
    s.on_operator(3.3, _command(Intent.START))  # refused: disarmed, stays in standby
    assert s.phase is Phase.STANDBY and _record(s, 3.3).why == r.why


def test_flying_it_reports_the_leg_the_depth_aim_and_the_time_to_go() -> None:
    s = _sup()
    s.on_heartbeat(0.0, True, MODE_MANUAL, 12)
    s.on_param(0.1, "SYSID_MYGCS", 255.0)
    s.on_state(0.2, _state(1.0))
    s.on_operator(0.3, _command(Intent.START))
    assert s.phase is Phase.READY
    assert situation(s, 0.3) == "started: engaging on the next state"
    s.on_state(0.35, _state(1.05))
    s.mission_end = 100.0
    for k in range(2, 41):
        s.on_state(0.3 + 0.05 * k, _state(1.0 + 0.05 * k))
    state = VehicleState(3.0, 3.0, -4.0, -math.pi / 2, 0.0, 0.0, 0.0, "odometry", z=1.4)
    r = _record(s, 2.3, state, bad_frames=2, replayed=1, unknown_frames=9)
    assert (r.phase, r.engaged, r.why) == ("engaged", True, "flying the mission")
    assert (r.leg, r.legs, r.depth_m, r.target_depth_m, r.position) == (2, 5, 1.4, 1.5, (3.0, -4.0))
    assert math.isclose(s.mission_time, 1.95) and math.isclose(r.time_to_go_s, 100.0 - 1.95)
    assert math.isclose(r.heading_deg, 270.0)
    assert math.isclose(r.state_rate_hz, 20.0)
    assert r.rejected_frames == 3  # unknown messages are not refused frames
    assert r.pilot_gain == 0.5  # the gain the sticks are computed for, as the loop hands it
    s.on_operator(2.4, _command(Intent.STOP))
    r = _record(s, 2.5, state)
    assert r.engaged is False and r.target_depth_m is None
    assert r.why.startswith("waiting for the operator's start") and "(out of guidance: stopped by" in r.why


def test_stopped_it_says_why() -> None:
    s = _sup()
    s.on_stop(1.0, "SIGTERM")
    assert _record(s, 1.1).why == "stopped: SIGTERM" and _record(s, 1.1).phase == "done"
