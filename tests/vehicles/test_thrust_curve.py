import itertools

import pytest

from auv_npc.vehicles.thrust_curve import ThrustCurve, shape

CURVE = ThrustCurve(forward_max=30.6, reverse_max=23.9, deadband_us=25.0)


def test_no_thrust_within_the_deadband() -> None:
    assert CURVE.thrust(1500) == 0.0
    assert CURVE.thrust(1525) == 0.0 and CURVE.thrust(1475) == 0.0
    assert CURVE.thrust(1527) > 0.0 and CURVE.thrust(1473) < 0.0


def test_reverse_is_weaker_and_full_output_gives_the_maxima() -> None:
    assert CURVE.thrust(1900) == pytest.approx(30.6)
    assert CURVE.thrust(1100) == pytest.approx(-23.9)
    assert abs(CURVE.thrust(1700)) > abs(CURVE.thrust(1300))


def test_thrust_never_falls_as_the_command_grows() -> None:
    values = [CURVE.thrust(pwm) for pwm in range(1100, 1901)]
    assert all(b >= a for a, b in itertools.pairwise(values))
    assert shape(1.0) == 1.0 and shape(0.0) == 0.0


@pytest.mark.parametrize("thrust", [0.3, 2.0, 10.0, 25.0, -0.3, -5.0, -20.0])
def test_output_for_inverts_the_curve_past_the_deadband(thrust: float) -> None:
    out = CURVE.output_for(thrust)
    assert abs(out) > CURVE.deadband
    assert CURVE.thrust_of_output(out) == pytest.approx(thrust, rel=2e-3)


def test_beyond_the_maxima_the_output_is_full_unless_extended() -> None:
    assert CURVE.output_for(100.0) == pytest.approx(1.0)
    assert CURVE.output_for(-100.0) == pytest.approx(-1.0)
    extended = CURVE.output_for(40.0, extend=True)
    assert extended > 1.0 and CURVE.thrust_of_output(extended, extend=True) == pytest.approx(40.0)


def test_a_bad_curve_is_refused() -> None:
    with pytest.raises(ValueError, match="deadband"):
        ThrustCurve(30.0, 20.0, 400.0)
    with pytest.raises(ValueError, match="positive"):
        ThrustCurve(0.0, 20.0, 25.0)
