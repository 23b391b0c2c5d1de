"""ArduSub's behaviour towards a ground station, as far as the service depends on it. Pure: no I/O, no clock.

MANUAL_CONTROL moves the vehicle only when armed, in MANUAL mode, and sent from SYSID_MYGCS; the pilot-input
failsafe (FS_PILOT_INPUT, FS_PILOT_TIMEOUT) is emulated since ArduSub's own SITL compiles it out. Its buttons
act as ArduSub's default joystick map gives them (below).
"""

from __future__ import annotations

import dataclasses
import math
from collections import Counter
from dataclasses import dataclass, field

from auv_npc.protocol.ids import (
    MAV_SEVERITY_CRITICAL,
    MAV_SEVERITY_INFO,
    MAV_SEVERITY_WARNING,
    MODE_ALT_HOLD,
    MODE_MANUAL,
    MODE_STABILIZE,
)
from auv_npc.protocol.pilot_gain import GAIN_DEC_BUTTON, GAIN_INC_BUTTON, gain_text
from auv_npc.sitl.input_hold import NEUTRAL, XYZ, InputHold
from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS, boot_gain, gain_bounds, stepped_gain
from auv_npc.vehicles.thrust_chain import ThrustChain

MODES = frozenset({MODE_STABILIZE, MODE_ALT_HOLD, MODE_MANUAL})  # the modes this vehicle has

FS_PILOT_DISABLED, FS_PILOT_WARN, FS_PILOT_DISARM = 0, 1, 2
LOST_MANUAL_CONTROL = "Lost manual control"  # ArduSub/failsafe.cpp, failsafe_pilot_input_check

# ArduSub's default joystick map (ArduSub/joystick.cpp, default_js_buttons; BTNn_FUNCTION is not modelled):
# the functions a pilot's buttons have that the service sees, the input hold among them. While the shift
# button is held, 11 and 12 trim the pitch instead of stepping the gain (the trim is not modelled: the hull
# takes no pitch input).
MODE_BUTTONS = {1: MODE_MANUAL, 2: MODE_ALT_HOLD, 3: MODE_STABILIZE}
DISARM_BUTTON, SHIFT_BUTTON, ARM_BUTTON, INPUT_HOLD_BUTTON = 4, 5, 6, 8
GAIN_STEPS = {GAIN_INC_BUTTON: 1, GAIN_DEC_BUTTON: -1}

# Parameters the vehicle answers for, with ArduSub's defaults; SIM_* are this SITL's link model.
DEFAULT_PARAMS: dict[str, float] = {
    "SYSID_THISMAV": 1.0,
    "SYSID_MYGCS": 255.0,
    "FS_PILOT_INPUT": float(FS_PILOT_WARN),
    "FS_PILOT_TIMEOUT": 3.0,
    "SIM_UPLINK_DLY": 0.0,
    "SIM_DNLINK_DLY": 0.0,
    "SIM_JITTER": 0.0,
    "SIM_LOSS": 0.0,
    "SIM_DUP": 0.0,
    "SIM_REORDER": 0.0,
    "SIM_UP_LOSS": 0.0,
    # ArduSub's default frame, 1 (Vectored: a BlueROV2); the SITL sets its profile's frame over it
    "FRAME_CONFIG": 1.0,
    # The pilot gain MANUAL_CONTROL is scaled by (JS_GAIN_DEFAULT: the SITL sets its profile's), its bounds
    # and the throttle's own gain: ArduSub's defaults
    **JOYSTICK_DEFAULTS,
}
INTEGER_PARAMS = {"SYSID_THISMAV", "SYSID_MYGCS", "FS_PILOT_INPUT", "FRAME_CONFIG", "JS_GAIN_STEPS"}


