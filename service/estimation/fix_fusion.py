"""Position from the DVL, the compass and late USBL fixes, each at its own time; the compass's bias learnt.

A three-state extended Kalman filter on x = (north, east, b). The position is dead-reckoned on the DVL's
body velocity rotated by the compass heading less its bias b:
p_dot = R(psi_m - b) nu. A fix measured at t_m updates the state of t_m, kept in a short history, and the
stored inputs carry it to now again. A fix arrives `latency` after t_m, a sensor setting. A fix whose
innovation is beyond the gate (chi-square in two degrees of freedom) is refused. The bias is observable
while the vehicle moves: a wrong b turns the dead-reckoned track, and the fixes do not. Pure: no I/O, no
clock.

It stands in front of the controller's own estimator. Where the vehicle reports raw fixes, the pose given
to the controller is (north, east, psi_m - b), not the autopilot's position.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FixFusionConfig:
    """The sensors' noise and timing, as the vehicle's sensor settings give them."""

    fix_std: float = 0.3  # m, each axis
    latency: float = 0.5  # s from a fix's measurement to its arrival
    velocity_std: float = 0.02  # m/s, the DVL's noise on each axis
    gate: float = 4.0  # sigma: a fix further than this from the estimate is refused
    bias_std_deg: float = 5.0  # the compass bias's prior
    bias_walk_deg: float = 0.005  # deg / sqrt(s): how fast the bias may wander
    # m / sqrt(s): what the DVL's correlated errors (a scale error, a misalignment) add to the dead
    # reckoning; without it a 2 % DVL scale error put the estimate 0.75 m off and refused good fixes
    position_walk: float = 0.015
    history_s: float = 3.0  # how far back a fix may be measured
    reset_after: float = 5.0  # fixes refused in a row before the estimate is reset to the next one

    def __post_init__(self) -> None:
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"fix fusion {name} must be >= 0 and finite, got {value}")
        if self.fix_std <= 0 or self.gate <= 0 or self.history_s <= self.latency or self.reset_after < 1:
            raise ValueError(
                "fix_std and gate must be > 0, history_s longer than the latency, reset_after >= 1"
            )


@dataclass
class _Step:
    t: float
    x: np.ndarray  # north, east, b after this step
    p: np.ndarray  # its covariance
    heading: float  # the compass's psi_m over the step that ended here
    velocity: tuple[float, float]  # the DVL's u, v over it


class FixFusion:
    def __init__(self, config: FixFusionConfig, north: float, east: float) -> None:
        self.c = config
        sb = math.radians(config.bias_std_deg)
        self._history: deque[_Step] = deque()
        self._last = _Step(
            -math.inf, np.array([north, east, 0.0]), np.diag([1.0, 1.0, sb * sb]), 0.0, (0.0, 0.0)
        )
        self.used = self.refused = 0
        self.refused_in_a_row = 0
        self.resets = 0

    @property
    def last_t(self) -> float:
        return self._last.t

    def reset(self, north: float, east: float, t: float | None = None) -> None:
        """Position to (north, east) at the fix's uncertainty, keeping what was learnt of the bias: after a
        gap in the states (at t, the state's time: nothing dead-reckoned across the gap), or when the fixes
        have refused the estimate for a while (as EKF3 resets)."""
        x = self._last.x.copy()
        x[0], x[1] = north, east
        p = np.zeros((3, 3))
        p[0, 0] = p[1, 1] = self.c.fix_std**2
        p[2, 2] = self._last.p[2, 2]
        when = self._last.t if t is None else t
        self._last = _Step(when, x, p, self._last.heading, self._last.velocity)
        self._history.clear()
        self.refused_in_a_row = 0
        self.resets += 1

    @property
    def bias(self) -> float:
        """The compass bias, rad: the compass reads the heading plus this."""
        return float(self._last.x[2])

    def update(self, t: float, heading: float, velocity: tuple[float, float]) -> tuple[float, float, float]:
        """Dead-reckon to t on the compass heading and the DVL velocity; the pose (north, east, psi)."""
        last = self._last
        if math.isfinite(last.t) and t > last.t:
            last = self._propagate(last, t, heading, velocity)
        else:
            last = _Step(t, last.x.copy(), last.p.copy(), heading, velocity)
        self._last = last
        self._history.append(last)
        while self._history and self._history[0].t < t - self.c.history_s:
            self._history.popleft()
        return (float(last.x[0]), float(last.x[1]), heading - float(last.x[2]))

    def fix(self, t_arrival: float, north: float, east: float) -> bool:
        """A USBL fix that arrived at t_arrival; False if it was refused (beyond the gate, or too old)."""
        t_m = t_arrival - self.c.latency
        steps = list(self._history)
        k = next((i for i in range(len(steps) - 1, -1, -1) if steps[i].t <= t_m + 1e-9), None)
        if k is None:
            self.refused += 1
            return False
        then = steps[k]
        y = np.array([north - then.x[0], east - then.x[1]])
        s = then.p[:2, :2] + np.eye(2) * self.c.fix_std**2
        if float(y @ np.linalg.solve(s, y)) > self.c.gate**2:
            self.refused += 1
            self.refused_in_a_row += 1
            if self.refused_in_a_row >= self.c.reset_after:
                self.reset(north, east)
            return False
        self.refused_in_a_row = 0
        gain = then.p[:, :2] @ np.linalg.inv(s)
        fixed = _Step(
            then.t, then.x + gain @ y, (np.eye(3) - gain @ _H) @ then.p, then.heading, then.velocity
        )
        replayed = [fixed]
        for later in steps[k + 1 :]:
            replayed.append(self._propagate(replayed[-1], later.t, later.heading, later.velocity))
        self._history = deque(steps[:k] + replayed)
        self._last = replayed[-1]
        self.used += 1
        return True

    def _propagate(self, last: _Step, t: float, heading: float, velocity: tuple[float, float]) -> _Step:
        dt = t - last.t
        psi = heading - last.x[2]
        c, s = math.cos(psi), math.sin(psi)
        u, v = velocity
        x = last.x.copy()
        x[0] += dt * (c * u - s * v)
        x[1] += dt * (s * u + c * v)
        f = np.eye(3)
        # d(R(psi_m - b) nu)/db = -dR/dpsi nu
        f[0, 2] = -dt * (-s * u - c * v)
        f[1, 2] = -dt * (c * u - s * v)
        q = np.zeros((3, 3))
        q[0, 0] = q[1, 1] = (self.c.velocity_std * dt) ** 2 + self.c.position_walk**2 * dt
        q[2, 2] = math.radians(self.c.bias_walk_deg) ** 2 * dt
        return _Step(t, x, f @ last.p @ f.T + q, heading, velocity)


_H = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
