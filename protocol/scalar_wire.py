"""MAVLink 2 frames of the messages made only of numbers, packed and unpacked with one struct each.

pymavlink builds a message object per frame on the way in and out (~13-17 us each here), and a lockstep step
moves three frames through each process: the state (ATTITUDE, LOCAL_POSITION_NED) and the answer
(MANUAL_CONTROL). For the message types this project reads that have no arrays and no text, this module does
the same work straight between bytes and our typed messages: the CRC with the CRC extra, MAVLink 2's zero-
padding of a truncated payload and its trimming of trailing zeros on the way out. The layouts (field order
on the wire, struct format, CRC extra) are pymavlink's own, read from its dialect classes; what is ours is
only the path. `protocol.codec` uses it for unsigned sending and for every receive it covers, and falls
back to pymavlink for the rest; a test holds the two paths to the same bytes and the same messages.
"""

from __future__ import annotations

import operator
import struct
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import fastcrc

from auv_npc.protocol.messages import Message

# MAVLink's framing, for this module and protocol.codec
V1, V2 = 0xFE, 0xFD  # start-of-frame markers
V1_HEADER, V2_HEADER, CRC_LEN, SIGNATURE_LEN = 6, 10, 2, 13
IFLAG_SIGNED = 0x01
_HEADER = struct.Struct("<BBBBBBBHB")  # marker, length, incompat, compat, seq, system, component, id (24 bit)
_CRC = struct.Struct("<H")

_CRC_EXTRA = [bytes((i,)) for i in range(256)]
crc16 = fastcrc.crc16.mcrf4xx  # MAVLink's CRC-16/MCRF4XX, the native one pymavlink itself uses


@dataclass(frozen=True)
class ScalarLayout:
    """One message type on the wire: its id, CRC extra, payload struct, and where our fields sit in it."""

    msg_id: int
    crc_extra: int
    payload: struct.Struct
    cls: type[Message]
    ours: Callable[[Message], tuple[Any, ...]]  # our message -> its fields, in our order
    ours_from_wire: Callable[[tuple[Any, ...]], Any]  # the unpacked payload -> our fields, in our order
    wire_slots: tuple[int, ...]  # for each payload field: the index of our field carrying it, -1 for zero

    @property
    def name(self) -> str:
        return self.cls.NAME


def layout(cls: type[Message], wire: Any) -> ScalarLayout | None:
    """The layout of a pymavlink message class for our `cls`; None if it has arrays or text."""
    if any(wire.array_lengths) or "char" in wire.fieldtypes:
        return None
    ours = [f.name for f in fields(cls)]
    wire_order = list(wire.ordered_fieldnames)
    positions = [wire_order.index(name) for name in ours]
    slots = tuple(ours.index(name) if name in ours else -1 for name in wire_order)
    return ScalarLayout(
        wire.id,
        wire.crc_extra,
        wire.unpacker,
        cls,
        _as_tuple(operator.attrgetter(*ours), len(ours)),
        _as_tuple(operator.itemgetter(*positions), len(ours)),
        slots,
    )


def _as_tuple(getter: Callable[[Any], Any], n: int) -> Callable[[Any], tuple[Any, ...]]:
    """operator's getters give a bare value for one name: always a tuple here."""
    return getter if n > 1 else lambda x: (getter(x),)


def pack(lay: ScalarLayout, message: Message, seq: int, system: int, component: int) -> bytes:
    """An unsigned MAVLink 2 frame of `message`, byte for byte what pymavlink sends for it."""
    values = lay.ours(message)
    payload = lay.payload.pack(*[values[i] if i >= 0 else 0 for i in lay.wire_slots])
    n = len(payload)
    while n > 1 and payload[n - 1] == 0:  # MAVLink 2 trims trailing zeros (one byte stays)
        n -= 1
    mid = lay.msg_id
    frame = _HEADER.pack(V2, n, 0, 0, seq, system, component, mid & 0xFFFF, mid >> 16) + payload[:n]
    return frame + _CRC.pack(_crc(lay, frame, len(frame)))


def header(buf: bytes | bytearray) -> tuple[int, int, int, int]:
    """(payload length, source system, source component, message id) of a MAVLink 2 frame (at least its 10
    header bytes)."""
    _, length, _, _, _, system, component, low, high = _HEADER.unpack_from(buf)
    return length, system, component, low | (high << 16)


def _crc(lay: ScalarLayout, frame: bytes | bytearray, end: int) -> int:
    """MAVLink's checksum: header (without the marker) and payload up to `end`, then the CRC extra."""
    return crc16(_CRC_EXTRA[lay.crc_extra], crc16(memoryview(frame)[1:end], 0xFFFF))


def crc_holds(lay: ScalarLayout, buf: bytes | bytearray, length: int) -> bool:
    end = V2_HEADER + length
    return _crc(lay, buf, end) == _CRC.unpack_from(buf, end)[0]


def unpack(lay: ScalarLayout, buf: bytes | bytearray, length: int) -> Message:
    """Our message from a frame whose CRC held: a truncated payload is zero-padded (MAVLink 2), a longer one
    cut to the type's size, as pymavlink does."""
    size = lay.payload.size
    payload = bytes(buf[V2_HEADER : V2_HEADER + min(length, size)])
    if length < size:
        payload += bytes(size - length)
    return lay.cls(*lay.ours_from_wire(lay.payload.unpack(payload)))
