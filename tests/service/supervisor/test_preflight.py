"""The preflight checks on observations alone; when the Preflight tells the operator and asks the vehicle."""

from __future__ import annotations

import itertools
import math

import pytest

from auv_npc.protocol.ids import (
    EKF_ATTITUDE,
    EKF_CONST_POS_MODE,
    EKF_POS_HORIZ_ABS,
    EKF_POS_HORIZ_REL,
    EKF_POS_VERT_ABS,
    MAV_TYPE_SUBMARINE,
)
from auv_npc.service.actions import Emit, RequestParams, SendCommand
from auv_npc.service.supervisor.preflight import Preflight
from auv_npc.service.supervisor.preflight_checks import (
    CheckStatus,
    Expectations,
    Observations,
    evaluate,
    reference_extent,
    usable_position,
)
from auv_npc.service.supervisor.supervisor import Supervisor, SupervisorConfig
from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS
from auv_npc.vehicles.profile import load_profile

HEAVY = Expectations(
    profile="bluerov2-heavy", frame=2, mission="lawnmower", radius_m=100.0, period=0.05, pilot_gain=1.0
)
GOOD_EKF = EKF_ATTITUDE | EKF_POS_HORIZ_REL | EKF_POS_HORIZ_ABS | EKF_POS_VERT_ABS
STREAM = tuple((10.0 + 0.05 * i, 3.0 + 0.05 * i) for i in range(9))  # (wall, vehicle) every 0.05 s
HEALTHY = Observations(
    vehicle_type=MAV_TYPE_SUBMARINE,
    frame=2.0,
    ekf_flags=GOOD_EKF,
    origin=(56.15, 10.22),
    positions=STREAM,
    attitude_at=10.4,
    mission_extent_m=40.0,
    frames_arrived=True,
    joystick=tuple({**JOYSTICK_DEFAULTS, "JS_GAIN_DEFAULT": 1.0}.items()),  # ArduSub's, at the profile's gain
)
NOW = 10.45


def _by_name(exp: Expectations, obs: Observations, now: float = NOW) -> dict:
    return {c.name: c for c in evaluate(exp, obs, now)}


def test_a_healthy_bluerov2_heavy_passes_every_check() -> None:
    checks = evaluate(HEAVY, HEALTHY, NOW)
    assert [c.name for c in checks] == [
        "vehicle_type",
        "frame",
        "pilot_gain",
        "position_stream",
        "ekf",
        "origin",
        "mission_radius",
        "signing",
    ]
    assert all(c.status is CheckStatus.OK for c in checks), checks
    assert "unsigned" in checks[-1].line


def test_each_fault_is_one_line_naming_it_and_the_fix() -> None:
    from dataclasses import replace

    cases = {
        "vehicle_type": (replace(HEALTHY, vehicle_type=1), "MAV_TYPE_SUBMARINE"),
        "frame": (replace(HEALTHY, frame=1.0), "FRAME_CONFIG = 1 (vectored) but profile bluerov2-heavy"),
        "ekf": (replace(HEALTHY, ekf_flags=EKF_ATTITUDE | EKF_CONST_POS_MODE), "DVL and/or USBL"),
        "mission_radius": (replace(HEALTHY, mission_extent_m=250.0), "--operating-radius-m"),
        "position_stream": (replace(HEALTHY, positions=()), "no LOCAL_POSITION_NED from the vehicle ever"),
        "pilot_gain": (
            replace(HEALTHY, joystick=tuple(JOYSTICK_DEFAULTS.items())),
            "ArduSub boots with a pilot gain of 0.5 (JS_GAIN_DEFAULT = 0.5, JS_GAIN_MIN = 0.25, "
            "JS_GAIN_MAX = 1) but profile bluerov2-heavy computes its sticks for 1: set JS_GAIN_DEFAULT = 1",
        ),
    }
    for name, (obs, words) in cases.items():
        checks = _by_name(HEAVY, obs)
        failing = [c for c in checks.values() if c.status is CheckStatus.FAIL]
        assert [c.name for c in failing] == [name], failing
        assert words in checks[name].line and "\n" not in checks[name].line


def _joystick(**changes: float) -> Observations:
    from dataclasses import replace

    return replace(HEALTHY, joystick=tuple({**dict(HEALTHY.joystick), **changes}.items()))


