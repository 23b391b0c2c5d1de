"""What the vehicle tells a ground station about itself, as ArduSub would: typed messages from the sim state.

Pure. The state messages come from `protocol.state` (the same code the service decodes them with); positions
on the globe are turned into latitude/longitude about the home position with pymap3d, not a flat-earth sum.
"""

from __future__ import annotations

import dataclasses
import math

from auv_npc.geometry.frames import body_to_earth
from auv_npc.protocol.ids import (
    EKF_ATTITUDE,
    EKF_CONST_POS_MODE,
    EKF_POS_HORIZ_ABS,
    EKF_POS_HORIZ_REL,
    EKF_POS_VERT_ABS,
    EKF_PRED_POS_HORIZ_ABS,
    EKF_PRED_POS_HORIZ_REL,
    EKF_VELOCITY_HORIZ,
    EKF_VELOCITY_VERT,
    GPS_FIX_TYPE_3D,
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
    MAV_MODE_FLAG_MANUAL_INPUT_ENABLED,
    MAV_MODE_FLAG_SAFETY_ARMED,
    MAV_STATE_ACTIVE,
    MAV_STATE_CRITICAL,
    MAV_STATE_STANDBY,
    MAV_TYPE_SUBMARINE,
)
from auv_npc.protocol.messages import (
    EkfStatusReport,
    GlobalPositionInt,
    GpsRawInt,
    Heartbeat,
    Message,
    NamedValueFloat,
    SysStatus,
    VfrHud,
)
from auv_npc.protocol.pilot_gain import PILOT_GAIN_NAME
from auv_npc.protocol.state import state_messages
from auv_npc.sitl.ardusub import SubState
from auv_npc.sitl.dynamics import Environment, PlantState
from auv_npc.sitl.heave import HeaveState
from auv_npc.sitl.rigid_body import LEVEL, TiltState, estimated_velocity
from auv_npc.sitl.settings import SitlConfig
from auv_npc.sitl.streams import (
    ATTITUDE,
    EKF_STATUS_REPORT,
    GLOBAL_POSITION_INT,
    GPS_RAW_INT,
    LOCAL_POSITION_NED,
    NAMED_VALUE_FLOAT,
    SYS_STATUS,
    VFR_HUD,
)

# MAV_SYS_STATUS_SENSOR_3D_GYRO | MAV_SYS_STATUS_SENSOR_RC_RECEIVER
SENSORS = 1 | (1 << 16)
# A healthy EKF with a position (a DVL and a USBL feeding it, the origin set); without one, as ArduPilot's
# EKF3 reports itself with no horizontal aiding: attitude, vertical (the depth sensor), constant position.
EKF_WITH_POSITION = (
    EKF_ATTITUDE
    | EKF_VELOCITY_HORIZ
    | EKF_VELOCITY_VERT
    | EKF_POS_HORIZ_REL
    | EKF_POS_HORIZ_ABS
    | EKF_POS_VERT_ABS
    | EKF_PRED_POS_HORIZ_REL
    | EKF_PRED_POS_HORIZ_ABS
)
EKF_WITHOUT_POSITION = EKF_ATTITUDE | EKF_VELOCITY_VERT | EKF_POS_VERT_ABS | EKF_CONST_POS_MODE


def heartbeat(sub: SubState) -> Heartbeat:
    base = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | MAV_MODE_FLAG_MANUAL_INPUT_ENABLED
    if sub.armed:
        base |= MAV_MODE_FLAG_SAFETY_ARMED
    status = MAV_STATE_CRITICAL if sub.failsafe else (MAV_STATE_ACTIVE if sub.armed else MAV_STATE_STANDBY)
    return Heartbeat(MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_ARDUPILOTMEGA, base, sub.mode, status)


def state_report(
    t: float,
    pose: tuple[float, float, float],
    depth: float,
    ground_velocity: tuple[float, float, float],
    heave_rate: float = 0.0,
) -> list[Message]:
    """ATTITUDE and LOCAL_POSITION_NED of one instant (they travel as one bundle: one fate on the link)."""
    u, v, r = ground_velocity
    return list(state_messages(t, pose[0], pose[1], depth, pose[2], u, v, r, heave_rate))


