import math
from dataclasses import replace

import pytest

from auv_npc.service.control.config import preset
from auv_npc.service.control.controller import Controller
from auv_npc.service.control.output import ControllerInputError
from auv_npc.service.control.reference import CirclePath


def _controller(name: str = "default") -> Controller:
    return Controller(preset(name), CirclePath())


@pytest.mark.parametrize(
    ("eta", "nu"),
    [
        ((math.nan, 0.0, 0.0), (0.0, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (math.inf, 0.0, 0.0)),
        ((0.0, -math.inf, 0.0), (0.0, 0.0, 0.0)),
        ((0.0, 0.0, 0.0), (0.0, 0.0, math.nan)),
    ],
)
def test_non_finite_state_is_refused_with_a_clear_error(eta: tuple, nu: tuple) -> None:
    c = _controller()
    with pytest.raises(ControllerInputError, match="non-finite"):
        c.step(0.0, eta, nu)


def test_bad_input_after_start_does_not_poison_the_controller() -> None:
    c = _controller()
    c.step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ControllerInputError):
        c.step(0.05, (math.nan, 20.0, 0.0), (0.0, 0.0, 0.0))
    out = c.step(0.05, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    assert all(math.isfinite(v) for v in out.wrench)


def test_time_must_advance() -> None:
    c = _controller()
    c.step(1.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ControllerInputError, match="not after"):
        c.step(1.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ControllerInputError, match="not after"):
        c.step(0.5, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))


def test_wrong_shapes_missing_path_and_missing_oracle_are_refused() -> None:
    with pytest.raises(ControllerInputError, match="3-vectors"):
        _controller().step(0.0, (0.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ControllerInputError, match="path"):
        Controller(preset("default"), None)  # type: ignore[arg-type]
    with pytest.raises(ControllerInputError, match="oracle"):
        Controller(preset("oracle"), CirclePath())
    with pytest.raises(ControllerInputError, match="age"):
        _controller().step(0.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), state_age=-0.1)


@pytest.mark.parametrize("name", ["default", "default-current"])
def test_commands_respect_saturation_far_from_the_path(name: str) -> None:
    """A state no vehicle reaches, held for 10 s: 500 m off the path at 2 m/s, the same every period. The
    current model's estimate of the water stays within its bound. Held far longer, every physics preset
    ends in ControllerDiverged, which the pilot answers with neutral (docs/controller.md, "A gust moves the
    hull at once")."""
    c = _controller(name)
    limits = c.config.saturation
    assert limits is not None
    for k in range(200):
        out = c.step(0.05 * k, (500.0, -300.0, 3.0), (2.0, -1.0, 0.3))
        assert all(abs(w) <= lim for w, lim in zip(out.wrench, limits, strict=True))
        assert out.saturated
        assert out.current is not None and math.hypot(*out.current) <= c.config.physics.current_bound + 1e-12


def test_none_predictor_predicts_the_present_and_anchored_looks_d_ahead() -> None:
    none, anchored = _controller("none"), _controller()
    for c in (none, anchored):
        out = c.step(0.0, (0.0, 20.0, 0.0), (1.0, 0.0, 0.0))
        assert out.horizon_s == 2.0
    assert none.step(0.05, (0.05, 20.0, 0.0), (1.0, 0.0, 0.0)).xi_p[0] == pytest.approx(0.05)
    ahead = anchored.step(0.05, (0.05, 20.0, 0.0), (1.0, 0.0, 0.0))
    assert ahead.xi_p[0] > 1.5  # about 2 s of coasting at ~1 m/s
    assert ahead.t_ref == pytest.approx(2.05)  # preview: t + d


def test_reset_forgets_learning_and_time() -> None:
    c = _controller()
    for k in range(50):
        c.step(0.05 * k, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    c.reset()
    assert not c.initialised
    out = c.step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))  # time may start again after a reboot
    assert out.weight_norm == 0.0


@pytest.mark.parametrize("name", ["default", "anchored"])
def test_restart_starts_from_the_next_state_and_keeps_what_was_learnt(name: str) -> None:
    c = _controller(name)
    for k in range(200):
        c.step(0.05 * k, (0.02 * k, 20.0, 0.001 * k), (0.4, 0.05, 0.01))
    learnt = c.step(10.0, (0.2, 20.0, 0.01), (0.4, 0.05, 0.01)).weight_norm
    c.restart()
    assert not c.initialised and learnt > 0.0
    out = c.step(3.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))  # time may start again, the learning is kept
    assert out.weight_norm == pytest.approx(learnt, rel=0.2)
    c.reset()
    assert c.step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0)).weight_norm != pytest.approx(learnt, rel=0.2)


