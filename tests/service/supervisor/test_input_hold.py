"""The pilot's input hold (ArduSub adds it to every MANUAL_CONTROL): guidance neither engages nor flies on
while ArduSub says one is set, and engages again once it is cleared, the vehicle disarms or restarts."""

from __future__ import annotations

from auv_npc.protocol.ids import MAV_RESULT_DENIED
from auv_npc.protocol.input_hold import INPUT_HOLD_DISABLED, INPUT_HOLD_SET, input_hold_from_text
from auv_npc.service.actions import Answer, SendNeutral
from auv_npc.service.supervisor.consent import INPUT_HOLD
from auv_npc.service.supervisor.operator_commands import Intent
from auv_npc.service.supervisor.phases import Phase
from auv_npc.service.supervisor.status import situation
from tests.service.supervisor.test_engagement import _ack, _command, _names, _standby, _started, _state, _sup


def test_arduSubs_texts_are_read_and_nothing_else_is() -> None:
    assert input_hold_from_text(INPUT_HOLD_SET) is True
    assert input_hold_from_text(INPUT_HOLD_DISABLED + "\x00\x00") is False
    assert input_hold_from_text("#Gain is 50%") is None and input_hold_from_text("Input Hold Set") is None


def test_a_hold_refuses_the_start_says_how_to_clear_it_and_its_clearing_lets_the_start_through() -> None:
    s = _sup()
    _standby(s)
    said = s.on_input_hold(0.25, True)
    assert _names(said) == ["input_hold"] and "set it and clear it again) or disarm" in said[0].message
    assert s.on_input_hold(0.26, True) == []  # said again by the vehicle: nothing new
    actions = s.on_operator(0.3, _command(Intent.START))
    assert _ack(actions).result == MAV_RESULT_DENIED and s.phase is Phase.STANDBY
    assert any("input hold" in a.message for a in actions if hasattr(a, "message"))
    assert s.on_state(0.35, _state(1.05))[0] is Answer.SILENT
    assert situation(s, 0.36).endswith("; not while " + INPUT_HOLD)
    assert _names(s.on_input_hold(0.4, False)) == ["input_hold_cleared"]
    assert situation(s, 0.41) == "waiting for the operator's start (auv-npc engage)"
    _started(s, 0.45)
    assert s.on_state(0.5, _state(1.3))[0] is Answer.FLY


def test_a_hold_set_while_flying_releases_the_vehicle_with_neutral() -> None:
    s = _sup()
    _standby(s)
    _started(s)
    assert s.on_state(0.35, _state(1.05))[0] is Answer.FLY
    actions = s.on_input_hold(0.4, True)
    assert _names(actions)[:2] == ["input_hold", "guidance_released"] and s.phase is Phase.STANDBY
    neutrals = sum(isinstance(a, SendNeutral) for k in range(40) for a in s.tick(0.4 + 0.05 * k + 1e-6))
    assert neutrals == 5 and s.on_state(3.0, _state(3.0))[0] is Answer.SILENT  # a burst, then nothing


def test_on_arm_a_hold_waits_and_a_disarm_clears_it_as_arduSubs_disarm_does() -> None:
    s = _sup(on_arm=True)
    s.on_input_hold(0.0, True)
    s.on_heartbeat(0.0, True, 19, 12)
    s.on_param(0.1, "SYSID_MYGCS", 255.0)
    assert {s.on_state(0.2 + 0.05 * k, _state(1.0 + 0.05 * k))[0] for k in range(20)} == {Answer.SILENT}
    cleared = s.on_heartbeat(1.5, False, 19, 12)
    assert "input_hold_cleared" in _names(cleared) and "disarmed" in " ".join(a.message for a in cleared)
    s.on_heartbeat(2.0, True, 19, 12)
    assert s.on_state(2.1, _state(3.0))[0] is Answer.FLY
