from auv_npc.protocol.mavlink import MODE_MANUAL, MODE_STABILIZE
from auv_npc.sitl.ardusub import SubState
from auv_npc.sitl.operator import ScriptedOperator


def test_the_pilot_takes_over_presses_the_gain_down_and_hands_back_at_that_gain() -> None:
    sub = SubState()
    sub.set_param("JS_GAIN_DEFAULT", 1.0)
    pilot = ScriptedOperator((10.0, 5.0), gain_presses=-2)
    assert not pilot.act(9.9, sub) and sub.gain == 1.0
    assert pilot.act(10.0, sub) and sub.mode == MODE_STABILIZE
    assert sub.gain == 0.5 and sub.events[-2:] == ["#Gain is 75%", "#Gain is 50%"]
    assert not pilot.act(15.0, sub) and sub.mode == MODE_MANUAL and sub.gain == 0.5