def test_the_gain_arduSub_streams_passes_if_its_buttons_can_give_it_and_fails_if_not() -> None:
    from dataclasses import replace

    def running(gain: float) -> str:
        check = _by_name(HEAVY, replace(HEALTHY, running_gain=gain))["pilot_gain"]
        return f"{check.status.value}: {check.line}"

    assert running(1.0).endswith("as profile bluerov2-heavy says")  # the boot gain: nothing to say
    assert running(0.75000001).startswith("ok:")  # a gain the buttons give, a hair off in float32
    unheard = _by_name(HEAVY, HEALTHY)["pilot_gain"]
    assert unheard.status is CheckStatus.OK and "no PilotGain heard by this check" in unheard.line
    pressed = running(0.5)
    assert pressed.startswith("ok:") and pressed.endswith("not the boot gain: the sticks follow it")
    refused = running(0.6)  # between two of the steps 0.25 to 1: the parameters changed since the boot
    assert refused.startswith("fail: ArduSub runs a pilot gain of 0.6 (its PilotGain)")
    assert refused.endswith("cannot give: reboot the vehicle")
    pre = Preflight(HEAVY)  # what the loop hands it: the stream's gain, then a restart of the vehicle
    for name, value in dict(HEALTHY.joystick).items():
        pre.param(name, value)
    pre.running_gain(0.6)
    pre.tick(1.0, streaming=True)
    assert any("runs a pilot gain of 0.6" in line for line in pre.problems(1.0))
    pre.running_gain(None)  # rebooted: it runs its boot gain, until its stream says otherwise
    assert not any("pilot_gain" in line for line in pre.problems(1.0))


def test_the_pilot_gain_is_the_one_ardusub_boots_with_and_the_throttle_gain_must_be_1() -> None:
    def gain(**changes: float) -> str:
        check = _by_name(HEAVY, _joystick(**changes))["pilot_gain"]
        return f"{check.status.value}: {check.line}"

    assert gain().startswith("ok: pilot gain 1 (JS_GAIN_DEFAULT = 1, JS_GAIN_MIN = 0.25, JS_GAIN_MAX = 1)")
    # JS_GAIN_DEFAULT above JS_GAIN_MAX: ArduSub takes the step below the middle of 4: 0.25 + 1 * 0.25
    assert gain(JS_GAIN_MAX=1.0, JS_GAIN_MIN=0.25, JS_GAIN_DEFAULT=1.2).startswith(
        "fail: ArduSub boots with a pilot gain of 0.5"
    )
    # beyond JS_GAIN_MAX by more than 0.01: the step below the middle, 0.25 + 1 * (0.8 - 0.25) / 3
    assert gain(JS_GAIN_MAX=0.8).startswith("fail: ArduSub boots with a pilot gain of 0.433")
    assert gain(JS_GAIN_MAX=0.995).startswith("ok: pilot gain 0.995")  # within 0.01 of it: held at it
    assert gain(JS_GAIN_MAX=0.8, JS_GAIN_STEPS=1.0).startswith("fail: ArduSub boots with a pilot gain of 0.8")
    assert (
        gain(JS_THR_GAIN=0.8)
        == "fail: JS_THR_GAIN = 0.8 scales the throttle the service computes for 1: set JS_THR_GAIN = 1"
    )
    both = gain(JS_GAIN_DEFAULT=0.5, JS_THR_GAIN=2.0)
    assert "pilot gain of 0.5" in both and "; JS_THR_GAIN = 2" in both and "\n" not in both
    assert gain(JS_GAIN_STEPS=math.nan) == "fail: JS_GAIN_STEPS = nan from the vehicle: not a number"
    assert gain(JS_THR_GAIN=math.inf).startswith("fail: JS_THR_GAIN = inf")
    pre = Preflight(HEAVY)  # a NaN PARAM_VALUE is a failing check, never an exception in the loop
    for name, value in {**JOYSTICK_DEFAULTS, "JS_GAIN_STEPS": math.nan}.items():
        pre.param(name, value)
    pre.tick(1.0, streaming=True)
    assert "pilot_gain: JS_GAIN_STEPS = nan from the vehicle: not a number" in pre.problems(1.0)
    missing = _by_name(HEAVY, Observations())["pilot_gain"]
    assert (
        missing.line
        == "no JS_GAIN_DEFAULT, JS_GAIN_MIN, JS_GAIN_MAX, JS_GAIN_STEPS, JS_THR_GAIN from the vehicle yet"
    )


def test_frame_is_skipped_for_a_profile_without_one_and_origin_needed_only_for_latitudes() -> None:
    from dataclasses import replace

    infante = Expectations(profile="infante", frame=None, mission="paper-circle")
    no_origin = replace(HEALTHY, origin=None, frame=None)
    checks = _by_name(infante, no_origin)
    assert checks["frame"].status is CheckStatus.SKIPPED and "not checked" in checks["frame"].line
    assert checks["pilot_gain"].status is CheckStatus.SKIPPED  # linear commands: the gain is not assumed
    assert checks["origin"].status is CheckStatus.OK and "not needed" in checks["origin"].line
    plan = replace(infante, needs_origin=True, mission="survey.plan")
    assert _by_name(plan, no_origin)["origin"].status is CheckStatus.FAIL


