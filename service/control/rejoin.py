"""A smooth rejoin of the path from where the vehicle starts, instead of a saturated lunge at it."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

from auv_npc.service.control.geometry import wrap_angle
from auv_npc.service.control.reference import Path, PathSample


def blend_cubic(tau: float) -> tuple[float, float, float]:
    """sigma(tau) = 1 - (3 tau^2 - 2 tau^3) on [0, 1] and its first two derivatives in tau.

    Leaves 1 and arrives at 0 with zero slope: the reference's velocity is continuous, its acceleration steps
    at both ends (a force step, which thrusters give at once), so the vehicle starts moving when it engages.
    """
    if tau < 0.0:
        return 1.0, 0.0, 0.0
    if tau >= 1.0:
        return 0.0, 0.0, 0.0
    return 1.0 - tau * tau * (3.0 - 2.0 * tau), -6.0 * tau * (1.0 - tau), -6.0 + 12.0 * tau


def blend(tau: float) -> tuple[float, float, float]:
    """sigma(tau) = 1 - (10 tau^3 - 15 tau^4 + 6 tau^5) on [0, 1] and its first two derivatives in tau.

    The quintic that leaves 1 and arrives at 0 with zero slope and zero curvature at both ends: the
    reference keeps continuous velocity and acceleration where the rejoin starts and where it ends.
    """
    if tau <= 0.0:
        return 1.0, 0.0, 0.0
    if tau >= 1.0:
        return 0.0, 0.0, 0.0
    t2 = tau * tau
    one = 1.0 - tau
    return (
        1.0 - t2 * tau * (10.0 - 15.0 * tau + 6.0 * t2),
        -30.0 * t2 * one * one,
        -60.0 * tau * one * (1.0 - 2.0 * tau),
    )


BLENDS = {"cubic": blend_cubic, "quintic": blend}


@dataclass(frozen=True)
class RejoinPath:
    """eta_r(t) = eta_d(t) + e(t), e(t) = sigma(tau) (e_0 + e_0_dot (t - t_start)), tau = (t - t_start) / T:
    the tracking error the vehicle starts with decays onto the path.

    e_0 = eta_0 - eta_d(t_start) and e_0_dot = eta_0_dot - eta_d_dot(t_start) are the vehicle's offset from
    the path in pose and in velocity (earth frame) when the rejoin starts. Until t_start the reference is the
    vehicle coasting on from eta_0 at eta_0_dot (at rest, if it starts at rest); from t_start + T it is the
    path. The reference's pose and velocity are continuous at both ends, and a vehicle that engages on the
    path at the path's speed (a re-engagement after a reboot) is given the path itself. The heading offset is
    wrapped once, at t_start, and then followed continuously. Derivatives are analytic, as every Path's are.

    Deviation from the first release, which blended eta_0 itself (eta_d + sigma (eta_0 - eta_d(t))): that
    reference started at rest, so a re-engagement at speed was told to stop and start again (3 m off the
    path after a reboot at d = 2 s).
    """

    path: Path
    start_pose: tuple[float, float, float]  # eta_0 at t_start
    t_start: float
    duration: float
    shape: str = "quintic"
    start_velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)  # eta_0_dot, earth frame

    def __post_init__(self) -> None:
        if not (self.duration > 0 and math.isfinite(self.duration)):
            raise ValueError(f"rejoin duration must be positive, got {self.duration}")
        if self.shape not in BLENDS:
            raise ValueError(f"rejoin shape must be one of {tuple(BLENDS)}, got {self.shape!r}")

    @functools.cached_property
    def _start(self) -> tuple[float, tuple[float, float, float], tuple[float, float, float]]:
        """The path's heading at t_start, e_0 and e_0_dot: fixed for the rejoin, so worked out once (the
        sample runs on every state, inside the state -> command path)."""
        at = self.path.sample(self.t_start)
        x0, y0, p0 = self.start_pose
        e0 = (x0 - at.eta[0], y0 - at.eta[1], wrap_angle(p0 - at.eta[2]))
        w, v = self.start_velocity, at.eta_dot
        return at.eta[2], e0, (w[0] - v[0], w[1] - v[1], w[2] - v[2])

    def sample(self, t: float) -> PathSample:
        tau = (t - self.t_start) / self.duration
        if tau >= 1.0:
            return self.path.sample(t)
        psi_start, e0, e0_dot = self._start
        s = t - self.t_start
        if tau < 0.0:  # coasting from the start pose, in the path's continuous heading
            x0, y0, _ = self.start_pose
            w = self.start_velocity
            pose = (x0 + w[0] * s, y0 + w[1] * s, psi_start + e0[2] + w[2] * s)
            return PathSample(eta=pose, eta_dot=w, eta_ddot=(0.0, 0.0, 0.0))
        base = self.path.sample(t)
        sigma, ds, dds = BLENDS[self.shape](tau)
        k1, k2 = ds / self.duration, dds / (self.duration * self.duration)
        d, d_dot, d_ddot = base.eta, base.eta_dot, base.eta_ddot  # eta_d and its derivatives
        e = (e0[0] + e0_dot[0] * s, e0[1] + e0_dot[1] * s, e0[2] + e0_dot[2] * s)  # before the blend
        k1x2 = 2.0 * k1
        return PathSample(
            eta=(d[0] + sigma * e[0], d[1] + sigma * e[1], d[2] + sigma * e[2]),
            eta_dot=(
                d_dot[0] + k1 * e[0] + sigma * e0_dot[0],
                d_dot[1] + k1 * e[1] + sigma * e0_dot[1],
                d_dot[2] + k1 * e[2] + sigma * e0_dot[2],
            ),
            eta_ddot=(
                d_ddot[0] + k2 * e[0] + k1x2 * e0_dot[0],
                d_ddot[1] + k2 * e[1] + k1x2 * e0_dot[1],
                d_ddot[2] + k2 * e[2] + k1x2 * e0_dot[2],
            ),
        )
