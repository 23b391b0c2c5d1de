"""The learning law: it converges where the features represent the plant, stays bounded under noise, and its
bank picks the timing the plant has."""

import numpy as np
import pytest

from auv_npc.service.control import physics
from auv_npc.service.control.config import INFANTE_INERTIA, Damping, PhysicsConfig
from auv_npc.service.control.history import CommandHistory
from auv_npc.service.control.rls import GAIN, PhysicsIdentifier
from auv_npc.sitl.dynamics import InfanteParams
from auv_npc.vehicles.profile import load_profile
from tests.service.control.test_physics import infante_theta

TS = 0.05


def _learn(
    config: PhysicsConfig,
    theta: np.ndarray,
    gains: np.ndarray,
    seconds: float,
    lag: float = 0.0,
    delay: float = 0.0,
    noise: float = 0.0,
    seed: int = 0,
    damping: Damping | None = None,
    answered: float = 0.0,
    past_observer: bool = False,
) -> PhysicsIdentifier:
    """Fly the features' own model (fine RK4 steps) under random held commands and learn from it. `answered`:
    a disturbance takes back that share of each command's acceleration; `past_observer`: d_hat has it
    exactly, and the learning is given its integral."""
    rng = np.random.default_rng(seed)
    ident = PhysicsIdentifier(config, INFANTE_INERTIA, TS, 1.0, damping)
    history = CommandHistory(0.0)
    gim = gains / np.array(INFANTE_INERTIA)
    state = np.zeros(9)
    nu_seen = state[3:6].copy()
    ident.start(nu_seen)
    plant_history = CommandHistory(delay)  # what the plant obeys: the same commands, `delay` later
    command, observed = np.zeros(3), np.zeros(3)
    for k in range(round(seconds / TS)):
        t = k * TS
        if k % 30 == 0:
            command = rng.uniform(-1500, 1500, 3) * (1.0, 1.0, 0.5)
        history.record(t, tuple(command))
        plant_history.record(t, tuple(command))
        commands, durations = plant_history.segments(t, t + TS, TS / 5)
        nxt = np.empty(9)
        disturbance = -answered * gim * command
        physics.rollout(theta, gim, disturbance, lag, np.zeros(2), state, commands, durations, nxt)
        state = nxt
        nu_next = state[3:6] + rng.standard_normal(3) * noise
        observed += disturbance * TS
        given = observed if past_observer else None
        ident.advance(nu_seen, nu_next, history.window(), t, t + TS, observed=given)
        history.forget_before(t - 1.0)
        plant_history.forget_before(t - 1.0)
        nu_seen = nu_next
    return ident


def test_parameters_converge_where_the_features_represent_the_plant() -> None:
    plant = InfanteParams().scaled(0.7)  # 30 % lighter: g = 1 / 0.7
    theta = infante_theta(plant)
    gains = np.array(INFANTE_INERTIA) / np.array(plant.inertia)
    # a weak prior (the presets' P0 pulls towards g = 1 on purpose) and no forgetting: least squares proper
    config = PhysicsConfig(
        timing_candidates=((0.0, 0.0),), forgetting=1.0, coriolis_prior=False,
        p0_drift=100.0, p0_gain=100.0, p_trace_max=1e4,
    )  # fmt: skip
    ident = _learn(config, theta, gains, 300.0)
    model = ident.model
    np.testing.assert_allclose(model.gains, gains, rtol=3e-4)
    np.testing.assert_allclose(model.theta, theta, atol=1e-3)
    assert np.abs(ident.last_error).max() < 1e-4


def test_the_bank_picks_the_plants_thruster_lag_and_extra_delay() -> None:
    plant = InfanteParams()
    theta, gains = infante_theta(plant), np.ones(3)
    lagged = _learn(PhysicsConfig(), theta, gains, 120.0, lag=0.2)
    assert (lagged.model.delay, lagged.model.lag) == (0.0, 0.2)
    late = _learn(PhysicsConfig(), theta, gains, 120.0, delay=0.2)
    assert (late.model.delay, late.model.lag) == (0.2, 0.0)
    exact = _learn(PhysicsConfig(), theta, gains, 120.0)
    assert (exact.model.delay, exact.model.lag) == (0.0, 0.0)


def test_persistent_noise_costs_accuracy_never_boundedness() -> None:
    """Velocity noise ten times the reference DVL's, and outliers: parameters stay in their box, P bounded."""
    config = PhysicsConfig(p_trace_max=50.0, theta_bound=5.0, gain_bounds=(0.4, 2.5))
    plant = InfanteParams()
    ident = _learn(config, infante_theta(plant), np.ones(3), 200.0, noise=0.2, seed=3)
    for j in range(len(config.timing_candidates)):
        vartheta = ident._vartheta[j]
        assert np.all(np.isfinite(vartheta))
        assert np.all(np.abs(vartheta[:, :GAIN]) <= 5.0 + 1e-12)
        assert np.all((vartheta[:, GAIN] >= 0.4 - 1e-12) & (vartheta[:, GAIN] <= 2.5 + 1e-12))
        assert all(np.trace(ident._p[j, i]) <= 50.0 * (1 + 1e-9) for i in range(3))
        assert all(np.all(np.linalg.eigvalsh(ident._p[j, i]) > -1e-9) for i in range(3))
    # outliers: velocities of 50 m/s for a while cannot push anything out of its box
    spikes = _learn(config, infante_theta(plant), np.ones(3), 20.0, noise=50.0, seed=4)
    assert np.all(np.abs(spikes.model.theta) <= 5.0 + 1e-12)
    assert np.all((spikes.model.gains >= 0.4 - 1e-12) & (spikes.model.gains <= 2.5 + 1e-12))