@dataclass
class SubState:
    params: dict[str, float] = field(default_factory=lambda: dict(DEFAULT_PARAMS))
    armed: bool = False
    mode: int = MODE_MANUAL
    last_pilot_input: float | None = None  # sim time of the last accepted MANUAL_CONTROL
    failsafe: bool = False
    ignored: Counter[str] = field(default_factory=Counter)
    applied: int = 0
    failsafes: int = 0
    events: list[str] = field(default_factory=list)  # STATUSTEXTs to send
    pilot_gain: float | None = None  # set by the joystick's gain buttons since boot; None: the boot gain
    buttons: int = 0  # the last MANUAL_CONTROL's buttons from the ground station (a press is an edge)
    hold: InputHold = field(default_factory=InputHold)  # the pilot's input hold (sitl/input_hold.py)
    sticks: XYZ = NEUTRAL  # the last MANUAL_CONTROL's x, y, z as ArduSub flies them: the hold added

    @property
    def in_manual(self) -> bool:
        return self.mode == MODE_MANUAL

    @property
    def sysid(self) -> int:
        return int(self.params["SYSID_THISMAV"])

    def manual_control_gate(
        self, t: float, source_system: int, target: int, buttons: int = 0, sticks: XYZ = NEUTRAL
    ) -> str | None:
        """None if the command is to act (with `self.sticks`), else the reason ArduSub would ignore it."""
        if target not in (0, self.sysid):
            reason = "wrong_target"
        elif source_system != int(self.params["SYSID_MYGCS"]):
            reason = "wrong_sysid"
        else:
            self._press(t, buttons)  # ArduSub acts on its ground station's buttons, armed or not
            self.sticks = self.hold.sticks(*sticks)
            # ArduSub counts any MANUAL_CONTROL from its GCS as pilot input, armed or not.
            self.last_pilot_input = t
            if self.failsafe:
                self.failsafe = False
                self.events.append("Pilot input restored")
            if not self.armed:
                reason = "disarmed"
            elif self.mode != MODE_MANUAL:
                reason = "not_manual_mode"
            else:
                self.applied += 1
                return None
        self.ignored[reason] += 1
        return reason

    def _press(self, t: float, buttons: int) -> None:
        """ArduSub's handle_jsbutton_press for each button down, in button order: a mode, arm and disarm on
        every message the button is held in, as ArduSub runs them; a gain step and the input hold only as
        the button goes down."""
        pressed, self.buttons = buttons & ~self.buttons, buttons
        if buttons >> SHIFT_BUTTON & 1:
            # ArduSub then runs each button's shift function, and none of those modelled here is one (the
            # default map's shift column: trims, camera pan; none for 1-4, 6 and 8)
            return
        for button in range(16):
            if not buttons >> button & 1:
                continue
            if button in MODE_BUTTONS:
                self.set_mode(MODE_BUTTONS[button])
            elif button in (DISARM_BUTTON, ARM_BUTTON):
                self.arm(t, button == ARM_BUTTON)
            elif button in GAIN_STEPS and pressed >> button & 1:
                self.step_gain(GAIN_STEPS[button])
            elif button == INPUT_HOLD_BUTTON and pressed >> button & 1 and self.armed:
                said = self.hold.press()
                self.events += [said] if said else []

    def step_gain(self, step: int) -> None:
        """ArduSub's gain_inc (+1) and gain_dec (-1): the bounds held in range (and saved), one step of
        (max - min) / (steps - 1) within them, and the new gain told to the ground station."""
        low, high, steps = gain_bounds(self.params)
        self.params.update(JS_GAIN_MIN=low, JS_GAIN_MAX=high, JS_GAIN_STEPS=float(steps))
        self.pilot_gain = stepped_gain(self.gain, step, self.params)
        self.events.append(gain_text(self.pilot_gain))

    def restart_joystick(self) -> None:
        """The autopilot restarted: the gain is the one it boots with again, and no input is held."""
        self.pilot_gain, self.buttons, self.hold, self.sticks = None, 0, InputHold(), NEUTRAL

    @property
    def gain(self) -> float:
        """The pilot gain MANUAL_CONTROL is scaled by now."""
        return boot_gain(self.params) if self.pilot_gain is None else self.pilot_gain

    def arm(self, t: float, armed: bool) -> bool:
        if armed == self.armed:
            return True
        if armed:
            self.last_pilot_input = t  # the failsafe timer starts at arming
        else:
            self.hold.clear()  # ArduSub's disarm clears the input hold
        self.armed = armed
        self.events.append("Armed" if armed else "Disarmed")
        return True

    def set_mode(self, mode: int) -> bool:
        if mode not in MODES:
            return False
        self.mode = mode
        return True

    def check_failsafe(self, t: float) -> bool:
        """True when the pilot-input failsafe fires now (the caller then neutralises the thrusters)."""
        action = int(self.params["FS_PILOT_INPUT"])
        if action == FS_PILOT_DISABLED or not self.armed or self.failsafe or self.last_pilot_input is None:
            return False
        if t - self.last_pilot_input <= self.params["FS_PILOT_TIMEOUT"]:
            return False
        self.failsafe = True
        self.failsafes += 1
        self.events.append(LOST_MANUAL_CONTROL)
        if action == FS_PILOT_DISARM:
            self.arm(t, False)
        return True

    def thrust_chain(self, chain: ThrustChain) -> ThrustChain:
        """The chain at this vehicle's joystick now: the pilot gain its buttons set, else the one ArduSub
        boots with from its parameters, and JS_THR_GAIN (a parameter set takes effect at once here; ArduSub
        reads them at boot)."""
        # held within what the chain takes, so that no parameter set can stop the simulated vehicle
        gain, throttle = self.gain, min(max(self.params["JS_THR_GAIN"], 0.0), 4.0)
        if chain.pilot_gain == gain and chain.throttle_gain == throttle:
            return chain
        return dataclasses.replace(chain, pilot_gain=gain, throttle_gain=throttle)

    def set_param(self, name: str, value: float) -> bool:
        """False for an unknown name or a value that is not a number (ArduPilot drops a PARAM_SET of NaN or
        inf: the vehicle keeps the value it had)."""
        if name not in self.params or not math.isfinite(value):
            return False
        self.params[name] = float(round(value)) if name in INTEGER_PARAMS else float(value)
        return True


def text_severity(text: str) -> int:
    """The severity a text of the vehicle's goes at: ArduSub sends its pilot-input failsafe at CRITICAL and
    its joystick's feedback ("#Gain: 50%", "#Input Hold Set") at INFO; the SITL's own texts go at WARNING."""
    if text == LOST_MANUAL_CONTROL:
        return MAV_SEVERITY_CRITICAL
    return MAV_SEVERITY_INFO if text.startswith("#") else MAV_SEVERITY_WARNING