def test_a_restarts_saturated_catch_up_is_not_learnt_from() -> None:
    """The first engagement learns from its first interval on; after a restart far off the path the
    parameters stand still through the rejoin and while the commands saturate (that learning resumes on
    the path after a takeover: tests/integration/test_missions.py)."""
    c = _controller("default")
    first = [c.step(0.05 * k, (0.02 * k, 20.0, 0.001 * k), (0.4, 0.05, 0.01)) for k in range(40)]
    assert first[-1].weight_norm != first[1].weight_norm  # learnt in the first rejoin
    c.restart()
    held = []
    for k in range(600):  # 30 s: the rejoin (to t = 20 s), and a vehicle that does not move (saturating)
        held.append(c.step(2.0 + 0.05 * k, (60.0, -40.0, 0.0), (0.0, 0.0, 0.0)))
    assert any(o.saturated for o in held) and {o.weight_norm for o in held} == {held[0].weight_norm}


# ---- the two-phase API and the physics model -------------------------------------------------------------

import numpy as np  # noqa: E402

from auv_npc.service.control import physics  # noqa: E402
from auv_npc.service.control.config import Damping  # noqa: E402
from auv_npc.sitl.dynamics import InfanteParams  # noqa: E402
from auv_npc.vehicles.profile import load_profile  # noqa: E402
from tests.service.control.test_physics import infante_theta  # noqa: E402

PAIR = ("default-current", "default")


def _inputs(n: int) -> list[tuple[float, tuple, tuple]]:
    rng = np.random.default_rng(0)
    return [
        (0.05 * k, (0.01 * k + rng.normal(0, 0.01), 20.0, 0.001 * k), (0.5, rng.normal(0, 0.01), 0.001))
        for k in range(n)
    ]


@pytest.mark.parametrize("name", ["default", "anchored", "paper", "none"])
def test_step_is_command_then_learn_to_the_last_bit(name: str) -> None:
    a, b = _controller(name), _controller(name)
    for t, eta, nu in _inputs(200):
        one = a.step(t, eta, nu)
        two = b.command(t, eta, nu)
        b.learn()
        assert one == two


def test_the_nn_presets_learn_before_they_command() -> None:
    """anchored keeps the first release's order: its command already holds the interval's learning."""
    a, b = _controller("anchored"), _controller("anchored")
    for t, eta, nu in _inputs(100):
        assert a.step(t, eta, nu) == b.command(t, eta, nu)  # b never calls learn: nothing is left for it


@pytest.mark.parametrize("name", ["default", "anchored"])
@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_every_preset_refuses_non_finite_input(name: str, bad: float) -> None:
    c = _controller(name)
    c.step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ControllerInputError, match="non-finite"):
        c.command(0.05, (0.0, bad, 0.0), (0.0, 0.0, 0.0))
    assert all(math.isfinite(v) for v in c.step(0.05, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0)).wrench)


def test_the_default_reports_its_estimate_for_telemetry() -> None:
    c = _controller("default")
    first = c.step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    assert first.innovation is None and first.estimate == (0.0, 20.0, 0.0, 0.0, 0.0, 0.0)
    out = c.step(0.05, (0.01, 20.0, 0.0), (0.0, 0.0, 0.0))
    assert out.estimate is not None and out.estimate_std is not None and out.innovation_std is not None
    assert out.innovation is not None and out.innovation[0] == pytest.approx(0.01)
    assert 0.0 < out.estimate[0] < 0.01  # between the model (at rest) and the report
    assert out.disturbance is not None and out.input_gain == (1.0, 1.0, 1.0) and out.timing == (0.0, 0.0)
    assert _controller("default").config.estimator is not None
    assert _controller("anchored").step(0.0, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0)).estimate is None


def test_a_lost_message_is_bridged_by_the_model() -> None:
    c = _controller("default")
    for k in range(40):
        c.step(0.05 * k, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))
    out = c.step(0.05 * 39 + 0.5, (0.0, 20.0, 0.0), (0.0, 0.0, 0.0))  # nine reports lost
    assert all(math.isfinite(v) for v in (*out.wrench, *out.xi_p, *out.estimate))  # type: ignore[misc]
    assert abs(out.estimate[0]) < 0.5  # type: ignore[index]


