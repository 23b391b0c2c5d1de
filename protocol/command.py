"""Wrench <-> MANUAL_CONTROL, the ArduSub command profile.

x = surge, y = sway, r = yaw, each the wrench component over the configured full-scale for that axis,
scaled to [-1000, 1000]; z = 500 is neutral heave (ArduSub's throttle is 0..1000).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

AXIS_FULL_SCALE = 1000
Z_NEUTRAL = 500


@dataclass(frozen=True, slots=True)
class ManualControl:
    x: int
    y: int
    z: int
    r: int

    @property
    def is_neutral(self) -> bool:
        return self.x == 0 and self.y == 0 and self.r == 0 and self.z == Z_NEUTRAL


NEUTRAL = ManualControl(0, 0, Z_NEUTRAL, 0)


def _axis(value: float, full_scale: float) -> int:
    if not math.isfinite(value):
        raise ValueError(f"wrench component {value} is not finite")
    scaled = round(value / full_scale * AXIS_FULL_SCALE)
    return max(-AXIS_FULL_SCALE, min(AXIS_FULL_SCALE, scaled))


def wrench_to_manual_control(
    wrench: tuple[float, float, float], full_scale: tuple[float, float, float]
) -> ManualControl:
    """Quantise (X, Y, N) to MANUAL_CONTROL; anything beyond full scale is clipped to +-1000."""
    return ManualControl(
        x=_axis(wrench[0], full_scale[0]),
        y=_axis(wrench[1], full_scale[1]),
        z=Z_NEUTRAL,
        r=_axis(wrench[2], full_scale[2]),
    )


def manual_control_to_wrench(
    mc: ManualControl, full_scale: tuple[float, float, float]
) -> tuple[float, float, float]:
    """What the vehicle does with a MANUAL_CONTROL: the inverse of wrench_to_manual_control."""
    return (
        mc.x / AXIS_FULL_SCALE * full_scale[0],
        mc.y / AXIS_FULL_SCALE * full_scale[1],
        mc.r / AXIS_FULL_SCALE * full_scale[2],
    )


def as_sent(
    wrench: tuple[float, float, float], full_scale: tuple[float, float, float]
) -> tuple[float, float, float]:
    """The wrench the vehicle will actually get for `wrench`: quantised and clipped by MANUAL_CONTROL."""
    return manual_control_to_wrench(wrench_to_manual_control(wrench, full_scale), full_scale)


DEFAULT_FULL_SCALE: tuple[float, float, float] = (2000.0, 2000.0, 2000.0)  # N, N, N m at +-1000
