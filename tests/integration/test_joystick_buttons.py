"""A pilot's joystick through the ground station: the SITL's ArduSub acts on MANUAL_CONTROL's buttons as
ArduSub's default map gives them (arm, disarm, the modes, the gain, shift), over real UDP to a real SITL
process, and tells each change at once in its HEARTBEAT. A ground station of pymavlink alone, as QGC's
joystick sends them: the buttons held down in one message after another, then let go."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import pytest
from pymavlink import mavutil

from auv_npc.harness.launch import free_udp_port, start
from auv_npc.protocol.mavlink import MODE_ALT_HOLD, MODE_MANUAL
from auv_npc.protocol.pilot_gain import GAIN_DEC_BUTTON
from auv_npc.sitl.ardusub import ARM_BUTTON, DISARM_BUTTON, MODE_BUTTONS, SHIFT_BUTTON

pytestmark = pytest.mark.integration
ARMED = mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED
DEPTH_HOLD = next(b for b, mode in MODE_BUTTONS.items() if mode == MODE_ALT_HOLD)
MANUAL = next(b for b, mode in MODE_BUTTONS.items() if mode == MODE_MANUAL)


class Joystick:
    def __init__(self, port: int) -> None:
        self.mav = mavutil.mavlink_connection(
            f"udpin:127.0.0.1:{port}", source_system=255, source_component=190
        )
        self.texts: list[str] = []

    def press(self, buttons: int, system: int = 255, surge: int = 0) -> None:
        """Held for three messages 0.1 s apart, the surge stick at `surge`, then let go."""
        self.mav.mav.srcSystem = system
        for held in (buttons, buttons, buttons, 0):
            self.mav.mav.manual_control_send(1, surge, 0, 500, 0, held)
            time.sleep(0.1)
        self.mav.mav.srcSystem = 255

    def surge_speed(self, seconds: float, stick: int) -> float:
        """The speed ahead (m/s, LOCAL_POSITION_NED's vx: the hull heads north) after `seconds` of `stick`."""
        interval = mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL
        self.mav.mav.command_long_send(1, 1, interval, 0, 32, 100_000, 0, 0, 0, 0, 0)
        end, vx = time.monotonic() + seconds, float("nan")
        while time.monotonic() < end:
            self.mav.mav.manual_control_send(1, stick, 0, 500, 0, 0)
            msg = self._receive("LOCAL_POSITION_NED", 0.1)
            vx = msg.vx if msg is not None else vx
        return vx

    def _receive(self, wanted: str, timeout: float) -> object | None:
        """The next `wanted` message from the vehicle, its STATUSTEXTs kept on the way."""
        msg = self.mav.recv_match(type=[wanted, "STATUSTEXT"], blocking=True, timeout=timeout)
        if msg is None or msg.get_srcSystem() != 1:
            return None
        if msg.get_type() == "STATUSTEXT":
            self.texts.append(msg.text)
            return None
        return msg

    def heartbeat(self, wanted: Callable[[object], bool], timeout: float = 5.0) -> object | None:
        """The first vehicle HEARTBEAT for which `wanted` holds (None: none within `timeout` s)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            msg = self._receive("HEARTBEAT", 0.5)
            if msg is not None and msg.autopilot != mavutil.mavlink.MAV_AUTOPILOT_INVALID and wanted(msg):
                return msg
        return None


def test_the_pilots_buttons_arm_change_mode_step_the_gain_and_disarm_as_on_arduSub(tmp_path: Path) -> None:
    port = free_udp_port()
    sitl_args = ["sitl", "--mavlink", f"udpout:127.0.0.1:{port}", "--out", str(tmp_path)]
    sitl = start([*sitl_args, "--profile", "bluerov2-heavy"], tmp_path / "sitl.log")
    pad = Joystick(port)
    try:
        assert pad.heartbeat(lambda m: True, timeout=30.0) is not None, sitl.text()
        pad.press(1 << ARM_BUTTON)
        assert pad.heartbeat(lambda m: m.base_mode & ARMED) is not None
        pad.press(1 << DISARM_BUTTON, system=254)  # not its ground station (SYSID_MYGCS 255): nothing
        ahead = pad.surge_speed(4.0, 1000)
        pad.press(1 << DEPTH_HOLD, surge=1000)  # out of MANUAL with the stick still ahead: thrust stops
        hold = pad.heartbeat(lambda m: m.custom_mode == MODE_ALT_HOLD)
        assert hold is not None and hold.base_mode & ARMED
        coasted = pad.surge_speed(4.0, 1000)
        assert ahead > 0.3 and coasted < 0.5 * ahead, (ahead, coasted)
        pad.press(1 << MANUAL)
        assert pad.heartbeat(lambda m: m.custom_mode == MODE_MANUAL) is not None
        pad.press(1 << SHIFT_BUTTON | 1 << GAIN_DEC_BUTTON)  # shift: trim pitch, not the gain
        pad.press(1 << GAIN_DEC_BUTTON)
        pad.press(1 << DISARM_BUTTON)
        assert pad.heartbeat(lambda m: not m.base_mode & ARMED) is not None
        pad.heartbeat(lambda m: False, timeout=1.0)  # the texts still on their way
    finally:
        sitl.stop()
    gains = [t for t in pad.texts if t.startswith("#Gain")]
    assert gains == ["#Gain is 75%"], pad.texts  # one step down from the profile's 100 %, shift's none
    assert pad.texts.count("Armed") == 1 and pad.texts.count("Disarmed") == 1, pad.texts
