"""The sticks follow the gain ArduSub says its joystick's buttons set, believed only as one they can set."""

import pytest

from auv_npc.service.control.config import preset
from auv_npc.service.flight.command_channel import ChainChannel, command_channel
from auv_npc.service.flight.pilot_gain import GainReports, after_reboot, follow
from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS
from auv_npc.vehicles.profile import load_profile

HEAVY = load_profile("bluerov2-heavy")
JOYSTICK = {**JOYSTICK_DEFAULTS, "JS_GAIN_DEFAULT": 1.0}  # what the preflight read: 0.25 to 1 in 4 steps


def _chain() -> ChainChannel:
    channel = command_channel(preset("default-current"), HEAVY, 1)
    assert isinstance(channel, ChainChannel)
    return channel


def test_a_lower_gain_is_followed_and_said_with_the_surge_left_and_the_profiles_gain_is_back() -> None:
    channel = _chain()
    wanted = (20.0, -5.0, 0.4)
    before = channel.encode(channel.delivered(wanted))
    said = follow(channel, HEAVY, 0.5, JOYSTICK)
    assert said is not None and said.level == "warn" and said.name == "pilot_gain"
    assert "now 50 %" in said.message and "the most surge is 37 N" in said.message  # 77 N at 100 %
    assert channel.chain.pilot_gain == 0.5
    assert abs(channel.encode(channel.delivered(wanted)).x) > 1.9 * abs(before.x)
    assert follow(channel, HEAVY, 0.5, JOYSTICK) is None  # told again: nothing new
    back = follow(channel, HEAVY, 1.0, JOYSTICK)
    assert back is not None and back.level == "info" and "back to the profile's 100 %" in back.message
    assert channel.encode(channel.delivered(wanted)) == before


def test_a_gain_whose_throttle_cannot_hold_the_profiles_depth_rate_says_so_with_the_forces() -> None:
    channel = _chain()
    half = follow(channel, HEAVY, 0.5, JOYSTICK)
    assert half is not None and "depth" not in half.message  # 46 N up, 59 N down: enough
    assert half.fields["most_climb_n"] > 46 and half.fields["most_dive_n"] > 59
    quarter = follow(channel, HEAVY, 0.25, JOYSTICK)
    assert quarter is not None and quarter.level == "warn"
    # 0.2 m/s against z_w 33 kg/s, z_ww 190 kg/m and 0.98 N of net weight: 15.2 N up, 13.2 N down
    assert "climb with 9.6 N and dive with 12.2 N" in quarter.message
    assert "0.2 m/s depth rate needs 15.2 N up and 13.2 N down: depth changes will lag" in quarter.message


def test_a_gain_the_buttons_cannot_give_or_any_before_the_parameters_came_is_refused() -> None:
    channel = _chain()
    for said in (0.1, 0.6):  # below JS_GAIN_MIN; between two steps
        refused = follow(channel, HEAVY, said, JOYSTICK)
        assert refused is not None and "ignored" in refused.message and channel.chain.pilot_gain == 1.0
    for joystick in ({}, {**JOYSTICK, "JS_GAIN_STEPS": float("nan")}):
        unknown = follow(channel, HEAVY, 0.5, joystick)
        assert unknown is not None and "not known" in unknown.message and channel.chain.pilot_gain == 1.0
    assert after_reboot(channel, HEAVY, {**JOYSTICK, "JS_GAIN_MIN": float("nan")}) is None  # the profile's


def test_the_gain_followed_is_the_step_the_rounded_text_names() -> None:
    channel = _chain()
    seven = {**JOYSTICK, "JS_GAIN_STEPS": 7.0}  # steps of 0.125: "#Gain is 88%" is 0.875
    follow(channel, HEAVY, 0.88, seven)
    assert channel.chain.pilot_gain == 0.875
    follow(channel, HEAVY, 0.5, seven)
    assert channel.chain.pilot_gain == 0.5


@pytest.mark.parametrize(
    ("joystick", "said", "gain"),
    [
        ({**JOYSTICK, "JS_GAIN_DEFAULT": 0.6}, 0.85, 0.85),  # a step up from a boot gain off the grid
        ({**JOYSTICK, "JS_GAIN_STEPS": 3.0}, 0.88, 0.875),  # gain_toggle's 0.5, then a step of 0.375
    ],
)
def test_a_gain_stepped_from_the_boot_gain_or_the_toggles_is_one_the_buttons_give(
    joystick: dict[str, float], said: float, gain: float
) -> None:
    channel = _chain()
    follow(channel, HEAVY, said, joystick)
    assert channel.chain.pilot_gain == pytest.approx(gain, abs=1e-12)


def test_on_a_linear_channel_the_gain_is_said_not_followed() -> None:
    channel = command_channel(preset("default-current"), HEAVY, 1, (50.0, 50.0, 10.0))
    said = follow(channel, HEAVY, 0.5, JOYSTICK)
    assert said is not None and said.level == "warn" and "do not follow it" in said.message


