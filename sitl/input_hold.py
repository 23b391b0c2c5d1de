"""ArduSub's input hold, as its joystick code keeps it: pure, one `sticks` per MANUAL_CONTROL from its ground
station (ArduSub/joystick.cpp: k_input_hold_set in handle_jsbutton_press, the trims in
transform_manual_control_to_rc_override, clear_input_hold on disarm).

Pressed (armed, on the press only), input_hold_set keeps the previous message's x, y and z - 500, each only
beyond 50 of neutral, as trims. From then on every message's x, y and z have the trims added, except that
right after a press that engaged a hold the trims alone are flown until x, y and z come back within 50 of
neutral together. Pressed again with the sticks at rest, it clears the trims. r is never held.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.input_hold import INPUT_HOLD_DISABLED, INPUT_HOLD_SET

XYZ = tuple[int, int, int]  # MANUAL_CONTROL x, y, z (z: 0..1000, 500 neutral)
NEUTRAL: XYZ = (0, 0, 500)
_DEAD = 50  # a stick this close to neutral is not held


@dataclass
class InputHold:
    trims: XYZ = (0, 0, 0)  # x, y, z - 500
    engaged: bool = False
    reset: bool = True  # ArduSub's controls_reset_since_input_hold
    # the previous message's sticks (x_last, y_last, z_last): ArduSub's statics start at 0, so a press in
    # the first message after a boot holds z 500 below neutral
    last: XYZ = (0, 0, 0)

    def press(self) -> str | None:
        """input_hold_set pressed, armed: the text ArduSub sends, if any."""
        x, y, z = self.last
        self.trims = (_held(x), _held(y), _held(z - 500))
        was, self.engaged = self.engaged, any(self.trims)
        self.reset = not self.engaged
        if self.engaged:
            return INPUT_HOLD_SET
        return INPUT_HOLD_DISABLED if was else None

    def sticks(self, x: int, y: int, z: int) -> XYZ:
        """What ArduSub's channels are given for a message's sticks (before their 1100-1900 us limits)."""
        tx, ty, tz = self.trims
        if self.reset:
            out = (x + tx, y + ty, z + tz)
        else:
            out = (tx, ty, tz + 500)
            self.reset = abs(z - 500) < _DEAD and abs(y) < _DEAD and abs(x) < _DEAD
        self.last = (x, y, z)
        return out

    def clear(self) -> None:
        """clear_input_hold (a disarm): the trims go; ArduSub leaves its reset flag as it was."""
        self.trims, self.engaged = (0, 0, 0), False


def _held(offset: int) -> int:
    return offset if abs(offset) > _DEAD else 0
