import pytest

from auv_npc.protocol.command import as_sent
from auv_npc.service.control.config import preset
from auv_npc.service.flight.command_channel import ChainChannel, LinearChannel, command_channel
from auv_npc.vehicles.profile import load_profile

HEAVY = load_profile("bluerov2-heavy")


def test_the_default_commands_through_the_heavy_s_thrust_chain() -> None:
    channel = command_channel(preset("default"), HEAVY, 1)
    assert isinstance(channel, ChainChannel)
    assert isinstance(command_channel(preset("default-linear"), HEAVY, 1), LinearChannel)
    assert isinstance(command_channel(preset("default"), load_profile("infante"), 1), LinearChannel)
    # an explicit full scale is the linear channel the operator asked for
    assert isinstance(command_channel(preset("default"), HEAVY, 1, (50.0, 50.0, 10.0)), LinearChannel)


def test_what_is_sent_gives_what_the_controller_is_told_it_delivered() -> None:
    channel = command_channel(preset("default"), HEAVY, 1)
    chain = HEAVY.thrust_chain()
    for wanted in [(20.0, -5.0, 0.4), (86.0, 86.0, 1.2), (0.0, 0.0, 0.02)]:
        got = channel.delivered(wanted)
        mc = channel.encode(got, heave=-10.0)
        assert chain.wrench((mc.x, mc.y, mc.z, mc.r))[:3] == got  # to the bit: the same sticks
        assert mc.z > 500  # the heave asked for goes up


def test_the_linear_channel_is_todays() -> None:
    channel = LinearChannel(HEAVY.full_scale, HEAVY.manual_control.z, 1)
    assert channel.delivered((10.0, 1.0, 0.5)) == as_sent((10.0, 1.0, 0.5), HEAVY.full_scale)
    assert channel.encode((86.0, 0.0, 0.0)).x == 1000


def test_at_half_the_pilot_gain_the_sticks_double_and_deliver_what_they_did() -> None:
    channel = command_channel(preset("default"), HEAVY, 1)
    assert isinstance(channel, ChainChannel)
    wanted = (20.0, -5.0, 0.4)  # well inside half the thrust
    full = channel.encode(channel.delivered(wanted))
    channel.follow_gain(0.5)
    got = channel.delivered(wanted)
    half = channel.encode(got)
    assert channel.chain.wrench((half.x, half.y, 500, half.r))[:3] == got
    assert got == pytest.approx(wanted, abs=0.5)
    assert abs(half.x) == pytest.approx(2 * abs(full.x), abs=3)
    most = channel.delivered((86.0, 0.0, 0.0))[0]
    channel.follow_gain(1.0)
    assert most == pytest.approx(0.5 * channel.delivered((86.0, 0.0, 0.0))[0], rel=0.05)
