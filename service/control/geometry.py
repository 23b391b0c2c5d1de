"""Planar rotation and heading arithmetic, eq. (2)."""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def rotation(psi: float) -> np.ndarray:
    """R(psi) of eq. (2): body -> earth (NED) in the horizontal plane."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def body_to_earth(psi: float, u: float, v: float, r: float) -> tuple[float, float, float]:
    """R(psi) nu, eq. (3): earth-frame velocity xi2 from body velocity nu."""
    c, s = math.cos(psi), math.sin(psi)
    return c * u - s * v, s * u + c * v, r


def earth_to_body(psi: float, a: float, b: float, c3: float) -> tuple[float, float, float]:
    """R(psi)^T applied to an earth-frame 3-vector."""
    c, s = math.cos(psi), math.sin(psi)
    return c * a + s * b, -s * a + c * b, c3


def wrap_angle(angle: float) -> float:
    """Wrap to (-pi, pi]; +pi stays +pi and -pi maps to +pi."""
    return -((-angle + math.pi) % TWO_PI - math.pi)


def unwrap_heading(previous: float | None, wrapped: float) -> float:
    """Continuous heading nearest `previous` that equals `wrapped` modulo 2 pi.

    The paper's heading is continuous (psi_d grows without bound) while MAVLink yaw is wrapped, so the
    protocol edge turns each new wrapped yaw into a continuous one with this.
    """
    if previous is None:
        return wrap_angle(wrapped)
    return previous + wrap_angle(wrapped - previous)
