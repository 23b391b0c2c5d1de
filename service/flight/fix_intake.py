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
    def __init__(self, config: FixFusionConfig) -> None:
        self.config = config
        self._fusion: FixFusion | None = None
        self._pending: list[tuple[float, float]] = []
        self._last_stamp: int | None = None
        self.received = 0

    def add(self, stamp_us: int, north: float, east: float) -> bool:
        """A fix from GPS_RAW_INT; False if it is the one already had (the same time stamp)."""
        if stamp_us == self._last_stamp:
            return False
        self._last_stamp = stamp_us
        self._pending.append((north, east))
        self.received += 1
        return True

    @property
    def bias_deg(self) -> float | None:
        return None if self._fusion is None else math.degrees(self._fusion.bias)

    def pose(self, t: float, eta: Sequence[float], nu: Sequence[float]) -> tuple[float, float, float]:
        """The pose for the state of vehicle time t: the autopilot's until a fix came, the fusion's after."""
        if self._fusion is None:
            if not self._pending:
                return (eta[0], eta[1], eta[2])
            self._fusion = FixFusion(self.config, eta[0], eta[1])
        fusion = self._fusion
        pose = fusion.update(t, eta[2], (nu[0], nu[1]))
        if self._pending:
            for north, east in self._pending:
                fusion.fix(t, north, east)
            self._pending.clear()
            pose = fusion.update(t, eta[2], (nu[0], nu[1]))
        return pose
