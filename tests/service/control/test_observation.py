"""The current observer: it finds the water's velocity from what d_hat holds, moves nothing where the model
cannot tell a current, and stays within its bound; and the water's own step, a share of the innovation."""

import math

import numpy as np

from auv_npc.service.control import observation, physics
from auv_npc.service.control.config import Damping
from auv_npc.service.control.physics import coriolis_terms, damping_terms
from auv_npc.vehicles.profile import load_profile

HEAVY = load_profile("bluerov2-heavy")


def _heavy_theta() -> np.ndarray:
    inertia = HEAVY.nominal_inertia
    return coriolis_terms(inertia) + damping_terms(
        inertia, Damping.from_coefficients(HEAVY.planar_coefficients())
    )


def _missed(theta: np.ndarray, s: np.ndarray, truth: np.ndarray, estimate: np.ndarray) -> np.ndarray:
    """The acceleration the model at V_c = estimate misses when the water moves at truth (r = 0)."""
    gim, zero = np.zeros(3), np.zeros(3)
    true_r = physics.through_water(s[2], s[3], s[4], truth)
    model_r = physics.through_water(s[2], s[3], s[4], estimate)
    a = physics._nu_dot(theta, gim, zero, *true_r, s[5], 0.0, 0.0, 0.0)
    b = physics._nu_dot(theta, gim, zero, *model_r, s[5], 0.0, 0.0, 0.0)
    return np.array(a) - np.array(b)


