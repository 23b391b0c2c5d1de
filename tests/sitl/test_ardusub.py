import dataclasses

from auv_npc.protocol.ids import MAV_SEVERITY_CRITICAL, MAV_SEVERITY_INFO, MAV_SEVERITY_WARNING
from auv_npc.protocol.mavlink import MODE_MANUAL, MODE_STABILIZE
from auv_npc.sitl.ardusub import FS_PILOT_DISARM, SubState, text_severity


def test_manual_control_acts_only_armed_in_manual_from_the_gcs() -> None:
    s = SubState()
    assert s.manual_control_gate(0.0, 255, 1) == "disarmed"
    s.arm(0.0, True)
    assert s.manual_control_gate(0.1, 254, 1) == "wrong_sysid"
    assert s.manual_control_gate(0.1, 255, 7) == "wrong_target"
    s.set_mode(MODE_STABILIZE)
    assert s.manual_control_gate(0.2, 255, 1) == "not_manual_mode"
    s.set_mode(MODE_MANUAL)
    assert s.manual_control_gate(0.3, 255, 1) is None
    assert s.applied == 1
    assert dict(s.ignored) == {"disarmed": 1, "wrong_sysid": 1, "wrong_target": 1, "not_manual_mode": 1}


def test_sysid_rule_follows_the_parameter() -> None:
    s = SubState()
    s.set_param("SYSID_MYGCS", 254)
    s.arm(0.0, True)
    assert s.manual_control_gate(0.1, 255, 1) == "wrong_sysid"
    assert s.manual_control_gate(0.1, 254, 1) is None


def test_pilot_input_failsafe_warns_then_can_disarm() -> None:
    s = SubState()
    s.arm(0.0, True)
    assert not s.check_failsafe(2.9)
    assert s.check_failsafe(3.1)  # FS_PILOT_TIMEOUT 3 s, FS_PILOT_INPUT 1: neutral, stays armed
    assert s.armed and s.failsafes == 1
    assert not s.check_failsafe(3.2)  # fires once
    s.manual_control_gate(3.3, 255, 1)
    assert not s.failsafe

    s2 = SubState()
    s2.set_param("FS_PILOT_INPUT", FS_PILOT_DISARM)
    s2.arm(10.0, True)
    assert s2.check_failsafe(13.5)
    assert not s2.armed


def test_the_vehicles_texts_go_at_arduSubs_severities() -> None:
    s = SubState()
    s.arm(0.0, True)
    s.check_failsafe(3.1)
    s.manual_control_gate(3.2, 255, 1, buttons=1 << 12)  # the gain down: "#Gain: ..."
    said = {text: text_severity(text) for text in s.events}
    assert said["Lost manual control"] == MAV_SEVERITY_CRITICAL
    assert [v for k, v in said.items() if k.startswith("#Gain")] == [MAV_SEVERITY_INFO]
    assert said["Armed"] == MAV_SEVERITY_WARNING  # the SITL's own
    assert text_severity("#Input Hold Set") == MAV_SEVERITY_INFO


def test_unknown_mode_and_param_are_refused() -> None:
    s = SubState()
    assert not s.set_mode(4)  # GUIDED is not emulated
    assert not s.set_param("NOT_A_PARAM", 1.0)
    assert s.set_param("SYSID_MYGCS", 254.4) and s.params["SYSID_MYGCS"] == 254.0


def test_the_thrust_chain_runs_at_the_joystick_parameters_the_vehicle_has() -> None:
    from auv_npc.vehicles.profile import load_profile

    chain = load_profile("bluerov2-heavy").thrust_chain()
    assert chain is not None
    sub = SubState()
    assert sub.thrust_chain(chain).pilot_gain == 0.5 and sub.thrust_chain(chain).throttle_gain == 1.0
    assert sub.set_param("JS_THR_GAIN", 0.5) and sub.set_param("JS_GAIN_DEFAULT", 1.0)
    at = sub.thrust_chain(chain)
    assert (at.pilot_gain, at.throttle_gain) == (1.0, 0.5)
    climb = at.wrench((0, 0, 1000, 0))[3]
    assert climb == dataclasses.replace(at, throttle_gain=1.0).wrench((0, 0, 750, 0))[3]  # half the climb
    assert not sub.set_param("JS_GAIN_STEPS", float("nan"))  # dropped, as ArduPilot drops it
    assert not sub.set_param("JS_THR_GAIN", float("inf")) and sub.params["JS_THR_GAIN"] == 0.5
    sub.set_param("JS_THR_GAIN", -3.0)  # out of ArduSub's range: held, the vehicle goes on
    assert sub.thrust_chain(chain).throttle_gain == 0.0


