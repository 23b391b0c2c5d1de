"""MAVLink set-up in one place: MAVLink 2 and the ardupilotmega dialect, chosen before pymavlink loads.

pymavlink picks its wire version and dialect from the environment when it is first imported (defaults: v1 and
`all`), so everything in this project imports pymavlink through this module.
"""

from __future__ import annotations

import os
import sys

_DIALECT = "ardupilotmega"

if "pymavlink.mavutil" in sys.modules and os.environ.get("MAVLINK20") != "1":
    raise ImportError("pymavlink was imported before protocol.mavlink could select MAVLink 2")
os.environ["MAVLINK20"] = "1"
os.environ["MAVLINK_DIALECT"] = _DIALECT

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import ardupilotmega as mav  # noqa: E402

mavutil.set_dialect(_DIALECT)

# ArduSub flight modes (custom_mode numbers) that the SITL emulates and the service uses.
MODE_STABILIZE = 0
MODE_ALT_HOLD = 2
MODE_MANUAL = 19
SUB_MODES = {"STABILIZE": MODE_STABILIZE, "ALT_HOLD": MODE_ALT_HOLD, "MANUAL": MODE_MANUAL}

VEHICLE_SYSID = 1
VEHICLE_COMPID = mav.MAV_COMP_ID_AUTOPILOT1
GCS_SYSID = 255  # ArduSub's SYSID_MYGCS default: MANUAL_CONTROL is accepted from this system only
SERVICE_COMPID = mav.MAV_COMP_ID_ONBOARD_COMPUTER


def connect(device: str, source_system: int, source_component: int) -> mavutil.mavfile:
    """A pymavlink connection (pymavlink's own connection strings) that speaks MAVLink 2."""
    conn = mavutil.mavlink_connection(
        device, source_system=source_system, source_component=source_component, autoreconnect=True
    )
    conn.WIRE_PROTOCOL_VERSION = "2.0"
    if not isinstance(conn.mav, mav.MAVLink):
        raise RuntimeError(f"pymavlink did not load the {_DIALECT} MAVLink 2 dialect")
    return conn


def param_id(name: str) -> bytes:
    """PARAM_* ids are 16 bytes, NUL-padded when shorter."""
    raw = name.encode("ascii")
    if len(raw) > 16:
        raise ValueError(f"parameter name {name!r} is longer than 16 characters")
    return raw


def param_name(raw: str | bytes) -> str:
    text = raw.decode("ascii", "replace") if isinstance(raw, bytes) else raw
    return text.rstrip("\x00")


__all__ = [
    "GCS_SYSID",
    "MODE_ALT_HOLD",
    "MODE_MANUAL",
    "MODE_STABILIZE",
    "SERVICE_COMPID",
    "SUB_MODES",
    "VEHICLE_COMPID",
    "VEHICLE_SYSID",
    "connect",
    "mav",
    "mavutil",
    "param_id",
    "param_name",
]
