"""Learning the physics model: recursive least squares on filtered regressors, with forgetting and projection,
and a small bank of thruster-lag hypotheses.

Per axis i the model is linear in its parameters, nu_dot_i = vartheta_i . psi_i with vartheta_i = (theta_i,
g_i) and psi_i = (phi(nu), w_i / M_i), w the wrench the thrusters give. Both sides pass through the same
filter F(s) = a / (s + a) (times s / (s + b) when a high-pass is set), so that no velocity is ever
differenced: F(s) s nu on the left, F psi on the right; the relation holds exactly for constant parameters
(Ljung 1999, sect. 7.3; Ioannou & Sun 1996, sect. 4.3). Then, every control period (Astrom & Wittenmark 1995,
sect. 2.4):

    e = y - vartheta . psi_f,   k = P psi_f / (lambda + psi_f' P psi_f),   vartheta += k e,
    P = (P - k psi_f' P) / lambda,

with P scaled back whenever its trace passes a bound (no wind-up while the path excites few directions), a
dead-zone on |e|, and vartheta projected onto a box (Ioannou & Sun sect. 8.5): |theta_j - theta0_j| <= B about
the vehicle's known damping theta0 (zero without a profile), and g in [g_lo, g_hi]. Bounded parameters and
bounded P whatever the noise: noise can cost accuracy, never stability.

When and how a command acts is not linear in the parameters: an input delay longer than the configured d by
delta, a first-order thruster lag T. Each candidate (delta, T) of a small bank has its own wrench w (the
commands shifted by delta through 1 / (T s + 1), exactly: `timing.py`) and its own least squares; the one
whose prediction errors are smallest (exponentially weighted) is the model (multiple-model estimation,
Narendra & Balakrishnan 1997). docs/controller.md, "Learning law".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from auv_npc.service.control.config import Damping, PhysicsConfig
from auv_npc.service.control.physics import N_FEATURES, coriolis_terms, damping_terms, features
from auv_npc.service.control.rls_kernel import GAIN, N_PARAMS, SWITCH_MARGIN, advance_bank, choose_hypothesis


@dataclass(frozen=True, slots=True)
class LearntModel:
    """One snapshot of the learnt model (fresh arrays each time: safe to hold while learning goes on)."""

    theta: np.ndarray  # 3 x 9 drift parameters
    gains: np.ndarray  # g per axis, relative to the nominal M
    gain_over_inertia: np.ndarray  # g / M: what multiplies the thrusters' wrench in nu_dot
    delay: float  # extra input delay delta beyond the configured d, s
    lag: float  # thruster lag T, s
    wrench: np.ndarray  # the thrusters' wrench at the time of the last `advance`
    theta_norm: float  # ||theta||_F


class PhysicsIdentifier:
    """theta (3 x 9) and g (3) per timing hypothesis, the filters that feed them, the choice among them."""

    def __init__(
        self,
        config: PhysicsConfig,
        inertia: tuple[float, float, float],
        max_step: float,
        delay: float,
        damping: Damping | None = None,
    ) -> None:
        self._config = config
        self._im = np.array([1.0 / m for m in inertia])
        timings = np.array(config.timing_candidates, dtype=np.float64).reshape(-1, 2)
        # a command cannot act before it is sent: hypotheses with d + delta < 0 are not weighed
        self._timings = timings[delay + timings[:, 0] >= 0.0]
        if len(self._timings) == 0:
            raise ValueError(
                f"no timing candidate is possible with d = {delay} s: {config.timing_candidates}"
            )
        self._longest_delay = max(0.0, float(self._timings[:, 0].max()))  # the bank is fixed: once
        k = len(self._timings)
        # a zero row and column of P keeps its parameter where it starts
        p0 = np.full(N_PARAMS, config.p0_drift)
        p0[GAIN] = config.p0_gain if config.learn_gain else 0.0
        if not config.bias_feature:
            p0[0] = 0.0
        self._p = np.array([[np.diag(p0) for _ in range(3)] for _ in range(k)])
        self._vartheta = np.zeros((k, 3, N_PARAMS))
        self._vartheta[:, :, GAIN] = 1.0  # g = 1: the nominal M until the data say otherwise
        if config.coriolis_prior:
            self._vartheta[:, :, :N_FEATURES] = coriolis_terms(inertia)
        # the known damping: where theta starts, and the centre of its box (a small vehicle's damping per
        # unit mass, the BlueROV2's 10.5 m^-1 in sway, is larger than the box's half-width)
        prior = damping_terms(inertia, damping) if damping is not None else np.zeros((3, N_FEATURES))
        self._vartheta[:, :, :N_FEATURES] += prior
        bounds = np.empty((3, N_PARAMS, 2))
        bounds[:, :, 0], bounds[:, :, 1] = -config.theta_bound, config.theta_bound
        bounds[:, :N_FEATURES, 0] += prior
        bounds[:, :N_FEATURES, 1] += prior
        bounds[:, GAIN] = config.gain_bounds
        self._bounds = bounds
        self._wrench = np.zeros((k, 3))  # each hypothesis' thruster wrench now
        self._score = np.zeros(k)
        self._best = 0
        self._filters = np.zeros(3 + N_FEATURES + 3 * k)  # F nu (see advance), F phi, F (w_T / M) each
        self._slow = np.zeros(3 + N_FEATURES + 3 * k)  # what the high-pass takes out, of y and the rest
        self._settings = np.array(
            [
                config.regressor_filter,
                config.regressor_highpass,
                config.forgetting,
                config.p_trace_max,
                config.dead_zone,
                config.lag_score_time,
                max_step,
            ]
        )
        self._frozen = self._settings.copy()
        self._frozen[4] = math.inf  # a dead-zone no error leaves: no update
        self._frozen[5] = math.inf  # a score memory that never forgets: the bank's scores stand still
        self.last_error = np.zeros(3)
        self._choose()

    @property
    def model(self) -> LearntModel:
        """The chosen hypothesis as it stands after the last `advance`: what predictor and law use."""
        return self._model

    def _choose(self) -> None:
        b, theta, rows, norm = choose_hypothesis(
            self._score, self._best, SWITCH_MARGIN, self._vartheta, self._wrench, self._im
        )
        self._best = b
        self._model = LearntModel(
            theta=theta,
            gains=rows[0],
            gain_over_inertia=rows[1],
            delay=float(self._timings[b, 0]),
            lag=float(self._timings[b, 1]),
            wrench=rows[2],
            theta_norm=norm,
        )

    @property
    def scores(self) -> np.ndarray:
        return self._score.copy()

    def start(self, nu: np.ndarray) -> None:
        """The filters start at rest on the first state (F nu = nu, F phi = phi(nu), no wrench); nu is the
        velocity the hydrodynamics see (through the water: nu_r, with a current model)."""
        self._filters[:] = 0.0
        self._filters[:3] = nu
        self._filters[3 : 3 + N_FEATURES] = features(nu[0], nu[1], nu[2])
        self._slow[:] = self._filters
        self._slow[:3] = 0.0  # the slow part of y (an acceleration): none at rest

    @property
    def longest_delay(self) -> float:
        """The largest extra delay weighed (>= 0): the delay buffer must keep commands that much longer."""
        return self._longest_delay

    def advance(
        self,
        nu0: np.ndarray,
        nu1: np.ndarray,
        buffer: tuple[np.ndarray, np.ndarray],
        t0: float,
        t1: float,
        learn: bool = True,
        moved_from: np.ndarray | None = None,
        observed: np.ndarray | None = None,
    ) -> None:
        """Learn from one interval [t0, t1]: velocity nu0 -> nu1 under the commands the delay buffer
        (active-from times, commands) says acted, under each timing hypothesis; y from nu1, the features at
        the interval's mean. nu is the velocity the hydrodynamics see (nu_r with a current model, both ends
        under the water as it is at t1). `moved_from` is nu_r at t0 under V_c before the observer's last
        step: the step is taken into y's filter as if the water had always moved so (a step of the estimate
        is no acceleration). `observed` (the integral of d_hat since the start) comes off y's input: y = F s
        (nu_r - int d_hat) = F (nu_r_dot - d_hat), what the disturbance observer has not taken.
        `learn=False` runs the filters through the interval and leaves the parameters and the bank's scores
        as they are."""
        settings = self._settings if learn else self._frozen
        mid, end = 0.5 * (nu0 + nu1), nu1 if observed is None else nu1 - observed
        if moved_from is not None:  # F phi is left to follow: its step is a step of the regressor
            self._filters[:3] += nu0 - moved_from
        errors = advance_bank(
            self._vartheta, self._p, self._filters, self._slow, self._wrench, self._score, self._timings,
            self._im, end, mid, buffer[0], buffer[1], t0, t1, settings, self._bounds,
        )  # fmt: skip
        self.last_error = errors[self._best]
        self._choose()
