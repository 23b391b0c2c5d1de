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


def _straight(
    seconds: float, scale: float = 1.0, outage: tuple[float, float] = (0.0, 0.0)
) -> tuple[FixFusion, float]:
    """North at SPEED for `seconds`, the DVL reading `scale` times the speed, no fixes during `outage`."""
    rng = random.Random(5)
    fusion = FixFusion(FixFusionConfig(), 0.0, 0.0)
    pending: list[tuple[float, float, float]] = []
    north = 0.0
    for k in range(round(seconds / PERIOD) + 1):
        t = k * PERIOD
        north, _, _ = fusion.update(t, 0.0, (SPEED * scale, 0.0))
        if k % 20 == 0 and not outage[0] <= t < outage[1]:
            pending.append((t + 0.5, SPEED * t + rng.gauss(0, 0.3), rng.gauss(0, 0.3)))
        while pending and pending[0][0] <= t + 1e-9:
            fusion.fix(*pending.pop(0))
    return fusion, abs(north - SPEED * seconds)


def test_a_dvl_scale_error_is_held_by_the_fixes_and_an_outage_recovered() -> None:
    fusion, error = _straight(600.0, scale=1.02)  # 2 % too fast: 6 m of dead reckoning over the run
    assert error < 0.4 and fusion.refused < 0.05 * (fusion.used + fusion.refused)
    fusion, error = _straight(900.0, scale=1.02, outage=(300.0, 600.0))  # 300 s without a fix
    assert error < 0.6 and fusion.used > 500


def test_fixes_refused_in_a_row_reset_the_estimate_and_a_gap_restarts_from_the_autopilot() -> None:
    fusion = FixFusion(FixFusionConfig(), 0.0, 0.0)
    for k in range(200):
        fusion.update(k * PERIOD, 0.0, (0.0, 0.0))
    for k in range(5):  # the vehicle is 20 m from where the estimate says, say five fixes in a row
        for j in range(20):
            fusion.update(10.0 + k + j * PERIOD, 0.0, (0.0, 0.0))
        fusion.fix(10.0 + k + 0.95, 20.0, 0.0)
    assert fusion.refused == 5 and fusion.resets == 1
    assert fusion.update(16.0, 0.0, (0.0, 0.0))[0] == pytest.approx(20.0, abs=0.1)
    intake = FixIntake(FixFusionConfig())
    intake.add(500_000, 0.0, 0.0)
    intake.pose(1.0, (0.0, 0.0, 0.0), (0.5, 0.0, 0.0))
    intake.fuse()
    # 60 s without a state (a takeover, a lost link): the pose starts again from the autopilot's
    assert intake.pose(61.0, (30.0, 10.0, 0.0), (0.5, 0.0, 0.0))[:2] == pytest.approx((30.0, 10.0))
