"""ArduSub's input hold as the vehicle tells it: the STATUSTEXTs its joystick's input_hold_set answers with.

input_hold_set (button 8 of ArduSub's default map), pressed armed, keeps the pilot's x, y and z of that
moment (each beyond 50 of neutral) and adds them to every MANUAL_CONTROL after it, a controller's too, until
it is pressed again with the sticks at rest or the vehicle disarms (ArduSub/joystick.cpp,
handle_jsbutton_press and transform_manual_control_to_rc_override; clear_input_hold on disarm). It says so
in a text at severity INFO, and nothing streams it.
"""

from __future__ import annotations

INPUT_HOLD_SET = "#Input Hold Set"
INPUT_HOLD_DISABLED = "#Input Hold Disabled"


def input_hold_from_text(text: str) -> bool | None:
    """True: a hold is set; False: it was cleared; None: the text is not about the input hold."""
    said = text.rstrip("\x00").strip()
    if said == INPUT_HOLD_SET:
        return True
    if said == INPUT_HOLD_DISABLED:
        return False
    return None
