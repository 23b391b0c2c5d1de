"""The vehicle's operator and its mode history, pure: a scripted takeover, and which mode was in force when.

The scripted operator stands in for a person at the ground station: at START it switches to STABILIZE with
the sticks at rest (and presses the joystick's gain buttons `gain_presses` times, a negative count
gain_dec: the gain stays so after the hand-back, as ArduSub's does), and after DURATION hands back in
MANUAL. The mode log answers "in which mode was the state sent that this answer is for", which pipelined
lockstep needs (answers arrive after later changes).
"""

from __future__ import annotations

import bisect
from enum import Enum

from auv_npc.protocol.ids import MODE_MANUAL, MODE_STABILIZE
from auv_npc.sitl.ardusub import SubState


class Takeover(Enum):
    BEFORE = "before"
    OPERATOR_HAS_IT = "operator_has_it"
    HANDED_BACK = "handed_back"


class ScriptedOperator:
    def __init__(self, takeover: tuple[float, float] | None, gain_presses: int = 0) -> None:
        self.takeover, self.gain_presses = takeover, gain_presses
        self.phase = Takeover.BEFORE if takeover is not None else Takeover.HANDED_BACK

    def act(self, t: float, sub: SubState) -> bool:
        """Take over or hand back at t; True when the operator has just taken over (thrust stops at once)."""
        if self.takeover is None or self.phase is Takeover.HANDED_BACK:
            return False
        start, duration = self.takeover
        if self.phase is Takeover.BEFORE and t >= start - 1e-9:
            self.phase = Takeover.OPERATOR_HAS_IT
            sub.set_mode(MODE_STABILIZE)
            sub.events.append("Operator takeover: STABILIZE")
            for _ in range(abs(self.gain_presses)):
                sub.step_gain(1 if self.gain_presses > 0 else -1)
            return True
        if self.phase is Takeover.OPERATOR_HAS_IT and t >= start + duration - 1e-9:
            self.phase = Takeover.HANDED_BACK
            sub.set_mode(MODE_MANUAL)
            sub.events.append("Operator hands back: MANUAL")
        return False


class ModeLog:
    def __init__(self) -> None:
        self._changes: list[tuple[float, int]] = []  # (simulated time, mode) at each change

    def note(self, t: float, mode: int) -> None:
        if not self._changes or self._changes[-1][1] != mode:
            self._changes.append((t, mode))

    def at(self, t: float, current: int) -> int:
        """The mode a state delivered at t was sent in: a change at t comes after that instant's delivery."""
        i = bisect.bisect_left(self._changes, (t - 1e-9, -1)) - 1
        return self._changes[i][1] if i >= 0 else current
