"""What the vehicle's own estimator reports when it navigates on a DVL, a compass and a USBL. Pure, seeded.

`ideal` is the truth (today's SITL). `dvl`: the autopilot dead-reckons on a DVL's body velocity at a few Hz
(white noise, dropped samples held) rotated by a compass with a fixed bias and noise; its position drifts.
`dvl-usbl` adds position fixes at ~1 Hz that arrive a latency after they were measured, with noise and,
now and then, an outlier. The autopilot corrects its dead reckoning with each fix against the estimate it
had when the fix was measured (as EKF3 does with EK3_GPS_DELAY) and refuses a fix whose innovation is
beyond its gate (EK3_POS_I_GATE); it does not estimate the compass bias. What it reports is that estimate:
LOCAL_POSITION_NED's position, the DVL's velocity and the compass's heading.

Default sizes are the issue-22 table's: a USBL (Water Linked Underwater GPS class) at 1 Hz, 0.5 s late,
0.3 m noise, 2 % outliers of ~5 m; a DVL (Water Linked A50 class) at 5 Hz, 0.02 m/s noise, 2 % dropouts; a
3 deg compass bias with 0.5 deg noise. They are this project's choices, not a datasheet's.
"""

from __future__ import annotations

import math
import random
from collections import deque
from dataclasses import dataclass

KINDS = ("ideal", "dvl", "dvl-usbl")
RESET_AFTER_REFUSED = 5  # fixes refused in a row before the estimate is reset to one (EKF3 resets too)
Pose = tuple[float, float, float]  # north m, east m, psi rad
Body = tuple[float, float, float]  # u, v m/s, r rad/s over ground


@dataclass(frozen=True)
class NavigationSensors:
    kind: str = "ideal"
    dvl_rate: float = 5.0  # Hz
    dvl_noise: float = 0.02  # m/s, each axis
    dvl_dropout: float = 0.02  # probability a sample is lost (the last one is held)
    compass_bias: float = 3.0  # deg
    compass_noise: float = 0.5  # deg
    gyro_noise: float = 0.2  # deg/s on the yaw rate
    usbl_rate: float = 1.0  # Hz
    usbl_latency: float = 0.5  # s from measurement to arrival
    usbl_noise: float = 0.3  # m, each axis
    usbl_outlier: float = 0.02  # probability a fix is an outlier
    usbl_outlier_size: float = 5.0  # m, its error's scale
    fix_gain: float = 0.2  # the autopilot's share of each fix's innovation taken into its estimate
    gate_sigma: float = 5.0  # fixes beyond this many sigma of the fix noise are refused
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"navigation must be one of {', '.join(KINDS)}, got {self.kind!r}")
        for name in ("dvl_rate", "usbl_rate", "gate_sigma"):
            if not (getattr(self, name) > 0 and math.isfinite(getattr(self, name))):
                raise ValueError(f"navigation {name} must be positive, got {getattr(self, name)}")
        for name in ("dvl_noise", "compass_noise", "gyro_noise", "usbl_latency", "usbl_noise"):
            if not (getattr(self, name) >= 0 and math.isfinite(getattr(self, name))):
                raise ValueError(f"navigation {name} must be >= 0, got {getattr(self, name)}")
        for name in ("dvl_dropout", "usbl_outlier"):
            if not 0 <= getattr(self, name) < 1:
                raise ValueError(
                    f"navigation {name} must be a probability in [0, 1), got {getattr(self, name)}"
                )
        if not 0 < self.fix_gain <= 1 or not math.isfinite(self.compass_bias):
            raise ValueError(f"navigation fix gain must be in (0, 1], got {self.fix_gain}")