def test_a_slow_or_stale_position_stream_fails() -> None:
    from dataclasses import replace

    slow = tuple((10.0 + 0.2 * i, 3.0 + 0.2 * i) for i in range(9))
    assert "every 0.200 s" in _by_name(HEAVY, replace(HEALTHY, positions=slow))["position_stream"].line
    stale = _by_name(HEAVY, HEALTHY, now=NOW + 10.0)["position_stream"]
    assert stale.status is CheckStatus.FAIL and "ATTITUDE arrives" in stale.line


def test_signing_configured_passes_once_the_vehicles_frames_get_through() -> None:
    from dataclasses import replace

    signed = replace(HEAVY, signing=True)
    assert _by_name(signed, replace(HEALTHY, frames_arrived=False))["signing"].status is CheckStatus.FAIL
    assert _by_name(signed, HEALTHY)["signing"].status is CheckStatus.OK


@pytest.mark.parametrize(
    ("flags", "usable"),
    [
        (GOOD_EKF, True),
        (EKF_ATTITUDE | EKF_POS_HORIZ_REL, True),  # a DVL alone: relative, enough for LOCAL_POSITION_NED
        (EKF_ATTITUDE | EKF_POS_VERT_ABS, False),
        (GOOD_EKF | EKF_CONST_POS_MODE, False),
    ],
)
def test_usable_position_flags(flags: int, usable: bool) -> None:
    assert usable_position(flags) is usable


def test_a_vehicle_without_position_is_named_within_5_s_and_again_every_10_s() -> None:
    pre = Preflight(HEAVY)
    pre.heartbeat(MAV_TYPE_SUBMARINE)
    assert pre.tick(0.0, streaming=False) == []
    first = pre.tick(100.0, streaming=True)  # the streams asked for now
    asks = [a for a in first if isinstance(a, SendCommand | RequestParams)]
    assert {a.name for a in asks if isinstance(a, SendCommand)} == {"stream_ekf", "ekf_status", "origin"}
    assert any(isinstance(a, RequestParams) and a.names == ("FRAME_CONFIG",) for a in asks)
    said: list[tuple[float, Emit]] = []
    t = 100.0
    while t < 125.0:
        t = round(t + 0.1, 3)
        pre.attitude(t)
        said += [(t, a) for a in pre.tick(t, streaming=True) if isinstance(a, Emit)]
    no_position = [(at, e) for at, e in said if e.name == "no_position"]
    assert 100.0 < no_position[0][0] <= 105.0
    text = no_position[0][1].message
    assert "ATTITUDE arrives" in text and "docs/preflight.md" in text
    gaps = [b[0] - a[0] for a, b in itertools.pairwise(no_position)]
    assert gaps and all(abs(g - 10.0) < 0.2 for g in gaps)
    preflights = [e for _, e in said if e.name == "preflight"]
    assert len(preflights) == 1 and preflights[0].fields["position_stream"]["status"] == "fail"
    assert pre.problems(t) and any(p.startswith("position_stream") for p in pre.problems(t))


def test_the_preflight_event_comes_once_streams_flow_and_again_when_a_result_changes() -> None:
    pre = Preflight(HEAVY)
    pre.heartbeat(MAV_TYPE_SUBMARINE)
    pre.param("FRAME_CONFIG", 2.0)
    for name, value in {**JOYSTICK_DEFAULTS, "JS_GAIN_DEFAULT": 1.0}.items():
        pre.param(name, value)
    pre.mission_extent(40.0)
    pre.origin(56.15, 10.22)
    events = []
    for i in range(80):
        t = 1.0 + 0.05 * i
        pre.position(t, 0.05 * i)
        pre.attitude(t)
        if i == 60:
            pre.ekf(GOOD_EKF)
        events += [a for a in pre.tick(t, streaming=True) if isinstance(a, Emit) and a.name == "preflight"]
    assert len(events) == 2
    assert events[0].level == "warn" and events[0].fields["ekf"]["status"] == "fail"
    assert events[1].level == "info" and pre.problems(1.0 + 0.05 * 79) == ()


def test_the_supervisor_owns_the_preflight_and_asks_frame_config_with_the_sysid_params() -> None:
    sup = Supervisor(SupervisorConfig(255, False, 0.05, 0.5, 30.0, None, preflight=HEAVY), 0.0)
    sup.on_heartbeat(0.1, False, 19, MAV_TYPE_SUBMARINE)
    asked = [a for a in sup.tick(0.2) if isinstance(a, RequestParams)]
    assert asked and "FRAME_CONFIG" in asked[0].names and "SYSID_MYGCS" in asked[0].names
    sup.on_param(0.3, "FRAME_CONFIG", 1.0)
    assert any("FRAME_CONFIG = 1" in p for p in sup.preflight_problems(0.4))


def test_a_mission_extent_and_the_shipped_profiles_frames() -> None:
    from auv_npc.service.mission.named import CircleMission

    circle = CircleMission()
    assert 0.0 < reference_extent(circle.sample, circle.end_time) < 100.0
    assert load_profile("bluerov2-heavy").frame_config == 2  # Vectored_6DOF
    assert load_profile("infante").frame_config is None
