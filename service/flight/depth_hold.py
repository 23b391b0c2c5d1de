"""Holding the mission depth in MANUAL mode, through MANUAL_CONTROL z: pure, one `command` per state.

Why MANUAL and not ArduSub's ALT_HOLD: in ALT_HOLD ArduSub holds depth itself but reads the r axis as a
yaw-rate demand, not a torque; the NN controller commands torque (eq. (28)), so it flies in MANUAL, where
every axis goes straight to the thruster mixer, and closes the heave loop here.

The loop has the same input delay d as the planar axes, so it acts on a prediction: the heave model of the
vehicle profile, `inertia w_dot = Z + b + z_w w + z_ww |w| w`, integrated from the measured (z, w) through
the heave commands already sent. On that prediction, a critically damped PD towards the depth reference at
t + d, with the model's damping and the reference's acceleration fed forward. The net weight b is unknown in
truth (the profile's figure is a start): an integral of the measured depth error learns it.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from auv_npc.service.mission import DepthSample
from auv_npc.vehicles.profile import HeaveModel


@dataclass(frozen=True)
class DepthGains:
    bandwidth: float = 0.5  # rad/s, natural frequency of the predicted depth error
    damping_ratio: float = 1.0
    weight_time: float = 6.0  # s: how fast the net-weight estimate follows a standing depth error
    # m: a larger error is learnt from as this large, a rate limit (0.45 N/s on the Heavy): a vehicle at rest
    # far off, as at the start of a catch-up, counts as settled for a moment
    weight_clip: float = 0.5
    # N either side of the profile's figure the learnt weight stays in (2 kg of ballast): a vehicle held where
    # it cannot go (snagged, a held throttle) would otherwise wind it up to the thrust and keep it after
    weight_span: float = 20.0
    settled_rate: float = 0.03  # m/s: learnt only with the heave rate this close to the reference's ...
    surface: float = 0.1  # m: ... deeper than this (at the surface the hull is not all under water) ...
    # ... and with no command in flight at the thrust limit (a saturated loop's error is not its weight)


class DepthHold:
    def __init__(
        self, model: HeaveModel, z_limit: float, delay: float, period: float, gains: DepthGains = DepthGains()
    ) -> None:
        if not (z_limit > 0 and period > 0 and delay >= 0):
            raise ValueError(
                f"depth hold needs z_limit, period > 0 and delay >= 0: {z_limit}, {period}, {delay}"
            )
        self.model, self.z_limit, self.delay, self.period, self.gains = model, z_limit, delay, period, gains
        self.reset()

    def reset(self) -> None:
        """Forget everything, the learnt net weight too."""
        self.weight = self.model.buoyancy_offset  # N down: the profile's figure, then learnt
        self.restart()

    def restart(self) -> None:
        """From the next state, with nothing in flight; the learnt net weight is kept (the vehicle's own)."""
        self._sent: deque[float] = deque([0.0] * round(self.delay / self.period))  # commands still in flight
        self._last_t: float | None = None
        self._saturated = False  # a command in flight is at the thrust limit

    def predict(self, z: float, w: float) -> tuple[float, float]:
        """(z, w) when the command computed now acts: the model through the commands in flight."""
        m, h = self.model, self.period
        for force in self._sent:
            w_dot = (force + self.weight + m.z_w * w + m.z_ww * abs(w) * w) / m.inertia
            w += h * w_dot  # semi-implicit Euler: stable for this damped first-order heave at any h here
            z += h * w
        return z, w

    def command(self, t: float, z: float, w: float, ref_now: DepthSample, ref_ahead: DepthSample) -> float:
        """The heave force to send now (N down), saturated; `ref_ahead` is the reference at t + d."""
        if not all(math.isfinite(v) for v in (t, z, w)):
            raise ValueError(f"non-finite depth state: t={t}, z={z}, w={w}")
        g = self.gains
        error, settled = z - ref_now.z, abs(w - ref_now.z_dot) < g.settled_rate
        learns = settled and z > g.surface and not self._saturated
        if self._last_t is not None and t > self._last_t and learns:
            # the weight the loop carries shows as a standing error with the vehicle settled (while it moves
            # towards the aim, an error is the dive, not the weight): learn it, however far off. Learning
            # only within 0.5 m of the aim left a vehicle 8 N heavier than its profile 0.82 m off for good,
            # the PD's stiffness (inertia x bandwidth^2, 8 N/m on the Heavy) holding it there.
            learnt = min(max(error, -g.weight_clip), g.weight_clip)
            weight = self.weight + learnt * self.model.inertia / g.weight_time**2 * (t - self._last_t)
            base = self.model.buoyancy_offset
            self.weight = min(max(weight, base - g.weight_span), base + g.weight_span)
        self._last_t = t
        zp, wp = self.predict(z, w)
        m = self.model
        accel = ref_ahead.z_ddot + 2 * g.damping_ratio * g.bandwidth * (ref_ahead.z_dot - wp)
        accel += g.bandwidth**2 * (ref_ahead.z - zp)
        drag = m.z_w * wp + m.z_ww * abs(wp) * wp
        force = m.inertia * accel - drag - self.weight
        # the states to come still answer the commands in flight: one at the limit among them gates learning
        limit = self.z_limit
        self._saturated = abs(force) >= limit or any(abs(f) >= limit for f in self._sent)
        force = min(max(force, -limit), limit)
        self._sent.append(force)
        self._sent.popleft()
        return force
