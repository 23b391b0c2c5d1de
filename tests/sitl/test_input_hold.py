"""ArduSub's input hold in the SITL: the pilot's held sticks added to every MANUAL_CONTROL, ours too."""

from auv_npc.protocol.input_hold import INPUT_HOLD_DISABLED, INPUT_HOLD_SET
from auv_npc.sitl.ardusub import INPUT_HOLD_BUTTON, SubState
from auv_npc.sitl.input_hold import InputHold

HOLD = 1 << INPUT_HOLD_BUTTON


def test_a_hold_keeps_the_previous_sticks_beyond_50_flies_them_alone_until_neutral_then_adds_them() -> None:
    h = InputHold()
    assert h.sticks(600, 40, 300) == (600, 40, 300)
    assert h.press() == INPUT_HOLD_SET and h.trims == (600, 0, -200)  # y within 50 of neutral: not held
    assert h.sticks(700, 0, 500) == (600, 0, 300)  # right after the press: the hold alone
    assert h.sticks(30, -20, 530) == (600, 0, 300)  # within 50 on every axis: input again from the next
    assert h.sticks(0, 0, 500) == (600, 0, 300)  # "neutral" sticks: the vehicle goes on at the hold
    assert h.sticks(-200, 100, 600) == (400, 100, 400)
    h.sticks(0, 0, 500)
    assert h.press() == INPUT_HOLD_DISABLED and h.trims == (0, 0, 0)  # pressed again at rest: cleared
    assert h.sticks(30, 0, 500) == (30, 0, 500)
    assert h.press() is None  # nothing held, nothing to say


def test_a_press_in_the_first_message_after_boot_holds_z_500_below_neutral_as_arduSub_does() -> None:
    h = InputHold()
    assert h.press() == INPUT_HOLD_SET and h.trims == (0, 0, -500)


def test_the_button_sets_it_armed_only_on_the_press_and_a_disarm_or_a_reboot_clears_it() -> None:
    s = SubState()
    s.manual_control_gate(0.0, 255, 1, 0, (800, 0, 500))
    s.manual_control_gate(0.1, 255, 1, HOLD, (800, 0, 500))
    assert s.events == [] and s.hold.trims == (0, 0, 0)  # disarmed: ArduSub ignores the button
    s.arm(0.2, True)
    s.manual_control_gate(0.3, 255, 1, 0, (800, 0, 500))
    s.manual_control_gate(0.4, 255, 1, HOLD, (800, 0, 500))
    s.manual_control_gate(0.5, 255, 1, HOLD, (0, 0, 500))  # held: not a second press
    assert s.events[-1] == INPUT_HOLD_SET and s.hold.trims == (800, 0, 0)
    assert s.manual_control_gate(0.6, 255, 1, 0, (0, 0, 500)) is None and s.sticks == (800, 0, 500)
    assert s.manual_control_gate(0.7, 255, 1, 0, (-300, 0, 500)) is None and s.sticks == (500, 0, 500)
    s.arm(0.8, False)
    assert s.hold.trims == (0, 0, 0) and not s.hold.engaged  # ArduSub's disarm clears it
    s.arm(0.9, True)
    s.manual_control_gate(1.0, 255, 1, 0, (800, 0, 500))
    s.manual_control_gate(1.1, 255, 1, HOLD, (800, 0, 500))
    s.restart_joystick()
    assert s.hold.trims == (0, 0, 0)


def test_a_controllers_neutral_under_a_hold_is_the_hold_through_the_sitls_thrusters() -> None:
    from auv_npc.protocol.messages import ManualControl
    from auv_npc.sitl.gcs import GroundStationHandler
    from auv_npc.sitl.streams import Streams
    from auv_npc.vehicles.profile import load_profile

    heavy = load_profile("bluerov2-heavy")
    for chain in (heavy.thrust_chain(), None):  # through ArduSub's mixer, and linear
        s = SubState()
        gcs = GroundStationHandler(s, Streams(0.01), heavy.manual_control, chain)
        s.arm(0.0, True)
        gcs.manual_control(ManualControl(1, 500, 0, 500, 0), 255, 0.1)
        gcs.manual_control(ManualControl(1, 500, 0, 500, 0, HOLD), 255, 0.2)
        gcs.manual_control(ManualControl(1, 0, 0, 500, 0), 255, 0.3)  # let go: within 50 of neutral
        neutral = gcs.manual_control(ManualControl(1, 0, 0, 500, 0), 255, 0.4)
        half = gcs.manual_control(ManualControl(1, 500, 0, 500, 0), 255, 0.5)
        assert neutral is not None and half is not None
        assert neutral[0] > 5.0 and abs(neutral[1]) < 1e-6  # surging on a neutral command (gain 50 %)
        assert half[0] > neutral[0]  # the hold added: more than half a stick
