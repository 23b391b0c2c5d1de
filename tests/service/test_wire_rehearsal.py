"""The wire's rehearsal: the last datagrams decoded and a command sent, all on copies of the service's own."""

from __future__ import annotations

from auv_npc.protocol.codec import Codec
from auv_npc.protocol.command import neutral
from auv_npc.protocol.messages import Attitude, Heartbeat, LocalPositionNed
from auv_npc.service.wire_rehearsal import WireRehearsal

VEHICLE = Codec(1, 1)
STATE = (
    VEHICLE.encode(Attitude(1000, 0.0, 0.0, 0.5, 0.0, 0.0, 0.01)),
    VEHICLE.encode(LocalPositionNed(1000, 3.0, 4.0, 5.0, 0.2, 0.0, 0.0)),
)


def test_it_decodes_and_sends_on_its_own_codec_and_socket_only() -> None:
    link_codec = Codec(255, 191)
    made: list[Codec] = []

    def new_codec() -> Codec:
        made.append(Codec(255, 191))
        return made[-1]

    wire = WireRehearsal(new_codec)
    try:
        for _ in range(3):
            wire.rehearse(STATE, neutral(1))
        (scratch,) = made
        assert scratch.counters.frames == 6 and scratch.sent == 3  # every frame decoded, every command sent
        assert link_codec.counters.frames == 0 and link_codec.sent == 0
        assert wire.failures == 0
        assert wire._sink.getsockname()[0] == "127.0.0.1"
    finally:
        wire.close()


def test_garbage_is_decoded_as_garbage_and_a_failure_starts_afresh() -> None:
    made: list[Codec] = []

    def new_codec() -> Codec:
        made.append(Codec(255, 191))
        return made[-1]

    wire = WireRehearsal(new_codec)
    try:
        wire.rehearse((b"\xfd\x00garbage", STATE[0][:-3]), neutral(1))  # corrupt and truncated: counted
        assert made[0].counters.bad == 2 and wire.failures == 0
        wire.rehearse(STATE, "not a message")  # type: ignore[arg-type]  # cannot be encoded
        assert wire.failures == 1 and len(made) == 2  # a fresh codec
        wire.rehearse(STATE, Heartbeat(18, 8, 0, 0, 4))
        assert wire.failures == 1 and made[1].sent == 1
    finally:
        wire.close()
