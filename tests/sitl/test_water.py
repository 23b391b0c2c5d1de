import math
import statistics

import pytest

from auv_npc.sitl.dynamics import Environment
from auv_npc.sitl.settings import PlantSettings, water
from auv_npc.sitl.water import Water, WaterClock, WaterSchedule


def test_the_mean_current_turns_at_its_rate() -> None:
    w = Water(speed=0.15, towards=0.0, turn_rate=0.225)
    assert w.mean(0.0) == pytest.approx((0.15, 0.0))
    assert w.mean(400.0) == pytest.approx((0.0, 0.15), abs=1e-12)  # 90 deg clockwise: flowing east


def test_gusts_have_their_spread_and_correlation_time_and_repeat_by_seed() -> None:
    w = Water(gust=0.05, gust_time=10.0, seed=4)
    clock = WaterClock(w, 0.05)
    north = [clock.at(0.05 * k)[0] for k in range(100_000)]
    assert statistics.pstdev(north) == pytest.approx(0.05, rel=0.15)
    lag = 200  # 10 s: the correlation falls to 1/e
    mean = statistics.fmean(north)
    cov = statistics.fmean((a - mean) * (b - mean) for a, b in zip(north, north[lag:], strict=False))
    assert cov / statistics.pvariance(north) == pytest.approx(math.exp(-1.0), abs=0.12)
    again = WaterClock(w, 0.05)
    assert [again.at(0.05 * k)[0] for k in range(50)] == north[:50]


def test_the_schedule_adds_the_constant_current_and_draws_once_a_period() -> None:
    schedule = WaterSchedule(Environment(current_north=0.1), Water(speed=0.2, towards=90.0))
    first = schedule.advance(0.0)
    assert first == pytest.approx((0.1, 0.2))
    assert schedule.advance(0.01) is first  # within the period: held
    assert WaterSchedule(Environment(), Water()).advance(0.0) is None  # still water: the environment's


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ((0.1,), "2 to 5 numbers"),
        ((-0.1, 0.0), "speed and gust must be >= 0"),
        ((0.1, 0, 0, 0.1, 0), "gust time"),
    ],
)
def test_bad_water_values_are_one_clear_error(values: tuple[float, ...], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        water(values, 0)
    with pytest.raises(ValueError, match="water"):
        PlantSettings(water=values)
