"""Telemetry streams as ArduSub keeps them, each set by SET_MESSAGE_INTERVAL or by a REQUEST_DATA_STREAM
group, in simulated time. Pure. All are off at boot, as on a port whose SRn_ rates are 0: ArduSub's own
defaults (GCS_MAVLink_Parameters.cpp: EXT_STAT 2, POSITION 3, EXTRA1 10 Hz, ...) are not modelled, so a
peer gets what it asks for and nothing else."""

from __future__ import annotations

from dataclasses import dataclass

HEARTBEAT, SYS_STATUS, ATTITUDE, LOCAL_POSITION_NED, GLOBAL_POSITION_INT, VFR_HUD = 0, 1, 30, 32, 33, 74
MISSION_CURRENT, EKF_STATUS_REPORT, GPS_RAW_INT, NAMED_VALUE_FLOAT = 42, 193, 24, 251
STREAMABLE = frozenset(
    {
        HEARTBEAT,
        SYS_STATUS,
        ATTITUDE,
        LOCAL_POSITION_NED,
        GLOBAL_POSITION_INT,
        VFR_HUD,
        MISSION_CURRENT,
        EKF_STATUS_REPORT,
        GPS_RAW_INT,
    }
)
# ArduSub sends NAMED_VALUE_FLOAT only in its group: SET_MESSAGE_INTERVAL cannot stream it
# (GCS_Common.cpp, mavlink_id_to_ap_message_id: "MSG_NAMED_FLOAT messages can't really be streamed")
STATE_BUNDLE = frozenset({ATTITUDE, LOCAL_POSITION_NED})  # a state the peer answers
# REQUEST_DATA_STREAM groups (MAVProxy and older ground stations) -> the messages they carry
ALL_STREAMS = 0
DATA_STREAM_GROUPS = {
    # EXTENDED_STATUS (ArduPilot's MSG_CURRENT_WAYPOINT and MSG_GPS_RAW are in it; ArduSub's MSG_NAMED_FLOAT)
    2: (SYS_STATUS, MISSION_CURRENT, GPS_RAW_INT, NAMED_VALUE_FLOAT),
    6: (LOCAL_POSITION_NED, GLOBAL_POSITION_INT),  # POSITION
    10: (ATTITUDE,),  # EXTRA1
    11: (VFR_HUD,),  # EXTRA2
    12: (EKF_STATUS_REPORT,),  # EXTRA3 (ArduSub/GCS_Mavlink.cpp: STREAM_EXTRA3 carries EKF_STATUS_REPORT)
}


@dataclass
class Stream:
    interval: float  # s of simulated time (HEARTBEAT: wall time)
    next_due: float


class Streams:
    def __init__(self, step: float) -> None:
        self.step = step  # simulated time moves in physics steps: at most one message per step
        self.by_id: dict[int, Stream] = {}

    def set_interval(self, msg_id: int, interval: float, now: float) -> bool:
        """interval in s; < 0 turns a stream off, 0 asks for the default (1 Hz here)."""
        if msg_id not in STREAMABLE:
            return False
        self._set(msg_id, interval, now)
        return True

    def _set(self, msg_id: int, interval: float, now: float) -> None:
        if interval < 0:
            self.by_id.pop(msg_id, None)
            return
        interval = max(self.step, round((interval or 1.0) / self.step) * self.step)
        self.by_id[msg_id] = Stream(interval, now)

    def request_group(self, group: int, rate_hz: int, start: bool, now: float) -> None:
        groups = DATA_STREAM_GROUPS.values() if group == ALL_STREAMS else [DATA_STREAM_GROUPS.get(group, ())]
        for ids in groups:
            for msg_id in ids:
                self._set(msg_id, 1.0 / rate_hz if start and rate_hz > 0 else -1.0, now)

    def due(self, now: float) -> list[int]:
        """The stream messages due now (HEARTBEAT apart: it runs on wall time), in id order."""
        out = []
        for msg_id, s in sorted(self.by_id.items()):  # ATTITUDE (30) before LOCAL_POSITION_NED (32)
            if msg_id == HEARTBEAT or s.next_due > now + 1e-9:
                continue
            out.append(msg_id)
            s.next_due = max(s.next_due + s.interval, now + 0.5 * s.interval)
        return out

    def state_interval(self) -> float | None:
        s = self.by_id.get(LOCAL_POSITION_NED)
        return s.interval if s is not None else None

    def heartbeat_interval(self) -> float:
        s = self.by_id.get(HEARTBEAT)
        return s.interval if s is not None else 1.0  # ArduSub sends HEARTBEAT at 1 Hz regardless