class Navigator:
    """The autopilot's estimate, advanced once per reporting period with the truth at that instant."""

    def __init__(self, sensors: NavigationSensors, start: Pose) -> None:
        self.s = sensors
        self._rng = random.Random(sensors.seed)
        self._north, self._east = start[0], start[1]
        self._velocity = (0.0, 0.0)  # the DVL's last body velocity
        self._t: float | None = None
        self._next_dvl = 0.0
        self._next_fix = 0.0
        self._truth: deque[tuple[float, float, float]] = deque()  # t, north, east: fixes measure the past
        self._estimates: deque[tuple[float, float, float]] = deque()  # t, north, east the autopilot had
        self._pending: deque[tuple[float, float, float]] = deque()  # arrival t, fix north, east
        self.fixes_used = self.fixes_refused = self.dvl_dropped = 0
        self._refused_in_a_row = 0
        self.arrived: list[tuple[float, float, float]] = []  # the raw fixes that arrived at the last update

    def update(self, t: float, truth: Pose, velocity: Body) -> tuple[Pose, Body]:
        """(reported pose, reported body velocity) at t; truth and velocity over ground are the plant's."""
        s, rng = self.s, self._rng
        heading = truth[2] + math.radians(s.compass_bias + rng.gauss(0.0, s.compass_noise))
        yaw_rate = velocity[2] + math.radians(rng.gauss(0.0, s.gyro_noise))
        if t >= self._next_dvl - 1e-9:
            self._next_dvl += 1.0 / s.dvl_rate
            if rng.random() < s.dvl_dropout:
                self.dvl_dropped += 1
            else:
                self._velocity = (
                    velocity[0] + rng.gauss(0.0, s.dvl_noise),
                    velocity[1] + rng.gauss(0.0, s.dvl_noise),
                )
        if self._t is not None:
            dt = t - self._t
            c, sn = math.cos(heading), math.sin(heading)
            u, v = self._velocity
            self._north += dt * (c * u - sn * v)
            self._east += dt * (sn * u + c * v)
        self._t = t
        if s.kind == "dvl-usbl":
            self._fixes(t, truth)
        pose = (self._north, self._east, heading)
        return pose, (self._velocity[0], self._velocity[1], yaw_rate)

    def _fixes(self, t: float, truth: Pose) -> None:
        s, rng = self.s, self._rng
        self._truth.append((t, truth[0], truth[1]))
        self._estimates.append((t, self._north, self._east))
        while self._truth and self._truth[0][0] < t - s.usbl_latency - 2.0:
            self._truth.popleft()
            self._estimates.popleft()
        if t >= self._next_fix - 1e-9:
            self._next_fix += 1.0 / s.usbl_rate
            scale = s.usbl_outlier_size if rng.random() < s.usbl_outlier else s.usbl_noise
            fix = (truth[0] + rng.gauss(0.0, scale), truth[1] + rng.gauss(0.0, scale))
            self._pending.append((t + s.usbl_latency, fix[0], fix[1]))
        self.arrived = []
        while self._pending and self._pending[0][0] <= t + 1e-9:
            arrival, north, east = self._pending.popleft()
            self.arrived.append((arrival, north, east))
            self._correct(arrival - s.usbl_latency, north, east)

    def _correct(self, measured_at: float, north: float, east: float) -> None:
        """The fix against the estimate the autopilot had when it was measured; the correction to now."""
        then = min(self._estimates, key=lambda e: abs(e[0] - measured_at))
        dn, de = north - then[1], east - then[2]
        k = self.s.fix_gain
        if math.hypot(dn, de) > self.s.gate_sigma * max(self.s.usbl_noise, 1e-6):
            self.fixes_refused += 1
            self._refused_in_a_row += 1
            if self._refused_in_a_row < RESET_AFTER_REFUSED:
                return
            k = 1.0  # refused for a while: the estimate, not the fixes, has gone; reset to the fix
        self._refused_in_a_row = 0
        self.fixes_used += 1
        self._north += k * dn
        self._east += k * de
        self._estimates = deque((te, n + k * dn, e + k * de) for te, n, e in self._estimates)


class NavigationSchedule:
    """The SITL's reported navigation: the autopilot's estimate, updated once per reporting period."""

    def __init__(self, sensors: NavigationSensors, start: Pose, period: float) -> None:
        self._navigator = None if sensors.kind == "ideal" else Navigator(sensors, start)
        self._period, self._next = period, 0.0
        self.reported: tuple[Pose, Body] | None = None  # None: the truth is reported
        self.last_fix: tuple[float, float, float] | None = None  # arrival t, north, east: GPS_RAW_INT's

    def advance(self, t: float, truth: Pose, velocity: Body) -> None:
        if self._navigator is not None and t >= self._next - 1e-9:
            self.reported = self._navigator.update(t, truth, velocity)
            if self._navigator.arrived:
                self.last_fix = self._navigator.arrived[-1]
            self._next = round(self._next + self._period, 9)

    @property
    def counts(self) -> dict[str, int]:
        n = self._navigator
        return (
            {}
            if n is None
            else {"fixes_used": n.fixes_used, "fixes_refused": n.fixes_refused, "dvl_dropped": n.dvl_dropped}
        )