def test_after_a_vehicle_restart_the_sticks_are_for_the_gain_it_boots_with() -> None:
    channel = _chain()
    assert after_reboot(channel, HEAVY, JOYSTICK) is None  # nothing followed: nothing to undo
    follow(channel, HEAVY, 0.5, JOYSTICK)
    said = after_reboot(channel, HEAVY, JOYSTICK)
    assert said is not None and "restarted" in said.message and channel.chain.pilot_gain == 1.0
    follow(channel, HEAVY, 0.5, JOYSTICK)
    after_reboot(channel, HEAVY, {**JOYSTICK, "JS_GAIN_DEFAULT": 0.75})
    assert channel.chain.pilot_gain == pytest.approx(0.75)  # its parameters' boot gain


def test_the_streamed_gain_is_followed_once_a_value_and_waits_quietly_for_the_parameters() -> None:
    channel, reports = _chain(), GainReports()
    assert reports.heard(channel, HEAVY, 0.5, {}) is None and channel.chain.pilot_gain == 1.0  # not yet
    said = reports.heard(channel, HEAVY, 0.5, JOYSTICK)  # the parameters came: a press before the start
    assert said is not None and "now 50 %" in said.message and channel.chain.pilot_gain == 0.5
    assert reports.heard(channel, HEAVY, 0.5, JOYSTICK) is None  # the stream's next report
    refused = reports.heard(channel, HEAVY, 0.6, JOYSTICK)  # not a gain the buttons give
    assert refused is not None and "ignored" in refused.message
    assert reports.heard(channel, HEAVY, 0.6, JOYSTICK) is None and channel.chain.pilot_gain == 0.5  # once
    after_reboot(channel, HEAVY, JOYSTICK)
    reports.forget()
    assert channel.chain.pilot_gain == 1.0
    assert reports.heard(channel, HEAVY, 0.5, JOYSTICK) is not None and channel.chain.pilot_gain == 0.5


def test_a_text_the_stream_contradicts_is_undone_by_its_next_report() -> None:
    channel, reports = _chain(), GainReports()
    reports.heard(channel, HEAVY, 0.5, JOYSTICK)  # two presses: the stream has the second already
    late = reports.told(channel, HEAVY, 0.75, JOYSTICK)  # the first press's text, late (the second's lost)
    assert late is not None and channel.chain.pilot_gain == 0.75
    undone = reports.heard(channel, HEAVY, 0.5, JOYSTICK)
    assert undone is not None and "now 50 %" in undone.message and channel.chain.pilot_gain == 0.5
    assert reports.heard(channel, HEAVY, 0.5, JOYSTICK) is None


def test_a_text_and_the_stream_of_one_press_are_one_change_whatever_their_rounding() -> None:
    channel, reports = _chain(), GainReports()
    tenths = {**JOYSTICK, "JS_GAIN_MIN": 0.10000000149011612, "JS_GAIN_STEPS": 10.0}  # float32 0.1, 1, 10
    assert reports.told(channel, HEAVY, 0.6, tenths) is not None  # "#Gain is 60%"
    assert reports.heard(channel, HEAVY, 0.6000000238418579, tenths) is None  # its stream: no news


def test_after_a_refusal_a_text_that_moves_the_sticks_is_contradicted_aloud() -> None:
    channel, reports = _chain(), GainReports()
    assert reports.heard(channel, HEAVY, 0.6, JOYSTICK) is not None  # refused
    reports.told(channel, HEAVY, 0.75, JOYSTICK)
    again = reports.heard(channel, HEAVY, 0.6, JOYSTICK)
    assert again is not None and "ignored" in again.message and channel.chain.pilot_gain == 0.75


def test_a_refused_streamed_gain_is_decided_again_when_the_parameters_change() -> None:
    channel, reports = _chain(), GainReports()
    assert reports.heard(channel, HEAVY, 0.6, JOYSTICK) is not None  # refused: 0.25 to 1 in 4 steps
    assert reports.heard(channel, HEAVY, 0.6, JOYSTICK) is None and channel.chain.pilot_gain == 1.0
    fifths = {**JOYSTICK, "JS_GAIN_MIN": 0.2, "JS_GAIN_STEPS": 5.0}  # 0.2, 0.4, 0.6, 0.8, 1
    followed = reports.heard(channel, HEAVY, 0.6000000238418579, fifths)  # float32 on the wire
    assert followed is not None and channel.chain.pilot_gain == pytest.approx(0.6, abs=1e-9)


def test_on_a_linear_channel_the_streamed_gain_is_said_only_when_it_changes() -> None:
    channel, reports = command_channel(preset("default-current"), HEAVY, 1, (50.0, 50.0, 10.0)), GainReports()
    assert reports.heard(channel, HEAVY, 1.0, JOYSTICK) is None  # the first report is not a change
    assert reports.heard(channel, HEAVY, 1.0, JOYSTICK) is None
    changed = reports.heard(channel, HEAVY, 0.75, JOYSTICK)
    assert changed is not None and "do not follow it" in changed.message
    assert channel.pilot_gain is None  # the status record's null
    told = reports.told(channel, HEAVY, 0.5, JOYSTICK)  # a press: said by its text ...
    assert told is not None and reports.heard(channel, HEAVY, 0.5, JOYSTICK) is None  # ... and only there
