import math

import pytest

from auv_npc.service.control.config import PRESETS, ControllerConfig, PhysicsConfig, preset


def test_presets_follow_the_docs() -> None:
    paper, default = PRESETS["paper"], PRESETS["anchored"]
    assert (paper.identifier, paper.predictor, paper.reference_timing) == ("paper", "paper", "t")
    assert (paper.gamma, paper.mu, paper.saturation) == (6.0, 0.3, None)
    assert (default.identifier, default.predictor, default.reference_timing) == (
        "series_parallel",
        "anchored",
        "preview",
    )
    assert (default.gamma, default.mu, default.saturation) == (0.2, 0.3, (2000.0, 2000.0, 2000.0))
    for p in (PRESETS[name] for name in ("paper", "anchored", "none", "oracle")):
        assert p.model == "nn" and p.order == "learn_first" and p.estimator is None and p.rejoin_s == 0
        assert (p.a1, p.a2, p.lambda1, p.k_r, p.sigmoid_gain, p.ts, p.weight_signal) == (
            -3.0,
            -2.0,
            2.0,
            8.0,
            0.5,
            0.05,
            "y_tilde",
        )
    assert PRESETS["none"] == default.replace(predictor="none")
    assert PRESETS["oracle"] == default.replace(predictor="oracle")


def test_the_default_is_the_robust_design() -> None:
    d = PRESETS["default"]
    assert (d.model, d.order, d.predictor, d.reference_timing) == (
        "physics",
        "command_first",
        "anchored",
        "preview",
    )
    assert d.estimator is not None and d.rejoin_s > 0
    assert (d.lambda1, d.k_r) == (1.0, 2.0)
    assert d.saturation == (2000.0, 2000.0, 2000.0)
    assert d.physics.current_bandwidth == 0  # the current model is default-current's (issue 22)
    assert PRESETS["default-current"] == d.replace(
        physics=PhysicsConfig(current_bandwidth=2.0, learn_past_observer=True, current_share=0.3)
    )
    assert PRESETS["default-linear"] == d.replace(actuators="linear")


def test_physics_options_are_checked() -> None:
    with pytest.raises(ValueError, match="forgetting"):
        PhysicsConfig(forgetting=1.5)
    with pytest.raises(ValueError, match="gain bounds"):
        PhysicsConfig(gain_bounds=(1.2, 2.0))
    with pytest.raises(ValueError, match="timing candidates"):
        PhysicsConfig(timing_candidates=())
    with pytest.raises(ValueError, match="timing candidates"):
        PhysicsConfig(timing_candidates=((0.1, -0.2),))
    with pytest.raises(ValueError, match="physics model"):
        ControllerConfig(estimator=PRESETS["default"].estimator)
    for bad in ({"current_bandwidth": -1.0}, {"current_bound": 0.0}, {"current_bandwidth": math.nan}):
        with pytest.raises(ValueError, match="current_b"):
            PhysicsConfig(**bad)
    for share in (-0.1, 1.0, math.nan):
        with pytest.raises(ValueError, match="current_share"):
            PhysicsConfig(current_share=share)


@pytest.mark.parametrize("delay", [-0.05, -1.0])
def test_negative_delay_is_refused(delay: float) -> None:
    with pytest.raises(ValueError, match=">= 0"):
        ControllerConfig(delay=delay)


@pytest.mark.parametrize("delay", [0.07, 1.01, 2.025])
def test_delay_that_is_not_a_multiple_of_the_period_is_refused(delay: float) -> None:
    with pytest.raises(ValueError, match="whole number of control periods"):
        ControllerConfig(delay=delay)


def test_multiples_of_the_period_are_accepted() -> None:
    assert ControllerConfig(delay=0.0).delay_steps == 0
    assert ControllerConfig(delay=2.0).delay_steps == 40
    assert ControllerConfig(delay=0.15).delay_steps == 3


def test_nan_and_non_hurwitz_options_are_refused() -> None:
    with pytest.raises(ValueError, match="finite"):
        ControllerConfig(gamma=float("nan"))
    with pytest.raises(ValueError, match="Hurwitz"):
        ControllerConfig(a1=1.0)
    with pytest.raises(ValueError, match="predictor"):
        ControllerConfig(predictor="crystal-ball")  # type: ignore[arg-type]


def test_unknown_preset_names_the_choices() -> None:
    with pytest.raises(ValueError, match="default, default-current, default-linear, anchored, paper"):
        preset("fast")
