"""A current that changes: a mean that turns at a steady rate, plus gusts. Pure, seeded.

The current is the water's velocity over ground, earth frame (north, east), uniform in space (irrotational).
It is held over each control period. The plant works in the velocity relative to the water (eq. (1)). With a
current that changes, Fossen's equations gain a term M_RB nu_c_dot, which this plant leaves out. For a
neutrally buoyant hull the pressure that accelerates the water (the Froude-Krylov force, which Fossen's form
does not carry) cancels it: the hull moves with the water. Here it is small anyway: a 0.15 m/s current
turning 90 deg in 400 s changes by 6e-4 m/s^2, and gusts of 0.05 m/s over 10 s by about 5e-3 m/s^2, against
the 0.02-0.04 m/s^2 of Example 5's turn.

Gusts: each component a first-order Gauss-Markov process, g(k+1) = a g(k) + sqrt(1 - a^2) sigma w(k), with
a = exp(-T_s / tau): stationary, standard deviation sigma, correlation time tau.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

from auv_npc.sitl.dynamics import Environment

WATER_PERIOD_S = 0.05  # the SITL holds the current over this, as the offline loop over its control period


@dataclass(frozen=True)
class Water:
    speed: float = 0.0  # m/s, the mean current's speed
    towards: float = 0.0  # deg, where the mean current flows at t = 0 (0 north, 90 east)
    turn_rate: float = 0.0  # deg/s, how fast the mean current's direction turns (positive clockwise)
    gust: float = 0.0  # m/s, standard deviation of each gust component
    gust_time: float = 10.0  # s, the gusts' correlation time
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("speed", "towards", "turn_rate", "gust", "gust_time"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"water {name} must be finite, got {getattr(self, name)}")
        if self.speed < 0 or self.gust < 0 or self.gust_time <= 0:
            raise ValueError(
                f"water speed and gust must be >= 0 and gust time > 0, got {self.speed}, {self.gust}, "
                f"{self.gust_time}"
            )

    @property
    def is_still(self) -> bool:
        return self.speed == 0.0 and self.gust == 0.0

    def mean(self, t: float) -> tuple[float, float]:
        heading = math.radians(self.towards + self.turn_rate * t)
        return (self.speed * math.cos(heading), self.speed * math.sin(heading))


class WaterClock:
    """The current period by period: the mean at the period's start plus the gusts' next sample."""

    def __init__(self, water: Water, period: float) -> None:
        self.water = water
        self._a = math.exp(-period / water.gust_time)
        self._b = math.sqrt(1.0 - self._a * self._a) * water.gust
        self._rng = random.Random(water.seed)
        # the gusts start from their stationary spread, so the first period is as gusty as the rest
        self._gust = (self._rng.gauss(0.0, water.gust), self._rng.gauss(0.0, water.gust))

    def at(self, t: float) -> tuple[float, float]:
        """The current over the period starting at t; call once per period, in order."""
        north, east = self.water.mean(t)
        current = (north + self._gust[0], east + self._gust[1])
        a, b, rng = self._a, self._b, self._rng
        self._gust = (
            a * self._gust[0] + b * rng.gauss(0.0, 1.0),
            a * self._gust[1] + b * rng.gauss(0.0, 1.0),
        )
        return current


class WaterSchedule:
    """The SITL's current at each physics step: constant, or the moving water's, drawn per period."""

    def __init__(self, env: Environment, water: Water) -> None:
        self._constant = (env.current_north, env.current_east)
        self._clock = None if water.is_still else WaterClock(water, WATER_PERIOD_S)
        self._next = 0.0
        self.current: tuple[float, float] | None = None  # None: the environment's constant current

    def advance(self, t: float) -> tuple[float, float] | None:
        if self._clock is not None and t >= self._next - 1e-9:
            north, east = self._clock.at(t)
            self.current = (self._constant[0] + north, self._constant[1] + east)
            self._next = round(self._next + WATER_PERIOD_S, 9)
        return self.current
