"""The pilot follows the gain ArduSub says its joystick's buttons set (protocol/pilot_gain.py)."""

from auv_npc.service.control.config import preset
from auv_npc.service.flight.command_channel import ChainChannel
from auv_npc.service.flight.pilot import Pilot, controller_config
from auv_npc.service.mission.catalogue import MissionSpec
from auv_npc.vehicles.profile import load_profile

HEAVY = load_profile("bluerov2-heavy")


def _pilot(full_scale: tuple[float, float, float] | None = None) -> Pilot:
    config = controller_config("default-current", HEAVY, 0.5)
    return Pilot(config, MissionSpec("paper-circle"), HEAVY, 1, full_scale)


def test_a_lower_gain_is_followed_and_said_with_the_surge_left_and_the_profiles_gain_is_back() -> None:
    pilot = _pilot()
    assert isinstance(pilot.channel, ChainChannel)
    wanted = (20.0, -5.0, 0.4)
    before = pilot.channel.encode(pilot.channel.delivered(wanted))
    said = pilot.follow_pilot_gain(0.5)
    assert said is not None and said.level == "warn" and said.name == "pilot_gain"
    assert "now 50 %" in said.message and "the most surge is 37 N" in said.message  # 77 N at 100 %
    assert pilot.channel.chain.pilot_gain == 0.5
    assert abs(pilot.channel.encode(pilot.channel.delivered(wanted)).x) > 1.9 * abs(before.x)
    assert pilot.follow_pilot_gain(0.5) is None  # told again: nothing new
    back = pilot.follow_pilot_gain(1.0)
    assert back is not None and back.level == "info" and "back to the profile's 100 %" in back.message
    assert pilot.channel.encode(pilot.channel.delivered(wanted)) == before


def test_on_a_linear_channel_the_gain_is_said_not_followed() -> None:
    pilot = _pilot(full_scale=(50.0, 50.0, 10.0))
    said = pilot.follow_pilot_gain(0.5)
    assert said is not None and said.level == "warn" and "do not follow it" in said.message
    assert preset("default-current").actuators == "thrust_chain"  # the linear channel came from --full-scale


def test_after_a_vehicle_restart_the_sticks_are_for_the_boot_gain_again() -> None:
    pilot = _pilot()
    assert pilot.on_vehicle_reboot() is None  # nothing followed: nothing to undo
    pilot.follow_pilot_gain(0.5)
    said = pilot.on_vehicle_reboot()
    assert said is not None and "restarted" in said.message and pilot.channel.chain.pilot_gain == 1.0
