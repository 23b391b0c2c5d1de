import math

import pytest

from auv_npc.sitl.navigation import NavigationSchedule, NavigationSensors, Navigator

SPEED = 0.5  # m/s due north, no turn


def _fly(sensors: NavigationSensors, seconds: float, period: float = 0.05) -> tuple[Navigator, float]:
    """The estimate's position error after a straight run north."""
    nav = Navigator(sensors, (0.0, 0.0, 0.0))
    for k in range(round(seconds / period) + 1):
        t = k * period
        pose, _ = nav.update(t, (SPEED * t, 0.0, 0.0), (SPEED, 0.0, 0.0))
    return nav, math.hypot(pose[0] - SPEED * seconds, pose[1])


def test_dead_reckoning_drifts_sideways_by_the_compass_bias() -> None:
    quiet = NavigationSensors(kind="dvl", dvl_noise=0.0, dvl_dropout=0.0, compass_noise=0.0, compass_bias=3.0)
    _, error = _fly(quiet, 200.0)
    assert error == pytest.approx(SPEED * 200.0 * 2 * math.sin(math.radians(1.5)), rel=0.02)


def test_usbl_fixes_bound_the_drift_and_outliers_are_refused() -> None:
    sensors = NavigationSensors(kind="dvl-usbl", usbl_outlier=0.1, seed=2)
    nav, error = _fly(sensors, 400.0)
    assert error < 1.0  # dead reckoning alone would be 10.5 m off by now
    assert nav.fixes_refused >= 20 and nav.fixes_used >= 300


def test_a_late_fix_is_compared_with_the_estimate_of_its_own_time() -> None:
    # No noise, no bias: every fix agrees with the estimate it was measured against, however late.
    exact = NavigationSensors(
        kind="dvl-usbl", dvl_noise=0.0, dvl_dropout=0.0, compass_bias=0.0, compass_noise=0.0,
        usbl_noise=0.0, usbl_outlier=0.0, usbl_latency=0.5,
    )  # fmt: skip
    nav, error = _fly(exact, 30.0)
    assert error < 1e-9 and nav.fixes_used == 30 and nav.fixes_refused == 0


def test_an_estimate_gone_beyond_the_gate_is_reset_to_the_fixes() -> None:
    sensors = NavigationSensors(kind="dvl-usbl", compass_bias=30.0, usbl_outlier=0.0, seed=1)
    nav, error = _fly(sensors, 300.0)
    assert nav.fixes_refused > 0 and error < 3.0


def test_ideal_reports_nothing_of_its_own_and_bad_settings_are_refused() -> None:
    schedule = NavigationSchedule(NavigationSensors(), (0.0, 0.0, 0.0), 0.05)
    schedule.advance(0.0, (1.0, 2.0, 0.3), (0.1, 0.0, 0.0))
    assert schedule.reported is None and schedule.counts == {}
    with pytest.raises(ValueError, match="navigation must be one of"):
        NavigationSensors(kind="gps")
    with pytest.raises(ValueError, match="usbl_outlier must be a probability"):
        NavigationSensors(usbl_outlier=1.5)
