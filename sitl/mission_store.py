"""The vehicle's side of the MAVLink mission protocol, as ArduSub (ArduPilot's MissionItemProtocol) runs it.

Pure: `handle(message, source, now)` returns the replies to send, `tick(now)` the re-requests and timeouts;
`now` is the vehicle's clock in seconds. One upload at a time (an Enum phase, IDLE or RECEIVING):

- upload: MISSION_COUNT -> MISSION_REQUEST_INT(0) ... each item answered with the next request ->
  STATUSTEXT "Flight plan received" and MISSION_ACK(ACCEPTED). A request unanswered for 1 s is sent again;
  8 s without an item cancels the upload (MISSION_ACK OPERATION_CANCELLED). An item out of sequence gets
  MISSION_ACK(INVALID_SEQUENCE) and the upload goes on; a refused item (see `mission_items`) ends it with
  its MISSION_ACK. As on ArduPilot the upload is not atomic: the mission is truncated to the new count at
  MISSION_COUNT and each item is written as it arrives, so a failed upload leaves a mix.
- download: MISSION_REQUEST_LIST -> MISSION_COUNT; MISSION_REQUEST_INT(seq) -> MISSION_ITEM_INT, and the
  float MISSION_REQUEST -> MISSION_ITEM. Stateless (requests may come pipelined, as MAVProxy sends them,
  or repeated); a seq past the end gets MISSION_COUNT and MISSION_ACK(INVALID_SEQUENCE). The ground
  station's closing MISSION_ACK needs no answer. Downloads are DENIED while an upload is under way.
- MISSION_CLEAR_ALL empties the mission (MISSION_ACK ACCEPTED).

Item 0 is home: it is stored when uploaded but always read back as home (`mission_items.home_item`), as
AP_Mission does. Fence and rally plans (mission types 1 and 2) are empty here: listed with count 0, cleared
or uploaded empty with ACCEPTED, refused (UNSUPPORTED) with items; other mission types are UNSUPPORTED.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from auv_npc.protocol.ids import MAV_SEVERITY_INFO, MAV_SEVERITY_WARNING
from auv_npc.protocol.messages import Message, Statustext
from auv_npc.protocol.mission_ids import (
    MAV_CMD_DO_JUMP,
    MAV_MISSION_ACCEPTED,
    MAV_MISSION_DENIED,
    MAV_MISSION_ERROR,
    MAV_MISSION_INVALID_SEQUENCE,
    MAV_MISSION_NO_SPACE,
    MAV_MISSION_OPERATION_CANCELLED,
    MAV_MISSION_TYPE_FENCE,
    MAV_MISSION_TYPE_MISSION,
    MAV_MISSION_TYPE_RALLY,
    MAV_MISSION_UNSUPPORTED,
    MISSION_RESULT_NAMES,
)
from auv_npc.protocol.mission_messages import (
    MissionAck,
    MissionClearAll,
    MissionCount,
    MissionItem,
    MissionItemInt,
    MissionRequest,
    MissionRequestInt,
    MissionRequestList,
)
from auv_npc.sitl.home import Home
from auv_npc.sitl.mission_items import (
    addressed,
    check_item,
    empty_plan_reply,
    float_item,
    home_item,
    item_from_float,
    mission_ack,
    stored,
)

UPLOAD_TIMEOUT_S = 8.0  # ArduPilot's upload_timeout_ms: no item for this long cancels the upload
REQUEST_RETRY_S = 1.0  # ArduPilot's wp_recv_timeout_ms (with no stream slowdown): re-request after this
MAX_ITEMS = 700  # this SITL's storage; ArduPilot's is board-dependent (storage bytes / 15 per item)
EMPTY_PLAN_TYPES = (MAV_MISSION_TYPE_FENCE, MAV_MISSION_TYPE_RALLY)
MISSION_MESSAGES = (
    MissionRequestList,
    MissionCount,
    MissionRequestInt,
    MissionRequest,
    MissionItemInt,
    MissionItem,
    MissionAck,
    MissionClearAll,
)
Source = tuple[int, int]  # (system, component) of the sender


class UploadPhase(Enum):
    IDLE = "idle"
    RECEIVING = "receiving"  # an upload is under way: downloads are denied, other uploaders too


@dataclass
class _Upload:
    peer: Source
    next_seq: int
    last_seq: int
    last_receive: float
    last_request: float


class MissionStore:
    def __init__(
        self,
        home: Home,
        sysid: int = 1,
        compid: int = 1,
        max_items: int = MAX_ITEMS,
        request_int: bool = True,
    ) -> None:
        # request_int: upload with MISSION_REQUEST_INT (the protocol's, QGC's and MAVProxy's choice);
        # False asks with the float MISSION_REQUEST, as ArduPilot's own queued requests do.
        self.home, self.sysid, self.compid = home, sysid, compid
        self.max_items, self.request_int = max_items, request_int
        self.phase = UploadPhase.IDLE
        self.events: list[str] = []  # what happened, for the shell's log
        self._items: list[MissionItemInt] = []
        self._upload: _Upload | None = None
        self._warned: set[str] = set()  # ArduPilot warns of float messages once per transfer

    # ---- what is stored ------------------------------------------------------------------------------------
    @property
    def count(self) -> int:
        return len(self._items)

    def items(self) -> tuple[MissionItemInt, ...]:
        """The mission as a download gives it: home at seq 0, then the stored items."""
        return tuple(self._item(seq, (0, 0)) for seq in range(self.count))

    def _item(self, seq: int, to: Source) -> MissionItemInt:
        return addressed(home_item(self.home) if seq == 0 else self._items[seq], seq, to)

    # ---- messages in -------------------------------------------------------------------------------------
    @staticmethod
    def wants(message: Message) -> bool:
        return isinstance(message, MISSION_MESSAGES)

    def handle(self, message: Message, source: Source, now: float) -> list[Message]:
        """The replies to a mission message (none for messages addressed elsewhere or not the store's)."""
        if not self.wants(message) or not self._addressed_to_us(message):
            return []
        kind = message.mission_type  # type: ignore[attr-defined]
        if isinstance(message, MissionAck):
            return []  # a ground station closing its download
        if isinstance(message, MissionItemInt | MissionItem):
            return self._on_item(message, source, now)
        if kind == MAV_MISSION_TYPE_MISSION:
            return self._on_mission_message(message, source, now)
        if kind in EMPTY_PLAN_TYPES:
            return empty_plan_reply(message, source)
        if isinstance(message, MissionRequestInt | MissionRequest):
            return []  # ArduPilot ignores requests for a mission type it has no protocol for
        return [mission_ack(source, MAV_MISSION_UNSUPPORTED, kind)]

    def _addressed_to_us(self, message: Message) -> bool:
        system, component = message.target_system, message.target_component  # type: ignore[attr-defined]
        return system in (0, self.sysid) and component in (0, self.compid)

    def _on_mission_message(self, message: Message, source: Source, now: float) -> list[Message]:
        if isinstance(message, MissionCount):
            return self._on_count(message.count, source, now)
        if isinstance(message, MissionClearAll):
            return self._on_clear(source)
        if isinstance(message, MissionRequestList):
            if self.phase is UploadPhase.RECEIVING:
                return [mission_ack(source, MAV_MISSION_DENIED)]
            return [MissionCount(source[0], source[1], self.count, MAV_MISSION_TYPE_MISSION)]
        assert isinstance(message, MissionRequestInt | MissionRequest)
        return self._on_request(message.seq, source, as_float=isinstance(message, MissionRequest))

    # ---- download ----------------------------------------------------------------------------------------
    def _on_request(self, seq: int, source: Source, as_float: bool) -> list[Message]:
        if self.phase is UploadPhase.RECEIVING and not as_float:  # ArduPilot denies only the INT request here
            return [mission_ack(source, MAV_MISSION_DENIED)]
        if seq != 0 and seq >= self.count:  # home (0) can always be read
            out: list[Message] = [] if as_float else [MissionCount(source[0], source[1], self.count, 0)]
            return [*out, mission_ack(source, MAV_MISSION_INVALID_SEQUENCE)]
        item = self._item(seq, source)
        if not as_float:
            return [item]
        return [*self._warn_once("got MISSION_REQUEST; use MISSION_REQUEST_INT!"), float_item(item)]

    # ---- upload ------------------------------------------------------------------------------------------
    def _on_count(self, count: int, source: Source, now: float) -> list[Message]:
        if self._upload is not None:
            if self._upload.peer != source:
                return [mission_ack(source, MAV_MISSION_DENIED)]
            self._end_upload("restarted by a new MISSION_COUNT")  # the same uploader may start over
        if count > self.max_items:
            warning = Statustext(MAV_SEVERITY_WARNING, f"Only {self.max_items} items are supported")
            return [mission_ack(source, MAV_MISSION_NO_SPACE), warning]
        del self._items[count:]
        if count == 0:
            self.events.append(f"mission cleared by an empty upload from {source[0]}/{source[1]}")
            return self._complete(source)
        self._upload = _Upload(source, 0, count - 1, now, now)
        self._warned.clear()
        self.phase = UploadPhase.RECEIVING
        return [self._request(0)]

    def _on_item(self, item: MissionItemInt | MissionItem, source: Source, now: float) -> list[Message]:
        kind = item.mission_type
        out: list[Message] = []
        if isinstance(item, MissionItem):
            converted = item_from_float(item)
            if isinstance(converted, int):
                return [mission_ack(source, converted, kind)]
            item = converted
            out += self._warn_once("got MISSION_ITEM; GCS should send MISSION_ITEM_INT")
        if item.current in (2, 3):
            # a GUIDED-mode target or an altitude change, not a mission item: this SITL has no GUIDED mode
            return [mission_ack(source, MAV_MISSION_ERROR)]
        if kind not in (MAV_MISSION_TYPE_MISSION, *EMPTY_PLAN_TYPES):
            return [mission_ack(source, MAV_MISSION_UNSUPPORTED, kind)]
        upload = self._upload
        if kind != MAV_MISSION_TYPE_MISSION or upload is None:
            return [*out, mission_ack(source, MAV_MISSION_ERROR, kind)]
        if item.seq != upload.next_seq:
            return [
                *out,
                mission_ack(source, MAV_MISSION_INVALID_SEQUENCE),
            ]  # recoverable: the request repeats
        if source != upload.peer:
            return [*out, mission_ack(source, MAV_MISSION_DENIED)]
        result = self._store(item, upload)
        if result != MAV_MISSION_ACCEPTED:
            self._end_upload(f"item {item.seq} refused: {MISSION_RESULT_NAMES.get(result, result)}")
            return [*out, mission_ack(source, result)]
        upload.last_receive = now
        upload.next_seq += 1
        if upload.next_seq > upload.last_seq:
            self._end_upload(None)
            self.events.append(f"mission of {self.count} items uploaded by {source[0]}/{source[1]}")
            return [*out, *self._complete(source)]
        upload.last_request = now
        return [*out, self._request(upload.next_seq)]

    def _store(self, item: MissionItemInt, upload: _Upload) -> int:
        result = check_item(item)
        if result != MAV_MISSION_ACCEPTED:
            return result
        if item.command == MAV_CMD_DO_JUMP:
            target = int(item.param1)
            if target == 0 or (target >= self.count and target > upload.last_seq):
                return MAV_MISSION_ERROR
        if item.seq < self.count:
            self._items[item.seq] = stored(item)
        elif item.seq == self.count:
            self._items.append(stored(item))
        else:
            return MAV_MISSION_ERROR
        return MAV_MISSION_ACCEPTED

    def _on_clear(self, source: Source) -> list[Message]:
        if self._upload is not None and self._upload.peer != source:
            return [mission_ack(source, MAV_MISSION_DENIED)]
        if self._upload is not None:
            self._end_upload("cancelled by MISSION_CLEAR_ALL")
        self._items.clear()
        self.events.append(f"mission cleared by {source[0]}/{source[1]}")
        return self._complete(source)

    def _complete(self, source: Source) -> list[Message]:
        return [
            Statustext(MAV_SEVERITY_INFO, "Flight plan received"),
            mission_ack(source, MAV_MISSION_ACCEPTED),
        ]

    def _end_upload(self, why: str | None) -> None:
        if why is not None and self._upload is not None:
            peer = self._upload.peer
            self.events.append(f"mission upload from {peer[0]}/{peer[1]} ended: {why}")
        self._upload = None
        self.phase = UploadPhase.IDLE

    # ---- time --------------------------------------------------------------------------------------------
    def tick(self, now: float) -> list[Message]:
        """Re-request an item the uploader has not sent; cancel an upload that has gone quiet."""
        upload = self._upload
        if upload is None:
            return []
        if now - upload.last_receive > UPLOAD_TIMEOUT_S:
            self._end_upload(f"timed out waiting for item {upload.next_seq}")
            return [
                Statustext(MAV_SEVERITY_WARNING, "Mission upload timeout"),
                mission_ack(upload.peer, MAV_MISSION_OPERATION_CANCELLED),
            ]
        if now - upload.last_request > REQUEST_RETRY_S:
            upload.last_request = now
            return [self._request(upload.next_seq)]
        return []

    # ---- messages out ------------------------------------------------------------------------------------
    def _warn_once(self, text: str) -> list[Message]:
        if text in self._warned:
            return []
        self._warned.add(text)
        return [Statustext(MAV_SEVERITY_WARNING, text)]

    def _request(self, seq: int) -> Message:
        assert self._upload is not None
        system, component = self._upload.peer
        kind = MissionRequestInt if self.request_int else MissionRequest
        return kind(system, component, seq, MAV_MISSION_TYPE_MISSION)
