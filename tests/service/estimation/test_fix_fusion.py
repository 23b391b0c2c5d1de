import math
import random

import pytest

from auv_npc.service.estimation.fix_fusion import FixFusion, FixFusionConfig
from auv_npc.service.flight.fix_intake import FixIntake

SPEED, PERIOD = 0.5, 0.05


def _run(bias_deg: float, seconds: float, latency: float = 0.5, outliers: float = 0.0) -> FixFusion:
    """A straight run north on a compass reading `bias_deg` too much; a fix every second, `latency` late."""
    rng = random.Random(1)
    fusion = FixFusion(FixFusionConfig(latency=latency), 0.0, 0.0)
    pending: list[tuple[float, float, float]] = []
    for k in range(round(seconds / PERIOD) + 1):
        t = k * PERIOD
        fusion.update(t, math.radians(bias_deg), (SPEED, 0.0))
        if k % 20 == 0:
            big = rng.random() < outliers
            pending.append((t + latency, SPEED * t + (8.0 if big else rng.gauss(0, 0.3)), rng.gauss(0, 0.3)))
        while pending and pending[0][0] <= t + 1e-9:
            arrival, north, east = pending.pop(0)
            fusion.fix(arrival, north, east)
    return fusion


def test_the_compass_bias_is_learnt_while_moving() -> None:
    fusion = _run(3.0, 300.0)
    assert math.degrees(fusion.bias) == pytest.approx(3.0, abs=0.5)
    north, east, psi = fusion.update(300.0 + PERIOD, math.radians(3.0), (SPEED, 0.0))
    assert abs(east) < 0.3 and abs(north - SPEED * 300.05) < 0.3 and abs(psi) < math.radians(0.5)


def test_a_late_fix_updates_the_past_not_the_present() -> None:
    # fixes 0.5 s late taken as fresh would pull the estimate 0.25 m back along the track every time
    fusion = _run(0.0, 100.0, latency=0.5)
    north, _, _ = fusion.update(100.0 + PERIOD, 0.0, (SPEED, 0.0))
    assert abs(north - SPEED * 100.05) < 0.15


def test_outliers_are_refused_by_their_innovation() -> None:
    fusion = _run(0.0, 200.0, outliers=0.1)
    assert fusion.refused >= 10 and fusion.used >= 170


def test_a_bad_setting_is_refused() -> None:
    with pytest.raises(ValueError, match="fix_std"):
        FixFusionConfig(fix_std=0.0)
    with pytest.raises(ValueError, match="latency must be >= 0"):
        FixFusionConfig(latency=-1.0)


def test_the_intake_counts_a_fix_once_and_flies_on_the_autopilot_until_one_came() -> None:
    intake = FixIntake(FixFusionConfig())
    assert intake.pose(0.0, (1.0, 2.0, 0.1), (0.0, 0.0, 0.0)) == (1.0, 2.0, 0.1)
    assert intake.add(1_000_000, 1.0, 2.0) and not intake.add(1_000_000, 1.0, 2.0)
    assert intake.received == 1 and intake.bias_deg is None
    pose = intake.pose(1.0, (1.0, 2.0, 0.1), (0.0, 0.0, 0.0))
    assert pose[:2] == pytest.approx((1.0, 2.0), abs=0.01) and intake.bias_deg is not None
