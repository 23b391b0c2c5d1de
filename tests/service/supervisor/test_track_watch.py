"""A vehicle that does not follow its commands is not flown on to "mission flown to its end"."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

from auv_npc.protocol.messages import ManualControl
from auv_npc.service.actions import Answer, Finish, SendNeutral, SendStatustext
from auv_npc.service.flight.pilot import Flight, Pilot, controller_config
from auv_npc.service.mission.catalogue import MissionSpec
from auv_npc.service.supervisor.operator_commands import Intent
from auv_npc.service.supervisor.phases import EXIT_ABORTED, Phase
from auv_npc.service.supervisor.track_watch import DEPTH, FOR_S, GRACE_S, PATH, TrackWatch
from auv_npc.vehicles.profile import load_profile
from tests.service.supervisor.test_engagement import _command, _names, _standby, _started, _state, _sup

STILL = (0.0, 0.0, 0.0)


def test_only_a_distance_beyond_the_limit_and_not_closing_after_the_rejoins_minute_is_a_verdict() -> None:
    w = TrackWatch()
    assert w.observe(0.0, 50.0) is None  # this engagement's first command: its rejoin's minute begins
    assert w.observe(GRACE_S - 1.0, 50.0) is None
    g = GRACE_S
    assert w.observe(g, PATH.off_m + 1.0) is None
    assert w.observe(g + FOR_S - 0.1, 20.0) is None
    assert w.observe(g + FOR_S - 0.05, PATH.off_m) is None  # back within it: counted afresh
    assert w.observe(g + FOR_S, math.nan) is None
    assert w.observe(g + FOR_S + 1.0, 6.0) is None
    said = w.observe(g + 2 * FOR_S + 1.0, 6.0)
    assert said is not None and "6.0 m off its path and not closing (6.0 m 10 s before)" in said.reason
    assert "input hold" in said.reason and said.what == "path" and said.t == g + 2 * FOR_S + 1.0
    w.restart()
    assert w.observe(g + 2 * FOR_S + 2.0, 6.0) is None and w.observe(g + 3 * FOR_S + 3.0, 6.0) is None


def test_a_vehicle_catching_up_on_its_path_is_following_it() -> None:
    w = TrackWatch()
    w.observe(0.0, 40.0)
    for k in range(round(100.0 / 0.05)):  # 40 m behind, closing at the Heavy's 0.43 m/s to spare
        t = GRACE_S + 0.05 * k
        assert w.observe(t, max(40.0 - 0.43 * (t - GRACE_S), 0.0)) is None
    said, start = None, 200.0
    for k in range(round(FOR_S / 0.05) + 1):  # then closing by half of PATH.closing_m in FOR_S: not following
        t = start + 0.05 * k
        said = w.observe(t, 30.0 - 0.5 * PATH.closing_m * (t - start) / FOR_S)
        assert (said is None) is (k < round(FOR_S / 0.05))
    assert said is not None and "not closing" in said.reason


def test_a_vehicle_off_its_depth_plan_and_not_closing_is_not_following_above_or_below_it() -> None:
    for sign in (1.0, -1.0):  # below the plan (a held dive), above it (a held climb, a lost thruster)
        w = TrackWatch()
        assert w.observe(0.0, 0.0, sign * 3.0) is None  # the rejoin's minute
        assert w.observe(GRACE_S, 0.0, sign * DEPTH.off_m) is None  # at the limit: not beyond it
        said = None
        for k in range(round(FOR_S / 0.05) + 1):  # beyond, drifting away at 0.01 m/s
            t = GRACE_S + 0.05 * (k + 1)
            said = w.observe(t, 0.4, sign * (DEPTH.off_m + 0.1 + 0.01 * (t - GRACE_S)))
            assert (said is None) is (k < round(FOR_S / 0.05))
        assert said is not None and said.what == "depth plan"
        assert "m off its depth plan and not closing" in said.reason and "vertical" in said.reason


def test_a_depth_catch_up_at_the_depth_rate_is_following_and_a_planar_verdict_comes_first() -> None:
    w = TrackWatch()
    w.observe(0.0, 0.0, 0.0)
    for k in range(round(40.0 / 0.05)):  # 6 m above the plan after a takeover, closing at 0.2 m/s
        t = GRACE_S + 0.05 * k
        assert w.observe(t, 0.0, -max(6.0 - 0.2 * (t - GRACE_S), 0.0)) is None
    for k in range(round(FOR_S / 0.05) + 1):
        said = w.observe(200.0 + 0.05 * k, PATH.off_m + 1.0, DEPTH.off_m + 1.0)
    assert said is not None and said.what == "path"


def test_the_distance_is_from_where_the_mission_says_the_vehicle_should_be_now_whatever_the_delay() -> None:
    infante = load_profile("infante")
    pilot = Pilot(controller_config("default", infante, 4.0), MissionSpec("paper-circle"), infante, 1)
    assert pilot.reference is not None
    here = pilot.reference.sample(100.0).eta
    where_d_ago = pilot.reference.sample(96.0).eta  # where a 4 s horizon's reference is not

    def flight(at: tuple[float, float, float]) -> Flight:
        output = SimpleNamespace(xi=(*at, 0.0, 0.0, 0.0))
        return Flight(STILL, ManualControl(1, 0, 0, 500, 0), output, 100.0)  # type: ignore[arg-type]

    assert pilot.off_path(flight(here)) < 1e-9  # on its path at d = 4 s: nothing off
    assert pilot.off_path(flight(where_d_ago)) > 1.0
    assert pilot.off_path(Flight(STILL, ManualControl(1, 0, 0, 500, 0), None, 100.0)) == 0.0
    aimed = Flight(STILL, ManualControl(1, 0, 0, 500, 0), None, 100.0, depth_ref=4.0)
    assert pilot.off_depth(aimed, 5.5) == 1.5 and pilot.off_depth(aimed, 3.0) == -1.0
    assert pilot.off_depth(Flight(STILL, ManualControl(1, 0, 0, 500, 0), None, 100.0), 9.0) == 0.0


def test_the_depth_is_judged_where_the_plan_holds_a_depth_not_in_a_climb_or_dive(tmp_path: Path) -> None:
    heavy, mission = load_profile("bluerov2-heavy"), tmp_path / "dive.toml"
    legs = ((0, 2), (30, 8), (60, 8))  # north m, depth m: a 6 m dive on the first leg
    points = "".join(f"[[waypoints]]\nnorth = {n}\neast = 0.0\ndepth = {z}\n" for n, z in legs)
    mission.write_text(f'name = "a dive"\nspeed = 0.3\n{points}')
    pilot = Pilot(controller_config("default", heavy, 0.5), MissionSpec(str(mission)), heavy, 1)
    pilot.engage(SimpleNamespace(eta=(0.0, 0.0, 0.0)), 2.0)  # type: ignore[arg-type]
    times = [0.5 * k for k in range(2000)]
    moving = next(t for t in times if abs(pilot.depth_at(t).z_dot) > 0.01)
    holding = next(t for t in times if t > moving and pilot.depth_at(t).z_dot == 0.0)

    def off(t: float, below: float) -> float:
        aim = pilot.depth_at(t)  # what Pilot.fly gives its Flight
        mc = ManualControl(1, 0, 0, 500, 0)
        flight = Flight(STILL, mc, None, t, depth_ref=aim.z, depth_rate_ref=aim.z_dot)
        return pilot.off_depth(flight, aim.z + below)

    assert off(moving, 3.0) == 0.0 and off(holding, 3.0) == 3.0 and off(holding, -2.0) == -2.0


def _flying(on_arm: bool):
    s = _sup(on_arm=on_arm)
    if on_arm:
        s.on_heartbeat(0.0, True, 19, 12)
        s.on_param(0.1, "SYSID_MYGCS", 255.0)
    else:
        _standby(s)
        _started(s)
    assert s.on_state(0.35, _state(1.05))[0] is Answer.FLY
    return s


def _beyond(s, start: float, seconds: float, distance: float = 8.0, depth: float = 0.0) -> list:
    """Commands flown `distance` m off in the plane and `depth` m in depth for `seconds` of vehicle time from
    `start`: the last answer (empty while nothing is decided)."""
    actions: list = []
    for k in range(round(seconds / 0.05) + 1):
        t = start + 0.05 * k
        actions = s.on_commanded(t, t, STILL, None, distance, depth)
        if actions:
            break
    return actions


def test_off_its_path_the_engagement_ends_and_with_on_arm_the_run_ends_with_exit_3() -> None:
    for on_arm in (False, True):
        s = _flying(on_arm)
        assert _beyond(s, 1.1, GRACE_S - 0.1) == []  # the rejoin's minute: not watched
        actions = _beyond(s, 1.1 + GRACE_S, FOR_S + 0.1)
        assert "off_path" in _names(actions), actions
        if on_arm:
            assert s.phase is Phase.DONE and s.exit_code == EXIT_ABORTED
            assert any(isinstance(a, Finish) for a in actions)
        else:
            assert s.phase is Phase.STANDBY and "guidance_released" in _names(actions)
            now = 1.2 + GRACE_S + FOR_S
            later = [a for k in range(40) for a in s.tick(now + 0.05 * k)]
            assert sum(isinstance(a, SendNeutral) for a in later) == 5  # the burst, then nothing
            s.on_stop(now + 5.0, "SIGTERM")
            assert s.exit_code == EXIT_ABORTED and "off its path at vehicle time" in s.stop_reason


def test_off_its_depth_plan_the_engagement_or_with_on_arm_the_run_ends_saying_so() -> None:
    for on_arm in (False, True):
        s = _flying(on_arm)
        actions = _beyond(s, 1.1, GRACE_S + FOR_S + 0.1, distance=0.0, depth=-2.0)
        told = [a.text for a in actions if isinstance(a, SendStatustext)]
        assert "off_path" in _names(actions) and "off its depth plan: stopped" in told, told
        assert s.off_track is not None and s.off_track.what == "depth plan"
        if on_arm:
            assert s.exit_code == EXIT_ABORTED and "2.0 m off its depth plan" in s.stop_reason
        else:
            s.on_stop(1.2 + GRACE_S + FOR_S, "SIGTERM")
            assert s.exit_code == EXIT_ABORTED and "off its depth plan at vehicle time" in s.stop_reason


def test_the_watch_counts_from_each_engagement() -> None:
    s = _flying(False)
    assert _beyond(s, 1.1, GRACE_S + 5.0) == []  # 5 s beyond after the minute
    now = 7.0 + GRACE_S
    s.on_operator(now, _command(Intent.STOP))
    s.on_state(now + 0.05, _state(now))  # fresh state in standby
    _started(s, now + 0.1)
    assert s.on_state(now + 0.15, _state(now + 0.1))[0] is Answer.FLY
    assert _beyond(s, now + 0.2, GRACE_S + 6.0) == []  # 6 s beyond after this engagement's minute
    assert s.phase is Phase.ENGAGED