def _fly_physics_plant(
    config, disturbance: np.ndarray, seconds: float, water: tuple[float, float] = (0.0, 0.0)
) -> np.ndarray:
    """The features' own model as the plant (exact INFANTE), plus a constant body-frame acceleration, in
    water moving at `water` (north, east)."""
    path = CirclePath()
    c = Controller(config, path)
    theta = infante_theta(InfanteParams())
    gim = 1.0 / np.array(InfanteParams().inertia)
    state = np.array([0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    sent: list[tuple[float, float, float]] = []
    steps, lag = round(seconds / 0.05), config.delay_steps
    errors = []
    for k in range(steps):
        t = 0.05 * k
        out = c.step(t, tuple(state[:3]), tuple(state[3:6]))
        sent.append(out.wrench)
        applied = np.array([sent[k - lag] if k >= lag else (0.0, 0.0, 0.0)] * 5)
        nxt = np.empty(9)
        physics.rollout(theta, gim, disturbance, 0.0, np.array(water), state, applied, np.full(5, 0.01), nxt)
        state = nxt
        ref = path.sample(t + 0.05).eta
        errors.append(math.hypot(state[0] - ref[0], state[1] - ref[1]))
    return np.array(errors)


def test_the_prediction_error_feedback_removes_a_constant_disturbance() -> None:
    """A thruster offset the model does not have (0.02 m/s^2 surge, -0.015 sway, 0.004 rad/s^2 yaw): with
    the disturbance observer the error vanishes; without it the offset stays in the prediction."""
    offset = np.array([0.02, -0.015, 0.004])
    base = preset("default", estimator=None)
    with_observer = _fly_physics_plant(base, offset, 150.0)[2000:]
    without = _fly_physics_plant(
        base.replace(physics=replace(base.physics, observer_bandwidth=0.0)), offset, 150.0
    )
    assert np.sqrt(np.mean(with_observer**2)) < 1e-6  # measured 1.7e-9 m
    assert np.sqrt(np.mean(without[2000:] ** 2)) > 0.02  # measured 0.037 m
    # the current model's cost: on the circle it takes the offset, turning with the hull, for a current
    # that turns, and chases it (docs/controller.md, "Current model")
    as_current = _fly_physics_plant(preset("default-current", estimator=None), offset, 150.0)[2000:]
    assert 1e-6 < np.sqrt(np.mean(as_current**2)) < 0.005  # measured 0.0049 m (0.0011 m learning y itself)


def test_without_the_current_model_a_share_moves_nothing() -> None:
    """current_share acts only with the current model (L_c > 0): with the thruster offset's innovations,
    default given a share flies as default, to the bit."""
    offset, base = np.array([0.02, -0.015, 0.004]), preset("default", estimator=None)
    shared = base.replace(physics=replace(base.physics, current_share=0.3))
    np.testing.assert_array_equal(
        _fly_physics_plant(shared, offset, 30.0), _fly_physics_plant(base, offset, 30.0)
    )


def _in_water(config) -> float:  # type: ignore[no-untyped-def]
    """RMS position after 100 s on the features' own plant in water at 0.2 m/s north."""
    return float(np.sqrt(np.mean(_fly_physics_plant(config, np.zeros(3), 200.0, (0.2, 0.0))[2000:] ** 2)))


def test_the_current_model_carries_the_water_across_the_horizon() -> None:
    """Water moving at 0.2 m/s north on the features' own plant at d = 4 s, the learning starting from the
    profile's damping as the service's does: the current observer finds the water, and the prediction that
    carries it tracks better than d_hat held in the body frame."""
    damping = Damping.from_coefficients(load_profile("infante").planar_coefficients())
    errors = {name: _in_water(preset(name, estimator=None, delay=4.0, damping=damping)) for name in PAIR}
    assert errors["default-current"] < 0.5 * errors["default"], errors  # measured 0.027 and 0.097 m


def test_a_model_learnt_from_nothing_finds_the_water() -> None:
    """Without a damping to start from, d_hat holds the missing drag a while before the learning can, and
    y - d_hat leaves the learning less to learn from. With the water's steps taken out of d_hat the current
    model still beats default's d_hat, and learning past the observer costs little (docs/controller.md,
    "Learning past the observer"; without the share it cost 0.149 against 0.051 m)."""
    config = preset("default-current", estimator=None, delay=4.0)
    plain = config.replace(physics=replace(config.physics, learn_past_observer=False))
    current = _in_water(config)
    assert current < 0.5 * _in_water(preset("default", estimator=None, delay=4.0))  # measured 0.050, 0.116 m
    assert current < 1.3 * _in_water(plain)  # measured 0.050 and 0.044 m