def test_the_observer_finds_the_water_that_explains_d_hat() -> None:
    """The Heavy surging at 0.3 m/s over the ground, heading 30 deg, in water moving at (0.12, -0.06) m/s:
    with d_hat at what the model misses, V_c converges to the water and d_hat to nothing."""
    theta, truth = _heavy_theta(), np.array([0.12, -0.06])
    s = np.array([0.0, 0.0, math.radians(30.0), 0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    water, dist = np.zeros(2), np.zeros(3)
    for _ in range(1200):  # 60 s at 20 Hz, L_c = 2 rad/s
        dist[:] = _missed(theta, s, truth, water)
        observation.observe_current(theta, dist, water, s, 0.05, 2.0, 1.5, 0.5)
    np.testing.assert_allclose(water, truth, atol=1e-6)
    np.testing.assert_allclose(_missed(theta, s, truth, water), 0.0, atol=1e-6)


def test_each_move_leaves_the_models_acceleration_as_it_was() -> None:
    """What leaves d_hat is what V_c now explains, to first order: the model's total barely changes."""
    theta, truth = _heavy_theta(), np.array([0.1, 0.05])
    s = np.array([0.0, 0.0, 1.0, 0.25, 0.05, 0.0, 0.0, 0.0, 0.0])  # r = 0: nu_r_dot is nu_dot
    water, dist = np.zeros(2), _missed(theta, s, truth, np.zeros(2))
    relative = physics.through_water(1.0, 0.25, 0.05, water)
    before = np.array(physics._nu_dot(theta, np.zeros(3), dist, *relative, 0.0, 0.0, 0.0, 0.0))
    observation.observe_current(theta, dist, water, s, 0.05, 2.0, 1.5, 0.5)
    relative = physics.through_water(1.0, 0.25, 0.05, water)
    after = physics._nu_dot(theta, np.zeros(3), dist, *relative, 0.0, 0.0, 0.0, 0.0)
    assert np.linalg.norm(water) > 0.0
    np.testing.assert_allclose(after, before, atol=2e-3 * np.abs(before).max())


def test_a_model_the_water_does_not_drag_moves_nothing() -> None:
    """A learnt model whose damping feeds motion (or has none) cannot tell a current from a force."""
    s = np.array([0.0, 0.0, 0.3, 0.3, 0.1, 0.0, 0.0, 0.0, 0.0])
    for theta in (-_heavy_theta(), np.zeros((3, physics.N_FEATURES))):
        water, dist = np.zeros(2), np.array([0.3, -0.2, 0.01])
        observation.observe_current(theta, dist, water, s, 0.05, 2.0, 1.5, 0.5)
        assert water.tolist() == [0.0, 0.0] and dist.tolist() == [0.3, -0.2, 0.01]


def test_the_water_stays_within_its_bound() -> None:
    theta = _heavy_theta()
    s = np.array([0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0])
    water, dist = np.zeros(2), np.zeros(3)
    for _ in range(200):
        dist[:] = (0.5, 0.5, 0.0)  # far more than any water within 0.2 m/s explains
        observation.observe_current(theta, dist, water, s, 0.05, 2.0, 0.2, 0.5)
    assert math.hypot(*water) <= 0.2 + 1e-12


def _ground_acceleration(theta: np.ndarray, s: np.ndarray, water: np.ndarray, dist: np.ndarray) -> np.ndarray:
    """The model's nu_dot over the ground with V_c held earth-fixed: f(nu_r) + d + d/dt (R^T V_c), and
    d/dt (R^T V_c) = r (nu_c,v, -nu_c,u, 0) as the hull turns under the water."""
    u_r, v_r = physics.through_water(s[2], s[3], s[4], water)
    f = np.array(physics._nu_dot(theta, np.zeros(3), dist, u_r, v_r, s[5], 0.0, 0.0, 0.0))
    nu_cu, nu_cv = s[3] - u_r, s[4] - v_r
    return f + s[5] * np.array([nu_cv, -nu_cu, 0.0])


def test_a_turning_hull_keeps_its_acceleration_with_the_water_turning_under_it() -> None:
    """At r = 0.3 rad/s the water's velocity in the body turns with the hull: A's rotation term keeps the
    model's total as it was, to second order in the step, where leaving it out would not."""
    theta = _heavy_theta()
    s = np.array([0.0, 0.0, 0.7, 0.25, 0.05, 0.3, 0.0, 0.0, 0.0])
    water, dist = np.array([0.05, -0.02]), np.array([0.03, -0.02, 0.0])
    before = _ground_acceleration(theta, s, water, dist)
    moved = water.copy()
    observation.observe_current(theta, dist, moved, s, 0.05, 2.0, 1.5, 0.5)
    step = moved - water
    after = _ground_acceleration(theta, s, moved, dist)
    rotation = 0.3 * np.linalg.norm(step)  # the size of what the rotation term accounts for
    assert np.linalg.norm(step) > 1e-4
    assert np.abs(after - before).max() < 0.02 * rotation


def test_a_gust_is_taken_as_the_water_stepping_by_its_share() -> None:
    """The share of the velocity innovation moves V_c, turned to the earth frame; d_hat keeps the rest."""
    heading = math.radians(30.0)
    water, correction = np.array([0.1, 0.05]), np.array([0.01, -0.004, 0.002])
    observation.observe_water_step(water, correction, heading, 0.3, 1.5)
    c, s = math.cos(heading), math.sin(heading)
    step = 0.3 * np.array([0.01 * c + 0.004 * s, 0.01 * s - 0.004 * c])  # R(psi) (du, dv), north and east
    np.testing.assert_allclose(water, np.array([0.1, 0.05]) + step, atol=1e-15)
    np.testing.assert_allclose(correction, [0.007, -0.0028, 0.002], atol=1e-15)


def test_a_step_past_the_bound_moves_the_water_to_it_and_leaves_the_rest_to_d_hat() -> None:
    water, correction = np.array([0.19, 0.0]), np.array([0.1, 0.0, 0.0])  # heading 0: surge is north
    observation.observe_water_step(water, correction, 0.0, 0.5, 0.2)
    np.testing.assert_allclose(water, [0.2, 0.0], atol=1e-15)
    np.testing.assert_allclose(correction, [0.09, 0.0, 0.0], atol=1e-15)  # 0.01 of 0.1 moved
