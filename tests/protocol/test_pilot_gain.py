import pytest

from auv_npc.protocol.pilot_gain import gain_from_named_value, gain_from_text, gain_text


@pytest.mark.parametrize("gain", [0.1, 0.25, 0.5, 0.75, 1.0])
def test_what_arduSub_says_of_its_gain_reads_back(gain: float) -> None:
    assert gain_from_text(gain_text(gain)) == gain


def test_both_of_arduSubs_wordings_are_read_and_nothing_else_is() -> None:
    assert gain_text(0.5) == "#Gain is 50%"  # gain_inc and gain_dec
    assert gain_from_text("#Gain: 50%") == 0.5  # gain_toggle
    assert gain_from_text("#Gain is  5%") is None  # outside ArduSub's [0.1, 1]
    assert gain_from_text("#Gain is 150%") is None
    assert gain_from_text("Gain is 50%") is None and gain_from_text("#Input Hold Set") is None


def test_the_streamed_gain_is_read_from_its_name_alone_and_only_as_a_gain_arduSub_can_run() -> None:
    assert gain_from_named_value("PilotGain", 0.6000000238418579) == pytest.approx(0.6)  # float32
    assert gain_from_named_value("PilotGain", 0.10000000149011612) is not None  # 0.1 a hair over
    assert gain_from_named_value("Lights1", 0.5) is None
    for bad in (float("nan"), float("inf"), 0.05, 1.5, -0.5):
        assert gain_from_named_value("PilotGain", bad) is None