def test_a_model_snapshot_does_not_change_as_learning_goes_on() -> None:
    ident = PhysicsIdentifier(PhysicsConfig(), INFANTE_INERTIA, TS, 2.0)
    ident.start(np.zeros(3))
    before = ident.model
    theta = before.theta.copy()
    history = CommandHistory(0.0)
    history.record(0.0, (1000.0, 0.0, 0.0))
    ident.advance(np.zeros(3), np.array([0.02, 0.0, 0.0]), history.window(), 0.0, TS)
    assert np.array_equal(before.theta, theta) and ident.model is not before


def test_a_bad_option_is_refused() -> None:
    with pytest.raises(ValueError, match="gain bounds"):
        PhysicsConfig(gain_bounds=(0.0, 2.0))


def test_a_timing_the_delay_cannot_have_is_not_weighed() -> None:
    """With d = 0.1 s a command cannot act 0.2 s early: that hypothesis is dropped, not scored."""
    config = PhysicsConfig(timing_candidates=((0.0, 0.0), (-0.2, 0.0), (0.1, 0.0)))
    assert len(PhysicsIdentifier(config, INFANTE_INERTIA, TS, 0.1)._timings) == 2
    assert len(PhysicsIdentifier(config, INFANTE_INERTIA, TS, 2.0)._timings) == 3
    with pytest.raises(ValueError, match="no timing candidate"):
        PhysicsIdentifier(PhysicsConfig(timing_candidates=((-0.5, 0.0),)), INFANTE_INERTIA, TS, 0.1)


def test_from_the_vehicles_damping_nothing_is_left_to_learn_and_the_box_is_about_it() -> None:
    """Started at the plant's own damping, the identifier stays there (what moves it is only the filtered
    regression's discretisation, as in the convergence test's 1e-3); its box
    is centred on that prior, so damping larger than the box's half-width is kept, not clipped."""
    plant = InfanteParams()
    known = Damping.from_coefficients(load_profile("infante").planar_coefficients())
    ident = _learn(PhysicsConfig(), infante_theta(plant), np.ones(3), 60.0, damping=known)
    np.testing.assert_allclose(ident.model.theta, infante_theta(plant), atol=1e-3)
    np.testing.assert_allclose(ident.model.gains, 1.0, atol=1e-3)
    heavy = Damping(x_uu=-10.0 * INFANTE_INERTIA[0])  # -10 m^-1, twice the default box's half-width
    tight = PhysicsIdentifier(PhysicsConfig(theta_bound=5.0), INFANTE_INERTIA, TS, 1.0, heavy)
    assert tight.model.theta[0, 4] == pytest.approx(-10.0)
    assert tight._bounds[0, 4].tolist() == pytest.approx([-15.0, -5.0])


def test_an_interval_not_learnt_from_moves_the_filters_and_nothing_else() -> None:
    plant = InfanteParams().scaled(0.7)
    ident = _learn(PhysicsConfig(), infante_theta(plant), np.ones(3) / 0.7, 20.0)
    history = CommandHistory(0.0)
    history.record(20.0, (1500.0, -800.0, 300.0))
    before = (ident._vartheta.copy(), ident._p.copy(), ident._score.copy(), ident._filters.copy())
    ident.advance(
        np.array([0.3, 0.0, 0.0]), np.array([0.4, 0.05, 0.01]), history.window(), 20.0, 20.05, False
    )
    after = (ident._vartheta, ident._p, ident._score, ident._filters)
    for kept, now in zip(before[:3], after[:3], strict=True):
        np.testing.assert_array_equal(kept, now)
    assert not np.array_equal(before[3], after[3])  # the filters ran through the interval
    ident.advance(np.array([0.4, 0.05, 0.01]), np.array([0.5, 0.1, 0.02]), history.window(), 20.05, 20.1)
    assert not np.array_equal(before[0], ident._vartheta)  # and learning goes on from there


def test_what_the_observer_has_taken_does_not_reach_the_gains() -> None:
    """A disturbance that takes back 40 % of every command's acceleration (as the loop's answer to a gust
    does): learnt from y itself it reads as thrusters at 0.6; given d_hat's integral, the gains stay the
    plant's."""
    theta = infante_theta(InfanteParams())
    itself = _learn(PhysicsConfig(), theta, np.ones(3), 200.0, answered=0.4)
    past = _learn(PhysicsConfig(), theta, np.ones(3), 200.0, answered=0.4, past_observer=True)
    np.testing.assert_allclose(itself.model.gains, 0.6, atol=0.03)  # measured 0.603, 0.610 and 0.621
    np.testing.assert_allclose(past.model.gains, 1.0, atol=0.01)  # measured 1.000, 1.000 and 0.994


def test_a_step_of_the_water_estimate_is_no_acceleration() -> None:
    """V_c moved by the observer changes nu_r at once: the filter takes the step as if the water had always
    moved so, and y's filter stays at rest where it would otherwise read 0.1 m/s^2 that never were."""
    then, now = np.array([0.3, 0.0, 0.0]), np.array([0.2, 0.05, 0.0])  # nu_r before and after V_c's step
    history = CommandHistory(0.0)
    history.record(0.0, (0.0, 0.0, 0.0))
    rested, jumped = (PhysicsIdentifier(PhysicsConfig(), INFANTE_INERTIA, TS, 1.0) for _ in range(2))
    for ident, moved_from in ((rested, then), (jumped, None)):
        ident.start(then)
        ident.advance(now, now, history.window(), 0.0, TS, True, moved_from)
    np.testing.assert_array_equal(rested._filters[:3], now)
    phantom = (jumped._filters[:3] - then) / TS  # y of the interval: F s nu_r
    assert abs(phantom[0]) > 0.09 and abs(rested.last_error[0]) < abs(jumped.last_error[0])
