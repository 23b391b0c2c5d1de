import random

import pytest

from auv_npc.vehicles.profile import load_profile
from auv_npc.vehicles.thrust_chain import ThrustChain
from auv_npc.vehicles.thrust_curve import ThrustCurve

CHAIN = load_profile("bluerov2-heavy").thrust_chain()


def _planar(sticks: tuple[int, int, int]) -> tuple[float, float, float]:
    w = CHAIN.wrench((sticks[0], sticks[1], 500, sticks[2]))
    return w[:3]


def test_each_axis_pushes_its_own_way_and_reverse_is_weaker_per_thruster() -> None:
    assert CHAIN is not None
    surge = CHAIN.wrench((1000, 0, 500, 0))
    assert surge[0] == pytest.approx(2 * (30.6 + 23.9) / 2**0.5) and surge[1:] == pytest.approx((0, 0, 0))
    assert CHAIN.wrench((0, 0, 500, 1000))[2] == pytest.approx((0.156 + 0.111) / 2**0.5 * 2 * (30.6 + 23.9))
    assert CHAIN.wrench((0, 0, 1000, 0))[3] < 0  # z above 500 climbs: force up (negative down)
    assert CHAIN.wrench((0, 0, 500, 0)) == (0.0, 0.0, 0.0, 0.0)


def test_the_inverse_gives_the_wrench_within_reach() -> None:
    rng = random.Random(3)
    worst = 0.0
    for _ in range(300):
        want = (rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-5, 5))
        if not CHAIN._fits(CHAIN._solve(want)):
            continue
        got = _planar(CHAIN.planar_sticks(want))
        worst = max(worst, *(abs(g - w) for g, w in zip(got, want, strict=True)))
    assert worst < 0.25  # the sticks' and the PWM's whole microseconds (0.18 N measured)


def test_a_small_command_jumps_the_deadband() -> None:
    got = _planar(CHAIN.planar_sticks((0.0, 0.0, 0.05)))
    assert got[2] == pytest.approx(0.05, abs=0.01)


def test_beyond_reach_the_yaw_is_kept_and_the_translation_shortened() -> None:
    got = _planar(CHAIN.planar_sticks((86.0, 86.0, 1.2)))
    assert got[2] == pytest.approx(1.2, rel=0.05)
    assert got[0] == pytest.approx(got[1], rel=0.05) and 25 < got[0] < 40


def test_the_heave_stick_inverts_the_vertical_thrusters() -> None:
    z = CHAIN.throttle_stick(-40.0)
    assert z > 500 and CHAIN.wrench((0, 0, z, 0))[3] == pytest.approx(-40.0, rel=0.02)


def test_an_unknown_frame_or_gain_is_refused() -> None:
    curve = ThrustCurve(30.0, 20.0, 25.0)
    with pytest.raises(ValueError, match="no mixer"):
        ThrustChain("bluerov1", curve, 1.0)
    with pytest.raises(ValueError, match="pilot gain"):
        ThrustChain("vectored", curve, 0.0)


def test_at_ardusubs_shipped_gain_the_translation_keeps_its_direction() -> None:
    import dataclasses

    half = dataclasses.replace(CHAIN, pilot_gain=0.5)
    x, y, r = half.planar_sticks((60.0, 10.0, 0.0))
    got = half.wrench((x, y, 500, r))
    assert max(abs(x), abs(y), abs(r)) <= 1000 and got[1] / got[0] == pytest.approx(10.0 / 60.0, rel=0.05)
    assert half.throttle_stick(0.0) == 500 and CHAIN.throttle_stick(0.0) == 500


def test_a_huge_or_non_finite_wrench() -> None:
    assert _planar(CHAIN.planar_sticks((1e6, 0.0, 0.0)))[0] == pytest.approx(
        CHAIN.wrench((1000, 0, 500, 0))[0], rel=0.02
    )
    with pytest.raises(ValueError, match="not finite"):
        CHAIN.planar_sticks((float("nan"), 0.0, 0.0))
    with pytest.raises(ValueError, match="not finite"):
        CHAIN.throttle_stick(float("inf"))
