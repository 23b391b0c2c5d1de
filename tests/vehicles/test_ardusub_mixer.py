import pytest

from auv_npc.vehicles.ardusub_mixer import motor_outputs, output_pwm, stick_inputs


def test_sticks_become_whole_microsecond_channels_scaled_by_the_gain() -> None:
    assert stick_inputs(1000, -1000, 1000, 0, 1.0) == (1.0, -1.0, 0.0, 1.0)
    assert stick_inputs(1000, 0, 500, 0, 0.5) == (0.5, 0.0, 0.0, 0.0)
    # 0.4 x 3 = 1.2 us is truncated to 1 us
    assert stick_inputs(3, 0, 500, 0, 1.0)[0] == 1 / 400


def test_heavy_normalises_the_horizontal_mix_keeping_its_direction() -> None:
    out = motor_outputs("vectored_6dof", (1.0, 1.0, 0.0, 0.0))
    assert out[:4] == (0.0, -1.0, 1.0, 0.0)  # forward + lateral = 2 on two motors: halved
    assert out[4:] == (0.0,) * 4
    assert motor_outputs("vectored_6dof", (0.0, 0.0, 0.0, 0.5))[4:] == (-0.5,) * 4


def test_bluerov2_clips_each_motor_and_limits_the_rear_share_when_climbing() -> None:
    out = motor_outputs("vectored", (1.0, 0.5, 0.5, 0.0))
    assert out[:4] == (0.0, -1.0, 1.0, 1.0)  # motors 2 and 3 ask -2 and 2: each clipped alone
    coupled = motor_outputs("vectored", (1.0, 0.0, 0.0, 0.5))
    assert coupled[:2] == (-1.0, -1.0) and coupled[2:4] == (0.5, 0.5)  # the rear pair, limited to 1 - 0.5


def test_outputs_are_sent_as_whole_microseconds() -> None:
    assert output_pwm(1.0) == 1900 and output_pwm(-1.0) == 1100 and output_pwm(0.0025) == 1501


def test_a_non_finite_mix_is_refused() -> None:
    with pytest.raises(ValueError, match="not finite"):
        motor_outputs("vectored", (float("nan"), 0.0, 0.0, 0.0))
