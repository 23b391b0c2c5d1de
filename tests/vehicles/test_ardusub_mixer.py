import math

import pytest

from auv_npc.vehicles.ardusub_mixer import (
    JOYSTICK_DEFAULTS,
    boot_gain,
    motor_outputs,
    output_pwm,
    stick_inputs,
)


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


def test_the_gain_ardusub_boots_with_and_the_throttle_gain() -> None:
    params = dict(JOYSTICK_DEFAULTS)
    assert boot_gain(params) == 0.5  # ArduSub ships JS_GAIN_DEFAULT 0.5
    assert boot_gain({**params, "JS_GAIN_DEFAULT": 0.1}) == pytest.approx(0.5)  # below MIN: the middle step
    assert boot_gain({**params, "JS_GAIN_DEFAULT": 0.245}) == 0.25  # within 0.01 of MIN: held at it
    assert boot_gain({**params, "JS_GAIN_DEFAULT": 0.1, "JS_GAIN_STEPS": 1.0}) == 0.25
    assert boot_gain({**params, "JS_GAIN_MIN": 0.0, "JS_GAIN_DEFAULT": 0.05}) == 0.1  # never under 0.1
    # ArduSub's edge cases: fewer than one step is one; a low bound above the high one wins (constrain_float)
    assert boot_gain({**params, "JS_GAIN_STEPS": 0.0, "JS_GAIN_MIN": 0.6, "JS_GAIN_DEFAULT": 0.05}) == 0.6
    crossed = {**params, "JS_GAIN_MIN": 0.8, "JS_GAIN_MAX": 0.5, "JS_GAIN_DEFAULT": 0.6, "JS_GAIN_STEPS": 1.0}
    assert boot_gain(crossed) == 0.8
    with pytest.raises(ValueError, match="must be numbers"):
        boot_gain({**params, "JS_GAIN_STEPS": math.nan})
    full = stick_inputs(0, 0, 1000, 0, 1.0)
    assert stick_inputs(0, 0, 1000, 0, 1.0, throttle_gain=0.5)[3] == pytest.approx(full[3] / 2)


def test_the_gains_the_buttons_can_leave_and_the_one_a_rounded_report_names() -> None:
    from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS, button_gain, button_gains, stepped_gain

    params = dict(JOYSTICK_DEFAULTS)  # 0.25 to 1 in 4 steps
    assert button_gains(params)[:4] == (0.25, 0.5, 0.75, 1.0)
    assert stepped_gain(1.0, 1, params) == 1.0 and stepped_gain(0.25, -1, params) == 0.25  # held in bounds
    assert button_gain(0.75, params) == 0.75 and button_gain(0.6, params) is None
    odd = {**params, "JS_GAIN_MIN": 0.05, "JS_GAIN_MAX": 2.0}  # held to [0.1, 1] as ArduSub holds them
    assert button_gains(odd)[0] == 0.1 and button_gains(odd)[-1] == 1.0
    assert button_gains({**params, "JS_GAIN_DEFAULT": 0.6}) == (0.25, 0.35, 0.5, 0.6, 0.75, 0.85, 1.0)
    sevenths = {**params, "JS_GAIN_MIN": 0.1, "JS_GAIN_MAX": 0.85, "JS_GAIN_STEPS": 7.0}
    assert button_gain(0.22, sevenths) == pytest.approx(0.225)  # its float32 0.2249999 prints "22%"
