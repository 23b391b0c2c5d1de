"""The vehicle's raw USBL fixes (GPS_RAW_INT) into the fix fusion, and the pose the controller flies on. Pure.

Until the first fix, the controller flies on the autopilot's LOCAL_POSITION_NED as before. From it on, the
pose is the fusion's (service/estimation/fix_fusion.py): dead reckoning on the reported body velocity and
the compass heading less its learnt bias, each fix fused at the time it was measured. A fix is taken to
have arrived at the first state after it was received (up to a control period late, on top of the latency
setting). The autopilot repeats its last fix at its stream rate: a fix counts once, by its time stamp.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from auv_npc.service.estimation.fix_fusion import FixFusion, FixFusionConfig


class FixIntake:
    def __init__(self, config: FixFusionConfig, enabled: bool = True) -> None:
        self.config, self.enabled = config, enabled
        self._fusion: FixFusion | None = None
        self._pending: list[tuple[float, float, float]] = []  # arrival (vehicle s), north, east
        self._last_stamp: int | None = None
        self._t: float | None = None  # the last state's vehicle time
        self.received = 0

    def add(self, stamp_us: int, north: float, east: float) -> bool:
        """A fix from GPS_RAW_INT, stamped (time_usec) on the autopilot's boot clock when it arrived there;
        False if it is the one already had, or not finite."""
        if (
            not self.enabled
            or stamp_us == self._last_stamp
            or not (math.isfinite(north) and math.isfinite(east))
        ):
            return False
        self._last_stamp = stamp_us
        self._pending.append((stamp_us / 1e6, north, east))
        self.received += 1
        return True

    @property
    def bias_deg(self) -> float | None:
        return None if self._fusion is None else math.degrees(self._fusion.bias)

    def pose(self, t: float, eta: Sequence[float], nu: Sequence[float]) -> tuple[float, float, float]:
        """The pose for the state of vehicle time t: the autopilot's until a fix came, the fusion's after.
        Call it with every state, flying or not, so that the dead reckoning never spans a gap."""
        self._t = t
        fusion = self._fusion
        if fusion is None:
            if not self._pending:
                return (eta[0], eta[1], eta[2])
            fusion = self._fusion = FixFusion(self.config, eta[0], eta[1])
        elif t - fusion.last_t > self.config.history_s:
            fusion.reset(eta[0], eta[1], t)  # a gap in the states: start again from the autopilot's position
        return fusion.update(t, eta[2], (nu[0], nu[1]))

    def fuse(self) -> None:
        """The fixes that came since the last state, each at its measurement time (off the critical path:
        the next state's pose carries them). A stamp that is not on the states' clock counts as now."""
        if self._fusion is None or self._t is None:
            return
        for arrival, north, east in self._pending:
            if not 0.0 <= self._t - arrival <= self.config.history_s:
                arrival = self._t
            self._fusion.fix(arrival, north, east)
        self._pending.clear()
