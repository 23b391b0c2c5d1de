"""The compiled steps of the physics model's learning law (rls.py): one RLS update with its dead-zone, trace
bound and projection; the filters that make the regressors; one interval for every timing hypothesis; the
bank's choice. No state of their own: arrays in, arrays updated in place.
"""

from __future__ import annotations

import math

import numpy as np

from auv_npc.service.control.compiled import compiled
from auv_npc.service.control.physics import N_FEATURES, features
from auv_npc.service.control.timing import wrench_under_each

GAIN = N_FEATURES  # index of g in vartheta
N_PARAMS = N_FEATURES + 1  # the drift features and the input gain
SWITCH_MARGIN = 0.8  # another lag hypothesis takes over when its error score is this much smaller


@compiled
def rls_step(
    vartheta: np.ndarray,
    p: np.ndarray,
    psi: np.ndarray,
    y: np.ndarray,
    forgetting: float,
    trace_max: float,
    dead_zone: float,
    bounds: np.ndarray,
    errors: np.ndarray,
) -> None:  # pragma: no cover - compiled
    """One RLS update per axis, in place; the prediction errors e (before the update) into errors."""
    n = vartheta.shape[1]
    px = np.empty(n)
    keep = 1.0 / forgetting
    for i in range(3):
        th, pi, x = vartheta[i], p[i], psi[i]
        e = y[i]
        for j in range(n):
            e -= th[j] * x[j]
        errors[i] = e
        if abs(e) <= dead_zone:
            continue
        denominator = forgetting
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += pi[j, k] * x[k]
            px[j] = acc  # P psi (= (psi' P)': P is symmetric)
            denominator += x[j] * acc
        trace = 0.0
        inverse = 1.0 / denominator
        for j in range(n):
            kj = px[j] * inverse  # the gain k = P psi / (lambda + psi' P psi)
            th[j] += kj * e
            for k in range(j, n):
                value = (pi[j, k] - kj * px[k]) * keep
                pi[j, k] = value
                pi[k, j] = value
            trace += pi[j, j]
        if trace > trace_max:
            pi *= trace_max / trace
        for j in range(n):
            th[j] = min(max(th[j], bounds[i, j, 0]), bounds[i, j, 1])


@compiled
def filtered_signals(
    filters: np.ndarray,
    slow: np.ndarray,
    nu1: np.ndarray,
    mid: np.ndarray,
    mean: np.ndarray,
    im: np.ndarray,
    a: float,
    b: float,
    h: float,
) -> np.ndarray:  # pragma: no cover - compiled
    """Advance the filters over one interval, in place, and return (y, F phi, F (w / M) per hypothesis): y
    from nu1, the velocity at t1 (rls.advance says which: nu, or nu_r and less the integral of d_hat), phi
    at `mid`, the interval's mean velocity through the water."""
    gain = 1.0 - math.exp(-a * h)
    new = filters.copy()
    for i in range(3):
        new[i] = filters[i] + gain * (nu1[i] - filters[i])
    phi = features(mid[0], mid[1], mid[2])
    for j in range(N_FEATURES):
        new[3 + j] = filters[3 + j] + gain * (phi[j] - filters[3 + j])
    for j in range(mean.shape[0]):
        for i in range(3):
            q = 3 + N_FEATURES + 3 * j + i
            new[q] = filters[q] + gain * (mean[j, i] * im[i] - filters[q])
    signals = new.copy()
    for i in range(3):
        signals[i] = (new[i] - filters[i]) / h  # F(s) s nu: the filtered acceleration, never differenced
    filters[:] = new
    if b > 0.0:
        # s / (s + b) on both sides: what varies slower than b (a current's effect, a slow drift) is left
        # to the disturbance observer instead of biasing the gains it correlates with
        slow += (1.0 - math.exp(-b * h)) * (signals - slow)
        signals = signals - slow
    return signals


@compiled
def advance_bank(
    vartheta: np.ndarray,
    p: np.ndarray,
    filters: np.ndarray,
    slow: np.ndarray,
    wrench: np.ndarray,
    score: np.ndarray,
    timings: np.ndarray,
    im: np.ndarray,
    nu1: np.ndarray,
    mid: np.ndarray,
    active_from: np.ndarray,
    sent: np.ndarray,
    t0: float,
    t1: float,
    settings: np.ndarray,
    bounds: np.ndarray,
) -> np.ndarray:  # pragma: no cover - compiled
    """One interval [t0, t1] of learning for every timing hypothesis, in place; the errors e of each (rows).

    filters = (F nu (3; rls.advance says which nu), F phi (9), F (w / M) (3 per hypothesis)) and slow the same
    for the high-pass;
    settings = (a, b, lambda, trace bound, dead-zone, score memory, max step); (active_from, sent) the delay
    buffer.
    """
    a, b, forgetting, trace_max, dead_zone, memory, max_step = (
        settings[0], settings[1], settings[2], settings[3], settings[4], settings[5], settings[6]
    )  # fmt: skip
    h = t1 - t0
    n = timings.shape[0]
    mean = np.empty((n, 3))
    wrench_under_each(active_from, sent, t0, t1, max_step, timings, wrench, mean)
    signals = filtered_signals(filters, slow, nu1, mid, mean, im, a, b, h)
    psi = np.empty((3, N_PARAMS))
    for i in range(3):
        psi[i, :N_FEATURES] = signals[3 : 3 + N_FEATURES]
    forget = math.exp(-h / memory)
    errors = np.empty((n, 3))
    for j in range(n):
        for i in range(3):
            psi[i, GAIN] = signals[3 + N_FEATURES + 3 * j + i]
        e = errors[j]
        rls_step(vartheta[j], p[j], psi, signals[:3], forgetting, trace_max, dead_zone, bounds, e)
        score[j] = forget * score[j] + (1.0 - forget) * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    return errors


@compiled
def choose_hypothesis(
    score: np.ndarray, best: int, margin: float, vartheta: np.ndarray, wrench: np.ndarray, im: np.ndarray
) -> tuple[int, np.ndarray, np.ndarray, float]:  # pragma: no cover - compiled
    """The hypothesis to use (another takes over only when clearly better), and fresh copies of its theta,
    its (g, g / M, thruster wrench) rows and ||theta||."""
    b = best
    lowest = np.argmin(score)
    if score[lowest] < margin * score[best]:
        b = lowest
    theta = np.empty((3, N_FEATURES))
    rows = np.empty((3, 3))
    norm = 0.0
    for i in range(3):
        for j in range(N_FEATURES):
            theta[i, j] = vartheta[b, i, j]
            norm += theta[i, j] * theta[i, j]
        rows[0, i] = vartheta[b, i, GAIN]
        rows[1, i] = vartheta[b, i, GAIN] * im[i]
        rows[2, i] = wrench[b, i]
    return b, theta, rows, math.sqrt(norm)
