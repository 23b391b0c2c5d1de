"""The earth-frame model xi2_dot = f(xi) + R(psi) M^-1 tau_bar, eq. (4)-(5), and its RK4 rollout.

Written in plain floats: a rollout is d / ts RK4 steps of a 6-state, far below the size where numpy's per-call
overhead pays for itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

# acceleration(x, y, psi, vx, vy, vpsi, X, Y, N) -> earth-frame xi2_dot; X, Y, N is tau_bar (body frame).
Acceleration = Callable[
    [float, float, float, float, float, float, float, float, float], tuple[float, float, float]
]
Xi = tuple[float, float, float, float, float, float]


def nn_acceleration(
    weights: np.ndarray | Sequence[Sequence[float]],
    sigmoid_gain: float,
    inertia: tuple[float, float, float],
    linear: tuple[float, float] | None = None,
    offset: tuple[float, float, float] | None = None,
) -> Acceleration:
    """The identifier's model of eq. (9): [A1 xi1 + A2 xi2 +] W^T Phi(xi) + R(psi) M^-1 tau_bar [+ offset].

    `linear = (a1, a2)` adds the known Hurwitz part (the `paper` identifier, whose NN learns f0 = f - A xi);
    `None` is the `series_parallel` reading, whose NN learns f itself. `offset` is a constant added to the
    acceleration: the series-parallel identifier's `-(A1 y + A2 y_dot)` on the measurement. The weights are
    copied: the returned function is a snapshot, safe to use while the identifier goes on learning.
    """
    return with_terms(nn_drift_and_input(weights, sigmoid_gain, inertia), linear, offset)


def with_terms(
    base: Acceleration, linear: tuple[float, float] | None, offset: tuple[float, float, float] | None
) -> Acceleration:
    """base + A1 xi1 + A2 xi2 + offset; `base` itself where there is nothing to add (the hot path)."""
    if linear is None and offset is None:
        return base
    a1, a2 = linear if linear is not None else (0.0, 0.0)
    o0, o1, o2 = offset if offset is not None else (0.0, 0.0, 0.0)

    def acceleration(
        x: float, y: float, p: float, vx: float, vy: float, vp: float, X: float, Y: float, N: float
    ) -> tuple[float, float, float]:
        ax, ay, ap = base(x, y, p, vx, vy, vp, X, Y, N)
        return ax + a1 * x + a2 * vx + o0, ay + a1 * y + a2 * vy + o1, ap + a1 * p + a2 * vp + o2

    return acceleration


def nn_drift_and_input(
    weights: np.ndarray | Sequence[Sequence[float]], sigmoid_gain: float, inertia: tuple[float, float, float]
) -> Acceleration:
    """W^T Phi(xi) + R(psi) M^-1 tau_bar with the weights unpacked into locals (the rollout's inner loop).

    Uses the identity 1 / (1 + exp(-a z)) = 0.5 + 0.5 tanh(a z / 2): W^T Phi = b + (W / 2)^T tanh(a xi / 2)
    with b = W^T 1 / 2, exactly the same function at one C call and two fewer float operations a feature.
    """
    rows = weights.tolist() if isinstance(weights, np.ndarray) else weights
    if len(rows) != 6 or any(len(row) != 3 for row in rows):
        raise ValueError("W must be 6 x 3")
    (w00, w01, w02), (w10, w11, w12), (w20, w21, w22), (w30, w31, w32), (w40, w41, w42), (w50, w51, w52) = (
        [0.5 * w for w in row] for row in rows
    )
    b0 = w00 + w10 + w20 + w30 + w40 + w50
    b1 = w01 + w11 + w21 + w31 + w41 + w51
    b2 = w02 + w12 + w22 + w32 + w42 + w52
    k = 0.5 * sigmoid_gain
    im1, im2, im3 = 1.0 / inertia[0], 1.0 / inertia[1], 1.0 / inertia[2]
    tanh, cos, sin = math.tanh, math.cos, math.sin

    def acceleration(
        x: float, y: float, p: float, vx: float, vy: float, vp: float, X: float, Y: float, N: float
    ) -> tuple[float, float, float]:
        t0, t1, t2 = tanh(k * x), tanh(k * y), tanh(k * p)
        t3, t4, t5 = tanh(k * vx), tanh(k * vy), tanh(k * vp)
        c, s = cos(p), sin(p)
        bx, by = X * im1, Y * im2
        return (
            b0 + w00 * t0 + w10 * t1 + w20 * t2 + w30 * t3 + w40 * t4 + w50 * t5 + c * bx - s * by,
            b1 + w01 * t0 + w11 * t1 + w21 * t2 + w31 * t3 + w41 * t4 + w51 * t5 + s * bx + c * by,
            b2 + w02 * t0 + w12 * t1 + w22 * t2 + w32 * t3 + w42 * t4 + w52 * t5 + N * im3,
        )

    return acceleration


def rk4_step(accel: Acceleration, xi: Sequence[float], command: Sequence[float], h: float) -> Xi:
    """One RK4 step of xi1_dot = xi2, xi2_dot = accel(xi, tau_bar) with tau_bar held."""
    return rk4_staged(accel, accel, accel, xi, (command,), (h,))


def rollout(
    accel: Acceleration, xi: Sequence[float], commands: Sequence[Sequence[float]], durations: Sequence[float]
) -> Xi:
    """Integrate the model through a sequence of held commands, one RK4 step per command."""
    return rk4_staged(accel, accel, accel, xi, commands, durations)


def rk4_staged(
    at_start: Acceleration,
    at_mid: Acceleration,
    at_end: Acceleration,
    xi: Sequence[float],
    commands: Sequence[Sequence[float]],
    durations: Sequence[float],
) -> Xi:
    """RK4 steps, one per held command, where the model may change linearly over each step.

    `at_start`, `at_mid`, `at_end` are the model at t, t + h/2 and t + h of a step: the series-parallel
    identifier needs this, its measurement terms move with the vehicle within the step; every other caller
    passes one model three times. The state stays in locals across steps: this loop is the predictor's cost.
    """
    x, y, p, vx, vy, vp = xi
    for (cx, cy, cn), h in zip(commands, durations, strict=True):
        h2 = 0.5 * h
        a1x, a1y, a1p = at_start(x, y, p, vx, vy, vp, cx, cy, cn)
        v2x, v2y, v2p = vx + h2 * a1x, vy + h2 * a1y, vp + h2 * a1p
        a2x, a2y, a2p = at_mid(x + h2 * vx, y + h2 * vy, p + h2 * vp, v2x, v2y, v2p, cx, cy, cn)
        v3x, v3y, v3p = vx + h2 * a2x, vy + h2 * a2y, vp + h2 * a2p
        a3x, a3y, a3p = at_mid(x + h2 * v2x, y + h2 * v2y, p + h2 * v2p, v3x, v3y, v3p, cx, cy, cn)
        v4x, v4y, v4p = vx + h * a3x, vy + h * a3y, vp + h * a3p
        a4x, a4y, a4p = at_end(x + h * v3x, y + h * v3y, p + h * v3p, v4x, v4y, v4p, cx, cy, cn)
        h6 = h / 6.0
        x += h6 * (vx + 2.0 * (v2x + v3x) + v4x)
        y += h6 * (vy + 2.0 * (v2y + v3y) + v4y)
        p += h6 * (vp + 2.0 * (v2p + v3p) + v4p)
        vx += h6 * (a1x + 2.0 * (a2x + a3x) + a4x)
        vy += h6 * (a1y + 2.0 * (a2y + a3y) + a4y)
        vp += h6 * (a1p + 2.0 * (a2p + a3p) + a4p)
    return (x, y, p, vx, vy, vp)
