"""The depth hold on the SITL's heave model: holds with a net weight it does not know, despite the delay."""

from __future__ import annotations

import dataclasses
import math

import pytest

from auv_npc.service.flight.depth_hold import DepthHold
from auv_npc.service.flight.pilot_gain import depth_reach
from auv_npc.service.mission import DepthSample
from auv_npc.service.mission.depth import build_depth
from auv_npc.sitl.heave import HeaveParams, heave_state, rk4_heave
from auv_npc.vehicles.profile import load_profile

PERIOD, DELAY = 0.05, 0.5


def _fly(weight_truth: float, target: float, seconds: float, start: float = 5.0) -> list[float]:
    profile = load_profile("bluerov2-heavy")
    m = profile.heave_model()
    hold = DepthHold(m, profile.thrusters.z, DELAY, PERIOD)
    plant = HeaveParams(
        m.inertia, m.z_w, m.z_ww, weight_truth, profile.thrusters.z, profile.thrusters.time_constant
    )
    s = heave_state(start)
    in_flight = [0.0] * round(DELAY / PERIOD)
    depths = []
    ref = DepthSample(target, 0.0, 0.0)
    for k in range(round(seconds / PERIOD)):
        in_flight.append(hold.command(k * PERIOD, s[0], s[1], ref, ref))
        force = in_flight.pop(0)
        for _ in range(5):
            s = rk4_heave(plant, s, force, PERIOD / 5)
        depths.append(s[0])
    return depths


# the profile's, heavier, buoyant; and 8 N off the profile's either way (a payload, a float), whose PD error
# (0.82 m) lay beyond the band the weight was once learnt in only, and stayed there
@pytest.mark.parametrize("weight", [0.982, 3.0, -2.0, 0.982 + 8.0, 0.982 - 8.0])
@pytest.mark.parametrize("start", [5.0, 0.0])  # from below the aim, and from the surface
def test_it_goes_to_the_depth_and_holds_it_whatever_the_vehicle_weighs(weight: float, start: float) -> None:
    depths = _fly(weight, 2.0, 120.0, start)
    settled = depths[round(60 / PERIOD) :]
    rms = math.sqrt(sum((d - 2.0) ** 2 for d in settled) / len(settled))
    assert rms < 0.05, rms
    assert max(depths) < 5.5  # no plunge on the way


def test_a_vehicle_held_where_it_cannot_go_winds_no_weight_up() -> None:
    profile = load_profile("bluerov2-heavy")
    base, aim = profile.heave_model().buoyancy_offset, DepthSample(2.0, 0.0, 0.0)

    def held(depth: float) -> DepthHold:
        hold = DepthHold(profile.heave_model(), profile.thrusters.z, DELAY, PERIOD)
        for k in range(round(600 / PERIOD)):  # ten minutes held still at `depth`
            hold.command(k * PERIOD, depth, 0.0, aim, aim)
        return hold

    assert held(0.0).weight == base  # at the surface (a held throttle, too buoyant): nothing learnt
    snagged = held(4.5)  # 2.5 m below the aim, snagged
    assert snagged.weight == base + snagged.gains.weight_span  # no further than the span
    assert held(10.0).weight < base + 1.0  # 8 m below: the command is at the thrust limit, nothing learnt


def test_a_non_finite_depth_is_refused() -> None:
    profile = load_profile("bluerov2-heavy")
    hold = DepthHold(profile.heave_model(), profile.thrusters.z, DELAY, PERIOD)
    with pytest.raises(ValueError, match="non-finite"):
        hold.command(0.0, math.nan, 0.0, DepthSample(2.0, 0, 0), DepthSample(2.0, 0, 0))


def _climb_lag(gain: float) -> float:
    """RMS (m) behind the mission's 5 -> 2 m climb, the thrust the chain gives at `gain` flown."""
    profile = load_profile("bluerov2-heavy")
    m, limits = profile.heave_model(), profile.planning
    chain = dataclasses.replace(profile.thrust_chain(), pilot_gain=gain)
    plan = build_depth(5.0, [2.0], [0.0], limits.max_depth_rate, limits.max_accel, limits.max_jerk)
    hold = DepthHold(m, profile.thrusters.z, DELAY, PERIOD)
    plant = HeaveParams(m.inertia, m.z_w, m.z_ww, m.buoyancy_offset, None, profile.thrusters.time_constant)
    s, in_flight, squares = heave_state(5.0), [0.0] * round(DELAY / PERIOD), 0.0
    steps = round(60.0 / PERIOD)
    for k in range(steps):
        asked = hold.command(k * PERIOD, s[0], s[1], plan.at(k * PERIOD), plan.at(k * PERIOD + DELAY))
        in_flight.append(chain.wrench((0, 0, chain.throttle_stick(asked), 0))[3])
        force = in_flight.pop(0)
        for _ in range(5):
            s = rk4_heave(plant, s, force, PERIOD / 5)
        squares += (s[0] - plan.at((k + 1) * PERIOD).z) ** 2
    return math.sqrt(squares / steps)


def test_at_a_quarter_pilot_gain_the_climb_lags_the_plan_as_the_gain_event_says() -> None:
    half, quarter = _climb_lag(0.5), _climb_lag(0.25)
    assert half < 0.01, half
    assert quarter > 10 * half, (quarter, half)
    profile = load_profile("bluerov2-heavy")
    for gain, warned in ((0.5, False), (0.25, True)):  # the event's test: 15.2 N to climb at 0.2 m/s
        chain = dataclasses.replace(profile.thrust_chain(), pilot_gain=gain)
        climb, dive = -chain.wrench((0, 0, 1000, 0))[3], chain.wrench((0, 0, 0, 0))[3]
        assert bool(depth_reach(profile, climb, dive)) is warned
