"""ArduSub's pilot gain as the vehicle tells it: the STATUSTEXT its joystick's gain buttons answer with, and
the NAMED_VALUE_FLOAT "PilotGain" it streams.

ArduSub scales MANUAL_CONTROL's sticks by a pilot gain (0.4 x gain for x, y and r, 0.8 x gain for z) that
its joystick's buttons change in flight: gain_inc and gain_dec answer "#Gain is 50%", gain_toggle
"#Gain: 50%" (ArduSub/joystick.cpp, handle_jsbutton_press: "%2.0f%%" of the gain x 100, severity INFO).
ArduSub also sends its gain as NAMED_VALUE_FLOAT "PilotGain" in its EXTENDED_STATUS stream (SRn_EXT_STAT,
2 Hz by default; GCS_Mavlink.cpp send_info), which a service that missed a text or started after the buttons
were pressed still hears. A service that computes its sticks through the thrust chain follows what these say.
"""

from __future__ import annotations

import math
import re

GAIN_TOLERANCE = 0.01  # two pilot gains within this are one (the text carries whole percent)
# ArduSub's default_js_buttons: gain_inc on button 11, gain_dec on button 12 (their unshifted functions)
GAIN_INC_BUTTON, GAIN_DEC_BUTTON = 11, 12
PILOT_GAIN_NAME = "PilotGain"  # the NAMED_VALUE_FLOAT ArduSub's send_info gives the gain under
_GAIN_TEXT = re.compile(r"#Gain(?: is|:) *(\d{1,3})%")


def gain_text(gain: float) -> str:
    """What ArduSub sends after a gain_inc or gain_dec."""
    return f"#Gain is {gain * 100.0:2.0f}%"


def gain_from_text(text: str) -> float | None:
    """The gain a vehicle's STATUSTEXT reports; None if none, or one outside ArduSub's [0.1, 1]."""
    match = _GAIN_TEXT.fullmatch(text.strip())
    if match is None:
        return None
    gain = int(match.group(1)) / 100.0
    return gain if 0.1 <= gain <= 1.0 else None


def gain_from_named_value(name: str, value: float) -> float | None:
    """The gain a vehicle's NAMED_VALUE_FLOAT reports; None if it is not the pilot gain, or not a number in
    ArduSub's [0.1, 1] (float32 on the wire: 0.1 may arrive a hair either side)."""
    if name != PILOT_GAIN_NAME or not math.isfinite(value) or not 0.1 - 1e-6 <= value <= 1.0 + 1e-6:
        return None
    return value
