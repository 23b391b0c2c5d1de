import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_npc.service.control.geometry import wrap_angle
from auv_npc.service.control.reference import CirclePath
from auv_npc.service.control.rejoin import BLENDS, RejoinPath


@pytest.mark.parametrize("shape", sorted(BLENDS))
def test_blends_go_from_one_to_zero_with_their_derivatives(shape: str) -> None:
    blend = BLENDS[shape]
    assert blend(0.0)[0] == 1.0 and blend(1.0) == (0.0, 0.0, 0.0) and blend(-0.5) == (1.0, 0.0, 0.0)
    assert blend(0.0)[1] == 0.0 and blend(1.0 - 1e-12)[1] == pytest.approx(0.0, abs=1e-9)  # no velocity jump
    h = 1e-6
    for tau in np.linspace(0.05, 0.95, 19):
        _, ds, dds = blend(float(tau))
        assert ds == pytest.approx((blend(tau + h)[0] - blend(tau - h)[0]) / (2 * h), abs=1e-6)
        assert dds == pytest.approx((blend(tau + h)[1] - blend(tau - h)[1]) / (2 * h), abs=1e-5)


@pytest.mark.parametrize("shape", sorted(BLENDS))
def test_the_rejoin_leaves_the_start_at_rest_and_arrives_on_the_path(shape: str) -> None:
    path = CirclePath()
    rejoin = RejoinPath(path, (0.0, 20.0, 0.0), t_start=2.0, duration=16.0, shape=shape)
    for t in (0.0, 1.0, 2.0):
        sample = rejoin.sample(t)
        assert sample.eta[:2] == pytest.approx((0.0, 20.0), abs=1e-12)
        assert sample.eta_dot == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert rejoin.sample(18.0) == path.sample(18.0) and rejoin.sample(300.0) == path.sample(300.0)
    h = 1e-5
    for t in np.linspace(2.5, 17.5, 16):
        a, b, c = rejoin.sample(t - h), rejoin.sample(t), rejoin.sample(t + h)
        for i in range(3):
            assert b.eta_dot[i] == pytest.approx((c.eta[i] - a.eta[i]) / (2 * h), abs=1e-6)
            assert b.eta_ddot[i] == pytest.approx((c.eta_dot[i] - a.eta_dot[i]) / (2 * h), abs=1e-5)


def test_the_cubic_pushes_from_the_start_and_the_quintic_adds_nothing_to_the_paths_acceleration() -> None:
    path = CirclePath()
    cubic = RejoinPath(path, (0.0, 20.0, 0.0), 2.0, 16.0, "cubic").sample(2.0)
    quintic = RejoinPath(path, (0.0, 20.0, 0.0), 2.0, 16.0, "quintic").sample(2.0)
    assert math.hypot(*cubic.eta_ddot[:2]) > 0.3
    assert quintic.eta_ddot == pytest.approx(path.sample(2.0).eta_ddot, abs=1e-12)


@pytest.mark.parametrize("shape", sorted(BLENDS))
def test_a_vehicle_on_the_path_at_the_paths_speed_is_given_the_path_itself(shape: str) -> None:
    path = CirclePath()
    on = path.sample(300.0)
    rejoin = RejoinPath(path, on.eta, 300.0, 16.0, shape, on.eta_dot)
    for t in np.linspace(300.0, 316.0, 33):
        got, want = rejoin.sample(float(t)), path.sample(float(t))
        for a, b in ((got.eta, want.eta), (got.eta_dot, want.eta_dot), (got.eta_ddot, want.eta_ddot)):
            assert a == pytest.approx(b, abs=1e-9)


@pytest.mark.parametrize("shape", sorted(BLENDS))
def test_a_moving_start_coasts_until_the_rejoin_and_its_velocity_is_continuous(shape: str) -> None:
    path = CirclePath()
    w = (0.3, -0.2, 0.01)
    rejoin = RejoinPath(path, (1.0, 18.0, 0.5), 2.0, 16.0, shape, w)
    before = rejoin.sample(1.0)
    assert before.eta == pytest.approx((0.7, 18.2, 0.49))  # one second before, at w
    assert before.eta_dot == w
    at = rejoin.sample(2.0)
    assert at.eta[:2] == pytest.approx((1.0, 18.0), abs=1e-12) and at.eta_dot == pytest.approx(w, abs=1e-12)
    h = 1e-5
    for t in np.linspace(2.5, 17.5, 16):
        a, b, c = rejoin.sample(t - h), rejoin.sample(t), rejoin.sample(t + h)
        for i in range(3):
            assert b.eta_dot[i] == pytest.approx((c.eta[i] - a.eta[i]) / (2 * h), abs=1e-6)
            assert b.eta_ddot[i] == pytest.approx((c.eta_dot[i] - a.eta_dot[i]) / (2 * h), abs=1e-5)


def test_bad_rejoins_are_refused() -> None:
    with pytest.raises(ValueError, match="positive"):
        RejoinPath(CirclePath(), (0.0, 0.0, 0.0), 0.0, 0.0)
    with pytest.raises(ValueError, match="shape"):
        RejoinPath(CirclePath(), (0.0, 0.0, 0.0), 0.0, 1.0, "linear")


def _closed_form(r: RejoinPath, t: float) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
    """The class docstring's definition, term by term in the order it is written there."""
    at = r.path.sample(r.t_start)
    x0, y0, p0 = r.start_pose
    e0 = (x0 - at.eta[0], y0 - at.eta[1], wrap_angle(p0 - at.eta[2]))
    e0_dot = tuple(w - v for w, v in zip(r.start_velocity, at.eta_dot, strict=True))
    s, tau = t - r.t_start, (t - r.t_start) / r.duration
    if tau >= 1.0:
        d = r.path.sample(t)
        return d.eta, d.eta_dot, d.eta_ddot
    if tau < 0.0:
        pose = (x0, y0, at.eta[2] + e0[2])
        eta = tuple(p + w * s for p, w in zip(pose, r.start_velocity, strict=True))
        return eta, r.start_velocity, (0.0, 0.0, 0.0)
    d = r.path.sample(t)
    sigma, ds, dds = BLENDS[r.shape](tau)
    k1, k2 = ds / r.duration, dds / (r.duration * r.duration)
    e = [a + b * s for a, b in zip(e0, e0_dot, strict=True)]
    eta = tuple(p + sigma * o for p, o in zip(d.eta, e, strict=True))
    eta_dot = tuple(v + k1 * o + sigma * od for v, o, od in zip(d.eta_dot, e, e0_dot, strict=True))
    eta_ddot = tuple(a + k2 * o + 2.0 * k1 * od for a, o, od in zip(d.eta_ddot, e, e0_dot, strict=True))
    return eta, eta_dot, eta_ddot


_finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(
    pose=st.tuples(_finite, _finite, st.floats(-10.0, 10.0)),
    velocity=st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0), st.floats(-0.5, 0.5)),
    t_start=st.floats(0.0, 100.0),
    duration=st.floats(0.1, 60.0),
    t=st.floats(-10.0, 200.0),
    shape=st.sampled_from(sorted(BLENDS)),
)
def test_the_sample_is_the_definition_to_the_bit(
    pose: tuple[float, float, float],
    velocity: tuple[float, float, float],
    t_start: float,
    duration: float,
    t: float,
    shape: str,
) -> None:
    r = RejoinPath(CirclePath(), pose, t_start, duration, shape, velocity)
    got = r.sample(t)
    assert (got.eta, got.eta_dot, got.eta_ddot) == _closed_form(r, t)
