"""The robust controller (preset `default`): estimator -> disturbance observer -> physics-model predictor ->
law (24)-(28), and the learning law after the command. docs/controller.md, "The default preset".

    command(t, z):  x_prior = model rollout of the last estimate over [t_prev, t) through the commands acting
                    estimate = Kalman update with z (or z itself, estimator off)
                    V_c     += k R (nu_estimate - nu_prior)_uv                  (the water's step, share k)
                    d_hat   += (1 - exp(-L h)) (the rest of nu_estimate - nu_prior) / h  (disturbance obs.)
                    V_c     += what of d_hat an earth-fixed current explains     (current observer)
                    xi_p     = model rollout of the estimate over [t, t + d + age)  (anchored predictor)
                    tau_bar  = law at xi_p against the (rejoin) reference, with M / g
    learn():        RLS on the interval [t_prev, t] (filtered regressors of nu_r = nu - R^T V_c; less d_hat
                    with learn_past_observer), forget the superseded commands
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from auv_npc.geometry.frames import body_to_earth
from auv_npc.service.control import observation, physics
from auv_npc.service.control.engine import Engine
from auv_npc.service.control.history import CommandHistory
from auv_npc.service.control.law import control_law, saturate
from auv_npc.service.control.model import Xi, rollout
from auv_npc.service.control.output import ControllerDiverged, ControlOutput, checked_state
from auv_npc.service.control.reference import Path
from auv_npc.service.control.rejoin import RejoinPath
from auv_npc.service.control.rls import PhysicsIdentifier
from auv_npc.service.estimation.kalman import Estimate, StateEstimator

_STATE = 9  # (x, y, psi, u, v, r, thruster X, Y, N)


class PhysicsEngine(Engine):
    def reset(self) -> None:
        c = self.config
        self._inertia = c.inertia
        self._history = CommandHistory(c.delay)
        self._identifier = PhysicsIdentifier(c.physics, c.inertia, c.ts, c.delay, c.damping)
        self._estimator = StateEstimator(c.estimator) if c.estimator is not None else None
        self._state = np.zeros(_STATE)  # the estimate at t_prev, and the thrusters' wrench then
        self._dist = np.zeros(3)  # d_hat
        self._water = np.zeros(2)  # V_c, north and east (stays 0 without the current model)
        self._predicted = np.zeros(_STATE)  # work arrays the kernels write into
        self._innovation = np.zeros(6)
        self._no_x, self._no_p, self._no_out = np.zeros(6), np.zeros((6, 6)), np.zeros((4, 6))
        self._t_prev: float | None = None
        self._reference: Path = self.path
        # the state, nu_r and d_hat at t0, the interval [t0, t1]: the law learns the motion through the water
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray, float, float] | None = None
        self._observed = np.zeros(3)  # the integral of d_hat since the start (learn_past_observer)
        self._learn_from = -math.inf  # intervals before this (the rejoin's) are not learnt from
        self._catching_up = False  # a restart's catch-up: no learning while it saturates (restart())
        self._learnt = False  # the parameters have learnt from at least one interval
        self._theta_norm = 0.0

    def restart(self) -> None:
        """Start again from the next state (a fresh estimate, delay buffer and rejoin), keeping what the
        identifier has learnt, the disturbance and the current: the vehicle and the water are the same."""
        identifier, dist, water, learnt = self._identifier, self._dist, self._water, self._learnt
        self.reset()
        self._learnt = learnt
        self._identifier, self._dist, self._water = identifier, dist, water
        self._theta_norm = identifier.model.theta_norm
        self._catching_up = self._learnt and not self.config.physics.learn_in_restart_rejoin

    def _hold_learning(self, t_now: float, clipped: bool) -> None:
        """After a restart the model has learnt already; what a saturated catch-up of the path would teach
        it (the surge gain to its bound after a 30 s takeover of the BlueROV2, and 0.2 m overshoots 400 s
        later) is not worth learning. Learning waits until the commands have been within the thrusters'
        limits for d plus the bank's longest extra delay plus 1 s, then runs on as usual, saturated or not
        (the first engagement learns through its saturated start: it must, with a plant 30 % off)."""
        if clipped:
            hold = t_now + self.config.delay + self._identifier.longest_delay + 1.0
            self._learn_from = max(self._learn_from, hold)
        elif t_now >= self._learn_from:
            self._catching_up = False

    @property
    def t_prev(self) -> float | None:
        return self._t_prev

    def command(self, t: float, eta: Sequence[float], nu: Sequence[float], state_age: float) -> ControlOutput:
        z = np.empty(6)
        z[:] = checked_state(t, eta, nu, state_age, self._t_prev)
        c = self.config
        if self._t_prev is None:
            estimate, innovation = self._start(t, z, state_age), None
        else:
            estimate, innovation = self._observe(t, z)
        extra = self._identifier.model.delay  # the bank's estimate of how much later than d commands act
        horizon = c.delay + extra + state_age
        t_now = t + state_age  # the command computed now is sent now and acts at t_now + d + extra
        s_p = self._predict(t, horizon, extra)
        t_ref = t_now + c.delay + extra if c.reference_timing == "preview" else t_now
        ref = self._reference.sample(t_ref)
        xi_p = _xi(s_p)
        ident = self._identifier
        model = ident.model
        gains = model.gains.tolist()
        drift = physics.earth_drift(model.theta, model.gain_over_inertia, self._dist, self._water, s_p)
        m = self._inertia
        law = control_law(
            xi_p, ref, drift, c.lambda1, c.k_r, (m[0] / gains[0], m[1] / gains[1], m[2] / gains[2])
        )
        wanted = law.tau_bar
        if not math.isfinite(sum(wanted) + sum(xi_p)):
            raise ControllerDiverged(f"non-finite command {wanted} or prediction at t = {t:.3f} s")
        wrench = saturate(wanted, c.saturation)
        clipped = wrench != wanted
        if self._catching_up:
            self._hold_learning(t_now, clipped)
        if self._actuator is not None:
            wrench = self._actuator(wrench)
        self._history.record(t_now, wrench)
        self._t_prev = t
        state = self._state[:6].tolist()
        return ControlOutput(
            t=t,
            wrench=wrench,
            wrench_unsaturated=wanted,
            saturated=clipped,
            xi=_xi(self._state),
            xi_p=xi_p,
            horizon_s=horizon,
            t_ref=t_ref,
            reference=ref,
            filtered_error=law.filtered_error,
            identifier_error=tuple(ident.last_error.tolist()),  # type: ignore[arg-type]
            weight_norm=self._theta_norm,
            estimate=tuple(state),  # type: ignore[arg-type]
            estimate_std=estimate.std if estimate is not None else None,
            innovation=innovation,
            innovation_std=estimate.innovation_std if estimate is not None else None,
            disturbance=tuple(self._dist.tolist()),  # type: ignore[arg-type]
            input_gain=tuple(gains),  # type: ignore[arg-type]
            current=(float(self._water[0]), float(self._water[1])),
            timing=(model.delay, model.lag),
        )

    def learn(self) -> None:
        """The learning law on the interval the last command closed, and the buffer's bookkeeping."""
        ident = self._identifier
        if self._pending is not None:
            s0, rel0, d0, t0, t1 = self._pending
            c = self.config.physics
            learning = t0 >= self._learn_from
            moved_from, observed = None, None
            if c.current_bandwidth > 0.0:  # nu_r under V_c as the observer left it
                moved_from, rel0 = rel0, self._relative(s0)
            if c.learn_past_observer:  # d_hat as it acted over the interval, before this state's update
                self._observed += d0 * (t1 - t0)
                observed = self._observed
            rel1 = self._relative(self._state)
            ident.advance(rel0, rel1, self._history.window(), t0, t1, learning, moved_from, observed)
            self._learnt = self._learnt or learning
            self._theta_norm = ident.model.theta_norm
            self._pending = None
        if self._t_prev is not None:
            self._history.forget_before(self._t_prev - ident.longest_delay)

    def _start(self, t: float, z: np.ndarray, state_age: float) -> Estimate | None:
        """The first state: everything starts from it."""
        self._state[:6] = z
        self._identifier.start(self._relative(z))
        if self.config.rejoin_s > 0.0:
            rejoin = self._rejoin(t + state_age, z)
            self._reference = rejoin
            if self._learnt and not self.config.physics.learn_in_restart_rejoin:
                self._learn_from = rejoin.t_start + rejoin.duration
        return self._estimator.initialise(t, z) if self._estimator is not None else None

    def _observe(self, t: float, z: np.ndarray) -> tuple[Estimate | None, tuple[float, ...]]:
        """Bring the state from t_prev to t: propagate the model, fuse z, feed the one-step prediction error
        to the disturbance and current observers (`observation.observe`: one compiled call); queue the
        interval to learn."""
        assert self._t_prev is not None
        t0 = self._t_prev
        model = self._identifier.model
        state = self._state
        state[6:] = model.wrench  # the thrusters' wrench at t0 under the chosen timing
        self._pending = (state[:6].copy(), self._relative(state), self._dist.copy(), t0, t)
        # under an extra delay the commands acting over [t0, t) are the buffer's over [t0 - delta, t - delta)
        commands, durations = self._history.segments(t0 - model.delay, t - model.delay, self.config.ts)
        c = self.config.physics
        innovation = self._innovation
        if self._estimator is not None:
            x, p, qc, r, out = self._estimator.buffers
            observation.observe(
                model.theta, model.gain_over_inertia, self._dist, model.lag, self._water, state, commands,
                durations, z, True, x, p, qc, r, out, c.observer_bandwidth, c.disturbance_bound,
                c.current_bandwidth, c.current_bound, c.current_share, innovation,
            )  # fmt: skip
            return self._estimator.fused(t), tuple(innovation.tolist())
        observation.observe(
            model.theta, model.gain_over_inertia, self._dist, model.lag, self._water, state, commands,
            durations, z, False, self._no_x, self._no_p, self._no_x, self._no_x, self._no_out,
            c.observer_bandwidth, c.disturbance_bound, c.current_bandwidth, c.current_bound, c.current_share,
            innovation,
        )  # fmt: skip
        return None, tuple(innovation.tolist())

    def _predict(self, t: float, horizon: float, extra: float) -> np.ndarray:
        """The state at t + horizon: the model through the commands already sent (Smith-type)."""
        if self.config.predictor == "none":
            return self._state
        commands, durations = self._history.segments(t - extra, t + horizon - extra, self.config.ts)
        if self.config.predictor == "oracle":
            assert self._oracle is not None
            xi = rollout(self._oracle, _xi(self._state), commands.tolist(), durations.tolist())
            return _state_from_xi(xi)
        model = self._identifier.model
        out = self._predicted
        physics.rollout(
            model.theta, model.gain_over_inertia, self._dist, model.lag, self._water, self._state, commands,
            durations, out,
        )  # fmt: skip
        return out

    def _relative(self, s: np.ndarray) -> np.ndarray:
        """nu_r = nu - R^T V_c of the state s: the velocity the hydrodynamics, and so the learning, see (nu
        itself without a current model)."""
        out = s[3:6].copy()
        if self.config.physics.current_bandwidth > 0.0:  # else V_c stays 0: no kernel call on each step
            out[0], out[1] = physics.through_water(float(s[2]), float(s[3]), float(s[4]), self._water)
        return out

    def _rejoin(self, t_start: float, z: np.ndarray) -> RejoinPath:
        """From the vehicle's pose and velocity: coasting until the first command acts, then onto the path."""
        c = self.config
        t_moves = t_start + (c.delay if c.reference_timing == "preview" else 0.0)
        x, y, psi, u, v, r = (float(q) for q in z[:6])
        w = body_to_earth(psi, u, v, r)
        coast = t_moves - t_start
        pose = (x + w[0] * coast, y + w[1] * coast, psi + w[2] * coast)
        return RejoinPath(self.path, pose, t_moves, c.rejoin_s, c.rejoin_shape, w)


def _xi(s: np.ndarray) -> Xi:
    """(eta, R(psi) nu) from the engine's state."""
    x, y, psi, u, v, r = s[:6].tolist()
    vx, vy, vpsi = body_to_earth(psi, u, v, r)
    return (x, y, psi, vx, vy, vpsi)


def _state_from_xi(xi: Xi) -> np.ndarray:
    x, y, psi, vx, vy, vpsi = xi
    c, s = math.cos(psi), math.sin(psi)
    out = np.zeros(_STATE)
    out[:6] = (x, y, psi, c * vx + s * vy, -s * vx + c * vy, vpsi)
    return out
