"""ArduSub in MANUAL mode, from MANUAL_CONTROL to each motor's PWM, for the vectored frames. Pure.

Facts from ArduSub's source (this is a re-statement, not a port):
- joystick.cpp: each stick becomes an RC channel, x, y, r as 1500 + 0.4 gain x us and z as
  1500 - 400 gain + 0.8 gain z us (gain: the pilot gain, JS_GAIN_DEFAULT), whole microseconds; MANUAL mode
  reads each channel as (pwm - 1500) / 400, so the mode's inputs are steps of 1/400 and at most +-gain;
- AP_Motors6DOF: per-motor factors for yaw, forward, lateral and throttle (the frame's table below); on
  `vectored_6dof` (BlueROV2 Heavy) the horizontal motors' yaw + forward + lateral mix is divided by its
  largest |value| when that exceeds 1 (its direction kept), the vertical motors' mix likewise; on
  `vectored` (BlueROV2) each motor is clipped on its own, and the rear thrusters' forward share is limited
  to 1 - MOT_FV_CPLNG_K |throttle| (forward-vertical coupling, K = 1 by default);
- a motor's output o in [-1, 1] is sent as 1500 + 400 o us, whole microseconds;
- init_joystick: the pilot gain at boot is JS_GAIN_DEFAULT held within [JS_GAIN_MIN, JS_GAIN_MAX] when it
  lies within them (to 0.01) or JS_GAIN_STEPS is 1, else the step below their middle; then within
  [0.1, 1]. The throttle's scale is also times JS_THR_GAIN.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from auv_npc.vehicles.thrust_curve import PWM_HALF_RANGE_US, PWM_NEUTRAL_US

Inputs = tuple[float, float, float, float]  # forward, lateral, yaw, throttle (climb positive), each +-1


@dataclass(frozen=True)
class MotorFactors:
    yaw: float
    forward: float
    lateral: float
    throttle: float


_HORIZONTAL = (  # motors 1-4: front-right, front-left, rear-right, rear-left (AP_Motors6DOF)
    MotorFactors(1.0, -1.0, 1.0, 0.0),
    MotorFactors(-1.0, -1.0, -1.0, 0.0),
    MotorFactors(-1.0, 1.0, 1.0, 0.0),
    MotorFactors(1.0, 1.0, -1.0, 0.0),
)
_VERTICAL = MotorFactors(0.0, 0.0, 0.0, -1.0)
FRAMES: dict[str, tuple[MotorFactors, ...]] = {
    "vectored": _HORIZONTAL + (_VERTICAL,) * 2,
    "vectored_6dof": _HORIZONTAL + (_VERTICAL,) * 4,
}
# Which horizontal motors are "rear" for a forward (+1) or backward (-1) command: AP_Motors6DOF's
# forward_coupling_direction, the ones whose forward share the coupling limit caps.
_COUPLING_DIRECTION = (-1.0, -1.0, 1.0, 1.0)


# ArduSub's joystick parameters and their defaults (ardupilot.org/sub/docs/parameters.html, JS_*)
JOYSTICK_DEFAULTS = {
    "JS_GAIN_DEFAULT": 0.5,
    "JS_GAIN_MIN": 0.25,
    "JS_GAIN_MAX": 1.0,
    "JS_GAIN_STEPS": 4.0,
    "JS_THR_GAIN": 1.0,
}


def boot_gain(params: Mapping[str, float]) -> float:
    """The pilot gain ArduSub starts with, from its joystick parameters (init_joystick); ValueError for a
    value that is not a number."""
    values = [params[name] for name in ("JS_GAIN_DEFAULT", "JS_GAIN_MIN", "JS_GAIN_MAX", "JS_GAIN_STEPS")]
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"joystick parameters must be numbers, got {values}")
    default, low, high = values[:3]
    steps = max(int(values[3]), 1)  # ArduSub sets JS_GAIN_STEPS below 1 to 1 first
    if steps == 1 or low - 0.01 < default < high + 0.01:
        gain = _constrain(default, low, high)
    else:
        gain = low + (steps // 2 - 1) * (high - low) / (steps - 1)
    return _constrain(gain, 0.1, 1.0)


def gain_bounds(params: Mapping[str, float]) -> tuple[float, float, int]:
    """JS_GAIN_MIN, JS_GAIN_MAX and JS_GAIN_STEPS as ArduSub holds them before a gain button acts (and
    saves them so): min in [0.1, 0.8], max in [min, 1], steps in [1, 10]."""
    low = _constrain(params["JS_GAIN_MIN"], 0.10, 0.80)
    high = _constrain(params["JS_GAIN_MAX"], low, 1.0)
    return low, high, min(max(int(params["JS_GAIN_STEPS"]), 1), 10)


def stepped_gain(gain: float, step: int, params: Mapping[str, float]) -> float:
    """ArduSub's gain_inc (+1) and gain_dec (-1) from `gain`: one step of (max - min) / (steps - 1) within
    the bounds; with one step, JS_GAIN_DEFAULT within them."""
    low, high, steps = gain_bounds(params)
    if steps == 1:
        return _constrain(params["JS_GAIN_DEFAULT"], low, high)
    return _constrain(gain + step * (high - low) / (steps - 1), low, high)


def button_gains(params: Mapping[str, float]) -> tuple[float, ...]:
    """Every gain the joystick's buttons can leave, sorted: gain_inc and gain_dec step from the gain in use
    (the boot gain, or gain_toggle's 0.5 or 1), held within the bounds, so each of those and its steps
    either way up to the bounds; with one step, JS_GAIN_DEFAULT within them."""
    low, high, steps = gain_bounds(params)
    starts = {boot_gain(params), 0.5, 1.0, low, high}
    if steps == 1:
        return tuple(sorted(starts | {stepped_gain(low, 1, params)}))
    step, reached = (high - low) / (steps - 1), set(starts)
    for start in starts:
        for sign in (1, -1):
            for k in range(1, steps):
                gain = start + sign * k * step
                if not low <= gain <= high:
                    break
                reached.add(gain)
    return tuple(sorted(reached))


def button_gain(said: float, params: Mapping[str, float]) -> float | None:
    """The gain the buttons can have left that a whole-percent report of `said` names, None if none (the
    vehicle's float32 arithmetic may round a half percent either way: hence the 1e-6)."""
    nearest = min(button_gains(params), key=lambda g: abs(g - said))
    return nearest if abs(nearest - said) <= 0.005 + 1e-6 else None


def _constrain(value: float, low: float, high: float) -> float:
    """ArduPilot's constrain_float: the low bound is tested first (it wins where low > high)."""
    return low if value < low else high if value > high else value


def stick_inputs(x: int, y: int, z: int, r: int, gain: float, throttle_gain: float = 1.0) -> Inputs:
    """MANUAL_CONTROL's axes as MANUAL mode reads them: through whole-microsecond RC channels."""
    rpy_scale = 0.4 * gain
    throttle_scale = 0.8 * gain * throttle_gain

    def channel(pwm: float) -> float:
        us = min(max(int(pwm), 1100), 1900)  # int16 truncation, as the C assignment does
        return (us - PWM_NEUTRAL_US) / PWM_HALF_RANGE_US

    return (
        channel(PWM_NEUTRAL_US + rpy_scale * x),
        channel(PWM_NEUTRAL_US + rpy_scale * y),
        channel(PWM_NEUTRAL_US + rpy_scale * r),
        channel(PWM_NEUTRAL_US - 500 * throttle_scale + throttle_scale * z),
    )


def motor_outputs(frame: str, inputs: Inputs, coupling_k: float = 1.0) -> tuple[float, ...]:
    """Each motor's output in [-1, 1] for the mode's inputs."""
    forward, lateral, yaw, throttle = inputs
    motors = FRAMES[frame]
    if frame == "vectored_6dof":
        yfl = [yaw * m.yaw + forward * m.forward + lateral * m.lateral for m in motors]
        rpt = [throttle * m.throttle for m in motors]
        yfl_max = max(1.0, *(abs(v) for v in yfl))
        rpt_max = max(1.0, *(abs(v) for v in rpt))
        return tuple(_clip(a / rpt_max + b / yfl_max) for a, b in zip(rpt, yfl, strict=True))
    limit = max(0.0, 1.0 - coupling_k * abs(throttle))
    out = []
    for i, m in enumerate(motors):
        share = forward
        direction = _COUPLING_DIRECTION[i] if i < len(_COUPLING_DIRECTION) else 0.0
        if forward != 0.0 and direction != 0.0 and (forward < 0) == (direction < 0):
            share = min(max(forward, -limit), limit)
        out.append(_clip(yaw * m.yaw + throttle * m.throttle + share * m.forward + lateral * m.lateral))
    return tuple(out)


def output_pwm(output: float) -> int:
    """The pulse a motor output is sent as (whole microseconds, truncated as ArduSub's int16)."""
    return int(PWM_NEUTRAL_US + PWM_HALF_RANGE_US * output)


def _clip(v: float) -> float:
    if not math.isfinite(v):
        raise ValueError(f"motor output {v} is not finite")
    return min(max(v, -1.0), 1.0)
