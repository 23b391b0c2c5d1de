"""The MAVLink messages auv-npc sends or reads, as frozen types. Field names are MAVLink's own.

Only the fields we use are declared; `codec.encode` fills the rest of a message with zeros, and `codec.decode`
reads only these. Text fields are `str`, arrays tuples. No module outside `protocol/` sees pymavlink's
objects.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from auv_npc.protocol.ids import MAV_AUTOPILOT_INVALID, MAV_MODE_FLAG_SAFETY_ARMED


@dataclass(frozen=True, slots=True)
class Message:
    NAME: ClassVar[str] = ""


# ---- vehicle status and state -------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Heartbeat(Message):
    NAME: ClassVar[str] = "HEARTBEAT"
    type: int
    autopilot: int
    base_mode: int
    custom_mode: int
    system_status: int
    mavlink_version: int = 3

    @property
    def is_autopilot(self) -> bool:
        """Companions, cameras and ground stations send MAV_AUTOPILOT_INVALID: their armed bit is not ours."""
        return self.autopilot != MAV_AUTOPILOT_INVALID

    @property
    def armed(self) -> bool:
        return bool(self.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)


@dataclass(frozen=True, slots=True)
class Attitude(Message):
    NAME: ClassVar[str] = "ATTITUDE"
    time_boot_ms: int
    roll: float
    pitch: float
    yaw: float
    rollspeed: float
    pitchspeed: float
    yawspeed: float


@dataclass(frozen=True, slots=True)
class LocalPositionNed(Message):
    NAME: ClassVar[str] = "LOCAL_POSITION_NED"
    time_boot_ms: int
    x: float
    y: float
    z: float
    vx: float
    vy: float
    vz: float


@dataclass(frozen=True, slots=True)
class Odometry(Message):
    NAME: ClassVar[str] = "ODOMETRY"
    time_usec: int
    frame_id: int
    child_frame_id: int
    x: float
    y: float
    z: float
    q: tuple[float, float, float, float]
    vx: float
    vy: float
    vz: float
    rollspeed: float
    pitchspeed: float
    yawspeed: float


@dataclass(frozen=True, slots=True)
class GlobalPositionInt(Message):
    NAME: ClassVar[str] = "GLOBAL_POSITION_INT"
    time_boot_ms: int
    lat: int  # degE7
    lon: int
    alt: int  # mm
    relative_alt: int
    vx: int  # cm/s
    vy: int
    vz: int
    hdg: int  # cdeg


@dataclass(frozen=True, slots=True)
class GpsRawInt(Message):
    """The autopilot's last position fix (from a USBL fed to it as GPS_INPUT, on an ROV)."""

    NAME: ClassVar[str] = "GPS_RAW_INT"
    time_usec: int
    fix_type: int  # GPS_FIX_TYPE: 0-1 none, 2 2D, 3 3D
    lat: int  # degE7
    lon: int
    alt: int  # mm
    eph: int = 65535  # HDOP x 100, unknown
    epv: int = 65535
    vel: int = 65535
    cog: int = 65535
    satellites_visible: int = 255


@dataclass(frozen=True, slots=True)
class VfrHud(Message):
    NAME: ClassVar[str] = "VFR_HUD"
    airspeed: float
    groundspeed: float
    heading: int
    throttle: int
    alt: float
    climb: float


@dataclass(frozen=True, slots=True)
class SysStatus(Message):
    NAME: ClassVar[str] = "SYS_STATUS"
    onboard_control_sensors_present: int
    onboard_control_sensors_enabled: int
    onboard_control_sensors_health: int
    load: int
    voltage_battery: int
    current_battery: int
    battery_remaining: int


@dataclass(frozen=True, slots=True)
class GpsGlobalOrigin(Message):
    NAME: ClassVar[str] = "GPS_GLOBAL_ORIGIN"
    latitude: int  # degE7
    longitude: int
    altitude: int  # mm
    time_usec: int = 0


@dataclass(frozen=True, slots=True)
class EkfStatusReport(Message):
    """The EKF's health; `flags` are EKF_STATUS_FLAGS (ArduPilot streams it in its EXTRA3 group)."""

    NAME: ClassVar[str] = "EKF_STATUS_REPORT"
    flags: int
    velocity_variance: float = 0.0
    pos_horiz_variance: float = 0.0
    pos_vert_variance: float = 0.0
    compass_variance: float = 0.0
    terrain_alt_variance: float = 0.0


@dataclass(frozen=True, slots=True)
class Statustext(Message):
    NAME: ClassVar[str] = "STATUSTEXT"
    severity: int
    text: str


@dataclass(frozen=True, slots=True)
class NamedValueFloat(Message):
    """A named number; ArduSub streams its pilot gain, lights and camera this way (protocol/pilot_gain.py)."""

    NAME: ClassVar[str] = "NAMED_VALUE_FLOAT"
    time_boot_ms: int
    name: str
    value: float


# ---- commands -----------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ManualControl(Message):
    NAME: ClassVar[str] = "MANUAL_CONTROL"
    target: int
    x: int
    y: int
    z: int
    r: int
    buttons: int = 0


@dataclass(frozen=True, slots=True)
class CommandLong(Message):
    NAME: ClassVar[str] = "COMMAND_LONG"
    target_system: int
    target_component: int
    command: int
    confirmation: int = 0
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    param5: float = 0.0
    param6: float = 0.0
    param7: float = 0.0

    @property
    def params(self) -> tuple[float, float, float, float, float, float, float]:
        return (self.param1, self.param2, self.param3, self.param4, self.param5, self.param6, self.param7)


@dataclass(frozen=True, slots=True)
class CommandAck(Message):
    NAME: ClassVar[str] = "COMMAND_ACK"
    command: int
    result: int
    progress: int = 0
    result_param2: int = 0
    target_system: int = 0
    target_component: int = 0


@dataclass(frozen=True, slots=True)
class SetMode(Message):
    NAME: ClassVar[str] = "SET_MODE"
    target_system: int
    base_mode: int
    custom_mode: int


@dataclass(frozen=True, slots=True)
class RequestDataStream(Message):
    NAME: ClassVar[str] = "REQUEST_DATA_STREAM"
    target_system: int
    target_component: int
    req_stream_id: int
    req_message_rate: int
    start_stop: int


# ---- parameters, time ---------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ParamRequestRead(Message):
    NAME: ClassVar[str] = "PARAM_REQUEST_READ"
    target_system: int
    target_component: int
    param_id: str
    param_index: int = -1


@dataclass(frozen=True, slots=True)
class ParamRequestList(Message):
    NAME: ClassVar[str] = "PARAM_REQUEST_LIST"
    target_system: int
    target_component: int


@dataclass(frozen=True, slots=True)
class ParamSet(Message):
    NAME: ClassVar[str] = "PARAM_SET"
    target_system: int
    target_component: int
    param_id: str
    param_value: float
    param_type: int


@dataclass(frozen=True, slots=True)
class ParamValue(Message):
    NAME: ClassVar[str] = "PARAM_VALUE"
    param_id: str
    param_value: float
    param_type: int
    param_count: int
    param_index: int


@dataclass(frozen=True, slots=True)
class Timesync(Message):
    """tc1 = 0: a request stamped ts1; tc1 != 0: the answer (this pymavlink's TIMESYNC has no target)."""

    NAME: ClassVar[str] = "TIMESYNC"
    tc1: int
    ts1: int


@dataclass(frozen=True, slots=True)
class SetupSigning(Message):
    NAME: ClassVar[str] = "SETUP_SIGNING"
    target_system: int
    target_component: int
    secret_key: tuple[int, ...]
    initial_timestamp: int