def global_position(
    t: float, pose: tuple[float, float, float], depth: float, vn: float, ve: float, home: tuple[float, float]
) -> GlobalPositionInt:
    import pymap3d

    lat, lon, alt = pymap3d.ned2geodetic(pose[0], pose[1], depth, home[0], home[1], 0.0)
    hdg = round(math.degrees(pose[2]) % 360.0 * 100) % 36000
    return GlobalPositionInt(
        round(t * 1000),
        round(lat * 1e7),
        round(lon * 1e7),
        round(alt * 1000),
        round(-depth * 1000),
        round(vn * 100),
        round(ve * 100),
        0,
        hdg,
    )


def gps_raw(fix: tuple[float, float, float] | None, home: tuple[float, float]) -> GpsRawInt:
    """The last USBL fix as ArduSub reports what GPS_INPUT gave it: stamped when it arrived (boot time);
    no fix yet (or no USBL): fix type 0."""
    if fix is None:
        return GpsRawInt(0, 0, 0, 0, 0)
    import pymap3d

    lat, lon, _ = pymap3d.ned2geodetic(fix[1], fix[2], 0.0, home[0], home[1], 0.0)
    return GpsRawInt(round(fix[0] * 1e6), GPS_FIX_TYPE_3D, round(lat * 1e7), round(lon * 1e7), 0, eph=30)


def vfr_hud(pose: tuple[float, float, float], depth: float, vn: float, ve: float) -> VfrHud:
    return VfrHud(0.0, math.hypot(vn, ve), round(math.degrees(pose[2]) % 360.0), 0, -depth, 0.0)


def sys_status() -> SysStatus:
    return SysStatus(SENSORS, SENSORS, SENSORS, 100, 16000, 500, 90)


def stream_message(
    msg_id: int,
    t: float,
    state: PlantState,
    heave: HeaveState,
    env: Environment,
    config: SitlConfig,
    sub: SubState,
    current: tuple[float, float] | None = None,
    navigated: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None,
    fix: tuple[float, float, float] | None = None,
    tilt: TiltState = LEVEL,
) -> list[Message]:
    """The stream message `msg_id` of the current simulated state (in `current` when the water moves), or
    of the autopilot's estimate of it (`navigated`: pose and the velocity in the heading's frame,
    sitl/navigation.py). An estimator knows the attitude: a tilted hull's velocity is turned by all of it,
    and vz is the depth rate (rigid_body.estimated_velocity)."""
    velocity, heave_rate = estimated_velocity(env, state, heave, tilt, current)
    if navigated is not None:
        pose, velocity = navigated
    else:
        pose = (state[0], state[1], state[2])
    vn, ve, _ = body_to_earth(pose[2], velocity[0], velocity[1], 0.0)
    depth = heave[0]
    if msg_id == ATTITUDE:
        attitude = state_report(t, pose, depth, velocity, heave_rate)[0]
        if tilt == LEVEL:
            return [attitude]
        roll, pitch, p, q = tilt[:4]
        return [dataclasses.replace(attitude, roll=roll, pitch=pitch, rollspeed=p, pitchspeed=q)]
    if msg_id == LOCAL_POSITION_NED:
        # without a position ArduPilot sends no LOCAL_POSITION_NED at all, whatever its stream's rate
        return [] if not config.has_position else state_report(t, pose, depth, velocity, heave_rate)[1:]
    if msg_id == EKF_STATUS_REPORT:
        return [EkfStatusReport(EKF_WITH_POSITION if config.has_position else EKF_WITHOUT_POSITION)]
    if msg_id == GLOBAL_POSITION_INT:
        return [global_position(t, pose, depth, vn, ve, config.home)]
    if msg_id == GPS_RAW_INT:
        return [gps_raw(fix, config.home)]
    if msg_id == VFR_HUD:
        return [vfr_hud(pose, depth, vn, ve)]
    if msg_id == SYS_STATUS:
        return [sys_status()]
    if msg_id == NAMED_VALUE_FLOAT:
        # of ArduSub's send_info only the pilot gain: the others are lights, camera and tether the SITL lacks
        return [NamedValueFloat(round(t * 1000.0), PILOT_GAIN_NAME, sub.gain)]
    return [heartbeat(sub)]