def test_the_gain_buttons_step_the_pilot_gain_as_arduSubs_joystick_does() -> None:
    from auv_npc.protocol.pilot_gain import GAIN_DEC_BUTTON, GAIN_INC_BUTTON
    from auv_npc.vehicles.profile import load_profile

    chain = load_profile("bluerov2-heavy").thrust_chain()
    assert chain is not None
    sub = SubState()
    sub.set_param("JS_GAIN_DEFAULT", 1.0)
    dec, inc = 1 << GAIN_DEC_BUTTON, 1 << GAIN_INC_BUTTON
    sub.manual_control_gate(0.0, 255, 1, dec)  # disarmed: ArduSub acts on the buttons all the same
    sub.manual_control_gate(0.1, 255, 1, dec)  # held: not a press
    assert sub.gain == 0.75 and sub.events == ["#Gain is 75%"]  # (1 - 0.25) / (4 - 1) a step
    sub.manual_control_gate(0.2, 255, 1, 0)
    sub.manual_control_gate(0.3, 255, 1, dec)
    sub.manual_control_gate(0.4, 254, 1, 0)
    sub.manual_control_gate(0.5, 254, 1, dec)  # not its ground station's
    assert sub.gain == 0.5 and sub.thrust_chain(chain).pilot_gain == 0.5
    for t in (0.6, 0.8, 1.0):
        sub.manual_control_gate(t, 255, 1, 0)
        sub.manual_control_gate(t + 0.1, 255, 1, dec)
    assert sub.gain == 0.25 and sub.events[-1] == "#Gain is 25%"  # held at JS_GAIN_MIN
    sub.manual_control_gate(1.2, 255, 1, inc)
    assert sub.gain == 0.5
    sub.set_param("JS_GAIN_DEFAULT", 1.0)
    assert sub.gain == 0.5  # the buttons' gain is what flies until a reboot
    sub.set_param("JS_GAIN_STEPS", 1.0)
    sub.step_gain(-1)
    assert sub.gain == 1.0  # one step: JS_GAIN_DEFAULT within its bounds


def test_the_joystick_buttons_arm_disarm_and_change_mode_as_arduSubs_default_map_gives_them() -> None:
    from auv_npc.protocol.mavlink import MODE_ALT_HOLD
    from auv_npc.sitl.ardusub import ARM_BUTTON, DISARM_BUTTON, MODE_BUTTONS

    depth_hold = next(b for b, mode in MODE_BUTTONS.items() if mode == MODE_ALT_HOLD)
    assert (DISARM_BUTTON, ARM_BUTTON, depth_hold) == (4, 6, 2)  # ArduSub's default_js_buttons
    s = SubState()
    assert s.manual_control_gate(0.0, 255, 1, 1 << ARM_BUTTON) is None  # armed by the button, then flown
    assert s.armed and s.events == ["Armed"]
    assert s.manual_control_gate(0.1, 254, 1, 1 << DISARM_BUTTON) == "wrong_sysid" and s.armed
    assert s.manual_control_gate(0.2, 255, 1, 1 << depth_hold) == "not_manual_mode"
    assert s.mode == MODE_ALT_HOLD
    s.set_mode(MODE_MANUAL)  # a ground station's command, with the button still held:
    s.manual_control_gate(0.3, 255, 1, 1 << depth_hold)
    assert s.mode == MODE_ALT_HOLD  # ArduSub runs a mode button on every message it is held in
    s.manual_control_gate(0.4, 255, 1, 1 << 1)
    assert s.mode == MODE_MANUAL
    assert s.manual_control_gate(0.5, 255, 1, 1 << DISARM_BUTTON | 1 << ARM_BUTTON) is None  # in button order
    assert s.manual_control_gate(0.6, 255, 1, 1 << DISARM_BUTTON) == "disarmed"
    assert not s.armed and s.events == ["Armed", "Disarmed", "Armed", "Disarmed"]


def test_with_shift_held_the_gain_buttons_do_not_step_the_gain() -> None:
    from auv_npc.protocol.pilot_gain import GAIN_DEC_BUTTON
    from auv_npc.sitl.ardusub import SHIFT_BUTTON

    s = SubState()
    s.set_param("JS_GAIN_DEFAULT", 1.0)
    shift, dec = 1 << SHIFT_BUTTON, 1 << GAIN_DEC_BUTTON
    s.manual_control_gate(0.0, 255, 1, shift)
    s.manual_control_gate(0.1, 255, 1, shift | dec)  # its shift function, trim pitch (not modelled)
    s.manual_control_gate(0.2, 255, 1, dec)  # shift let go, the button still down: no new press
    assert s.gain == 1.0 and s.events == []
    s.manual_control_gate(0.3, 255, 1, 0)
    s.manual_control_gate(0.4, 255, 1, dec)
    assert s.gain == 0.75 and s.events == ["#Gain is 75%"]


def test_with_shift_held_no_button_modelled_here_acts_their_shift_functions_are_others() -> None:
    from auv_npc.sitl.ardusub import ARM_BUTTON, DISARM_BUTTON, INPUT_HOLD_BUTTON, MODE_BUTTONS, SHIFT_BUTTON

    s = SubState()
    s.arm(0.0, True)
    shift = 1 << SHIFT_BUTTON
    s.manual_control_gate(0.1, 255, 1, 0, (800, 0, 500))
    for k, button in enumerate((DISARM_BUTTON, INPUT_HOLD_BUTTON, *MODE_BUTTONS)):
        s.manual_control_gate(0.2 + 0.1 * k, 255, 1, shift | 1 << button, (800, 0, 500))
        s.manual_control_gate(0.25 + 0.1 * k, 255, 1, 0, (800, 0, 500))
    assert s.armed and s.mode == MODE_MANUAL and not s.hold.engaged and s.events == ["Armed"]
    s.arm(0.9, False)
    s.manual_control_gate(1.0, 255, 1, shift | 1 << ARM_BUTTON)
    assert not s.armed
