"""The SITL's streams as ArduSub keeps them: by message, or by REQUEST_DATA_STREAM group."""

from auv_npc.sitl.streams import GPS_RAW_INT, MISSION_CURRENT, NAMED_VALUE_FLOAT, SYS_STATUS, Streams

EXTENDED_STATUS = 2


def test_the_pilot_gains_named_value_comes_with_the_extended_status_group_and_not_by_itself() -> None:
    streams = Streams(0.05)
    assert not streams.set_interval(NAMED_VALUE_FLOAT, 0.5, 0.0)  # "can't really be streamed"
    assert streams.due(0.0) == []
    streams.request_group(EXTENDED_STATUS, 2, True, 0.0)
    assert streams.due(0.0) == [SYS_STATUS, GPS_RAW_INT, MISSION_CURRENT, NAMED_VALUE_FLOAT]
    assert streams.due(0.25) == [] and NAMED_VALUE_FLOAT in streams.due(0.5)  # at the group's 2 Hz
    streams.request_group(EXTENDED_STATUS, 2, False, 0.5)
    assert streams.due(1.0) == []
