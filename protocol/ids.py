"""MAVLink system and component ids and ArduSub's flight modes, as plain numbers.

They are the dialect's own values (a test holds them equal); written here so that settings and `--help` need
not load the 23,000-line dialect module.
"""

VEHICLE_SYSID = 1
VEHICLE_COMPID = 1  # MAV_COMP_ID_AUTOPILOT1
GCS_SYSID = 255  # ArduSub's SYSID_MYGCS default: MANUAL_CONTROL is accepted from this system only
SERVICE_COMPID = 191  # MAV_COMP_ID_ONBOARD_COMPUTER

# ArduSub's custom_mode numbers (the dialect's SUB_MODE_*)
MODE_STABILIZE = 0
MODE_ALT_HOLD = 2
MODE_MANUAL = 19
# every mode ArduSub has (ArduSub/mode.h, the dialect's SUB_MODE enum), for naming them in logs and events
SUB_MODE_NAMES = {
    0: "STABILIZE",
    1: "ACRO",
    2: "ALT_HOLD",
    3: "AUTO",
    4: "GUIDED",
    7: "CIRCLE",
    9: "SURFACE",
    16: "POSHOLD",
    19: "MANUAL",
    20: "MOTOR_DETECT",
    21: "SURFTRAK",
}


def mode_name(custom_mode: int) -> str:
    """ArduSub's name for a HEARTBEAT's custom_mode, or `mode N` for one it does not have."""
    return SUB_MODE_NAMES.get(custom_mode, f"mode {custom_mode}")


# Commands and messages the service asks for (MAV_CMD_*, MAVLINK_MSG_ID_*, MAV_RESULT_*)
MAV_CMD_DO_PAUSE_CONTINUE = 193  # param1 0: pause (our stop), 1: continue (our resume)
MAV_CMD_DO_SET_MODE = 176
MAV_CMD_DO_SET_MISSION_CURRENT = 224  # the stored mission's current item (what QGC shows as flown)
MAV_CMD_MISSION_START = 300
MAV_CMD_COMPONENT_ARM_DISARM = 400
MAV_CMD_SET_MESSAGE_INTERVAL = 511
MAV_CMD_REQUEST_MESSAGE = 512
MAV_MODE_FLAG_CUSTOM_MODE_ENABLED = 1
MAV_MODE_FLAG_MANUAL_INPUT_ENABLED = 64
MAV_MODE_FLAG_SAFETY_ARMED = 128
MSG_ID_GPS_RAW_INT = 24
GPS_FIX_TYPE_3D = 3  # GPS_RAW_INT.fix_type: a position fix (a USBL's, on an ROV)
MSG_ID_ATTITUDE = 30
MSG_ID_LOCAL_POSITION_NED = 32
# STATUSTEXT's severities (MAV_SEVERITY_*): ArduSub sends its "#" feedback at INFO, its failsafes at CRITICAL
MAV_SEVERITY_CRITICAL = 2
MAV_SEVERITY_ERROR = 3
MAV_SEVERITY_WARNING = 4
MAV_SEVERITY_NOTICE = 5
MAV_SEVERITY_INFO = 6
MAV_RESULT_ACCEPTED = 0
MAV_RESULT_TEMPORARILY_REJECTED = 1
MAV_RESULT_DENIED = 2
MAV_RESULT_NAMES = {
    0: "ACCEPTED",
    1: "TEMPORARILY_REJECTED",
    2: "DENIED",
    3: "UNSUPPORTED",
    4: "FAILED",
    5: "IN_PROGRESS",
    6: "CANCELLED",
}
MAV_TYPE_ONBOARD_CONTROLLER = 18
MAV_TYPE_SUBMARINE = 12
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_AUTOPILOT_INVALID = 8
MAV_STATE_STANDBY = 3
MAV_STATE_ACTIVE = 4
MAV_STATE_CRITICAL = 5
MSG_ID_EKF_STATUS_REPORT = 193

# EKF_STATUS_FLAGS, the `flags` of EKF_STATUS_REPORT (mavlink common.xml / ardupilotmega.xml)
EKF_ATTITUDE = 1
EKF_VELOCITY_HORIZ = 2
EKF_VELOCITY_VERT = 4
EKF_POS_HORIZ_REL = 8
EKF_POS_HORIZ_ABS = 16
EKF_POS_VERT_ABS = 32
EKF_POS_VERT_AGL = 64
EKF_CONST_POS_MODE = 128
EKF_PRED_POS_HORIZ_REL = 256
EKF_PRED_POS_HORIZ_ABS = 512
EKF_UNINITIALIZED = 1024
