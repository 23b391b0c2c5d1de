"""The preflight's checks, pure: is this vehicle the one the profile describes, does it know where it is, is
the mission within reach, is the link signed as configured? Expectations and observations in, one `Check`
each out. docs/preflight.md says what each check reads and how to fix what it names."""

from __future__ import annotations

import itertools
import math
import statistics
from dataclasses import dataclass
from enum import Enum

from auv_npc.protocol.ids import (
    EKF_CONST_POS_MODE,
    EKF_POS_HORIZ_ABS,
    EKF_POS_HORIZ_REL,
    EKF_UNINITIALIZED,
    MAV_TYPE_SUBMARINE,
)
from auv_npc.protocol.pilot_gain import GAIN_TOLERANCE
from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS, boot_gain, button_gain
from auv_npc.vehicles.profile_file import FRAME_CONFIGS

FRAME_PARAM = "FRAME_CONFIG"
# ArduSub's joystick parameters: the pilot gain it boots with scales MANUAL_CONTROL, JS_THR_GAIN the throttle
GAIN_PARAMS = tuple(JOYSTICK_DEFAULTS)
STALE_S = 3.0  # wall time: generous, a lockstep SITL not yet answered steps once a second
RATE_SLACK = 1.5  # the position stream may come this much slower than asked (vehicle time) and pass
FRAME_NAMES = {v: k for k, v in FRAME_CONFIGS.items()}
HINT = "a BlueROV2 needs a DVL and/or USBL feeding ArduSub and its EKF origin set (docs/preflight.md)"


class CheckStatus(Enum):
    OK = "ok"
    FAIL = "fail"
    SKIPPED = "skipped"


@dataclass(frozen=True)
class Check:
    name: str
    status: CheckStatus
    line: str  # one line: what is wrong and how to fix it (or what was found)


@dataclass(frozen=True)
class Expectations:
    """What the profile and the settings say the vehicle should be."""

    profile: str = "infante"
    frame: int | None = None  # FRAME_CONFIG the profile implies (None: the profile names no frame)
    needs_origin: bool = False  # a .plan or the vehicle's mission: latitudes need GPS_GLOBAL_ORIGIN
    mission: str = "paper-circle"
    radius_m: float = 10_000.0  # operating_radius_m
    period: float = 0.05  # the state stream's requested interval, s
    signing: bool = False  # a signing key is configured
    pilot_gain: float | None = None  # JS_GAIN_DEFAULT the commands are computed for (None: not checked)


@dataclass(frozen=True)
class Observations:
    vehicle_type: int | None = None  # HEARTBEAT type
    frame: float | None = None  # FRAME_CONFIG as the vehicle reports it
    ekf_flags: int | None = None
    origin: tuple[float, float] | None = None  # GPS_GLOBAL_ORIGIN, deg
    positions: tuple[tuple[float, float], ...] = ()  # (wall s, vehicle s) of the last LOCAL_POSITION_NEDs
    attitude_at: float | None = None  # wall s of the last ATTITUDE
    mission_extent_m: float | None = None  # farthest point of the mission from the origin
    frames_arrived: bool = False  # an autopilot frame got through the codec (with a key: signed by it)
    joystick: tuple[tuple[str, float], ...] = ()  # the GAIN_PARAMS the vehicle reported, (name, value)
    running_gain: float | None = None  # the pilot gain the vehicle streams (None: not heard)


def evaluate(exp: Expectations, obs: Observations, now: float) -> tuple[Check, ...]:
    return (
        _vehicle_type(obs),
        _frame(exp, obs),
        _pilot_gain(exp, obs),
        _position_stream(exp, obs, now),
        _ekf(obs),
        _origin(exp, obs),
        _mission_radius(exp, obs),
        _signing(exp, obs),
    )


def _vehicle_type(obs: Observations) -> Check:
    if obs.vehicle_type is None:
        return Check("vehicle_type", CheckStatus.FAIL, "no autopilot HEARTBEAT yet")
    if obs.vehicle_type != MAV_TYPE_SUBMARINE:
        return Check(
            "vehicle_type",
            CheckStatus.FAIL,
            f"HEARTBEAT type {obs.vehicle_type} is not MAV_TYPE_SUBMARINE ({MAV_TYPE_SUBMARINE}): this "
            "service flies ArduSub; point --vehicle-sysid/--vehicle-compid at the sub's autopilot",
        )
    return Check("vehicle_type", CheckStatus.OK, "a submarine (HEARTBEAT type MAV_TYPE_SUBMARINE)")


def _frame_name(value: float) -> str:
    return FRAME_NAMES.get(round(value), "unknown")


def _frame(exp: Expectations, obs: Observations) -> Check:
    if exp.frame is None:
        line = f"profile {exp.profile} names no frame: {FRAME_PARAM} not checked"
        return Check("frame", CheckStatus.SKIPPED, line)
    want = f"{exp.frame} ({_frame_name(exp.frame)})"
    if obs.frame is None:
        return Check(
            "frame", CheckStatus.FAIL, f"no {FRAME_PARAM} from the vehicle yet (profile wants {want})"
        )
    if round(obs.frame) != exp.frame:
        return Check(
            "frame",
            CheckStatus.FAIL,
            f"{FRAME_PARAM} = {round(obs.frame)} ({_frame_name(obs.frame)}) but profile {exp.profile} is "
            f"{want}: start with the profile of this vehicle (--profile) or set {FRAME_PARAM} on it",
        )
    return Check("frame", CheckStatus.OK, f"{FRAME_PARAM} = {want}, as profile {exp.profile} says")


def _pilot_gain(exp: Expectations, obs: Observations) -> Check:
    if exp.pilot_gain is None:
        return Check(
            "pilot_gain", CheckStatus.SKIPPED, "commands are linear in force: the joystick gains not checked"
        )
    seen = dict(obs.joystick)
    missing = [name for name in GAIN_PARAMS if name not in seen]
    if missing:
        return Check("pilot_gain", CheckStatus.FAIL, f"no {', '.join(missing)} from the vehicle yet")
    bad = [f"{name} = {seen[name]}" for name in GAIN_PARAMS if not math.isfinite(seen[name])]
    if bad:
        return Check("pilot_gain", CheckStatus.FAIL, f"{', '.join(bad)} from the vehicle: not a number")
    gain, throttle = boot_gain(seen), seen["JS_THR_GAIN"]
    given = ", ".join(f"{name} = {seen[name]:g}" for name in GAIN_PARAMS[:3])
    problems = []
    if not abs(gain - exp.pilot_gain) <= GAIN_TOLERANCE:
        problems.append(
            f"ArduSub boots with a pilot gain of {gain:.3g} ({given}) but profile {exp.profile} computes its "
            f"sticks for {exp.pilot_gain:g}: set JS_GAIN_DEFAULT = {exp.pilot_gain:g}, within JS_GAIN_MIN "
            "and JS_GAIN_MAX, and reboot the vehicle (ArduSub reads them at boot), or [actuators] pilot_gain "
            "in the profile"
        )
    if not abs(throttle - 1.0) <= GAIN_TOLERANCE:
        problems.append(
            f"JS_THR_GAIN = {throttle:g} scales the throttle the service computes for 1: set JS_THR_GAIN = 1"
        )
    running, note = obs.running_gain, ""
    if running is not None and button_gain(running, seen) is None:
        # the gain in use is not one these parameters give: they changed since the boot, and the sticks
        # could be computed for neither
        problems.append(
            f"ArduSub runs a pilot gain of {running:.3g} (its PilotGain), which its joystick parameters "
            f"({given}, JS_GAIN_STEPS = {seen['JS_GAIN_STEPS']:g}) cannot give: reboot the vehicle"
        )
    elif running is not None and abs(running - gain) > GAIN_TOLERANCE:
        note = f"; it runs {running:.3g} (its PilotGain), not the boot gain: the sticks follow it"
    elif running is None:
        note = "; no PilotGain heard by this check (SRn_EXT_STAT): a press may be known by its text alone"
    if problems:
        return Check("pilot_gain", CheckStatus.FAIL, "; ".join(problems))
    return Check(
        "pilot_gain",
        CheckStatus.OK,
        f"pilot gain {gain:g} ({given}), JS_THR_GAIN 1, as profile {exp.profile} says{note}",
    )


def _position_stream(exp: Expectations, obs: Observations, now: float) -> Check:
    name = "position_stream"
    if not obs.positions or now - obs.positions[-1][0] > STALE_S:
        seen = "ATTITUDE arrives" if obs.attitude_at is not None else "nor ATTITUDE"
        since = "ever" if not obs.positions else f"for {now - obs.positions[-1][0]:.0f} s"
        line = (
            f"no LOCAL_POSITION_NED from the vehicle {since} ({seen}): it has no position estimate — {HINT}"
        )
        return Check(name, CheckStatus.FAIL, line)
    if len(obs.positions) < 3:
        return Check(name, CheckStatus.FAIL, "LOCAL_POSITION_NED: too few yet to know its rate")
    times = [t for _, t in obs.positions]
    interval = statistics.median(b - a for a, b in itertools.pairwise(times))
    if interval > RATE_SLACK * exp.period:
        return Check(
            name,
            CheckStatus.FAIL,
            f"LOCAL_POSITION_NED every {interval:.3f} s, asked for every {exp.period:g} s: another ground "
            "station may have set its rate over ours (MAVProxy's --streamrate), or the link is losing it",
        )
    return Check(name, CheckStatus.OK, f"LOCAL_POSITION_NED every {interval:.3f} s (asked: {exp.period:g} s)")


def usable_position(flags: int) -> bool:
    """A horizontal position the controller can fly on: relative (a DVL's dead reckoning) or absolute
    (USBL, GPS at the surface), and the EKF not in constant-position mode (no position source, it holds the
    last one). ArduSub's own position modes ask more once armed: absolute and not constant
    (ArduSub/system.cpp, Sub::ekf_position_ok)."""
    good = flags & (EKF_POS_HORIZ_REL | EKF_POS_HORIZ_ABS)
    return bool(good) and not flags & (EKF_CONST_POS_MODE | EKF_UNINITIALIZED)


def _ekf(obs: Observations) -> Check:
    if obs.ekf_flags is None:
        return Check("ekf", CheckStatus.FAIL, "no EKF_STATUS_REPORT from the vehicle yet (asked for it)")
    f = obs.ekf_flags
    if not usable_position(f):
        why = "in constant-position mode" if f & EKF_CONST_POS_MODE else "without a horizontal position"
        if f & EKF_UNINITIALIZED:
            why = "not initialised"
        return Check("ekf", CheckStatus.FAIL, f"EKF flags 0x{f:04x}: the estimator is {why} — {HINT}")
    kind = "absolute" if f & EKF_POS_HORIZ_ABS else "relative"
    return Check("ekf", CheckStatus.OK, f"EKF flags 0x{f:04x}: a good {kind} horizontal position")


def _origin(exp: Expectations, obs: Observations) -> Check:
    if obs.origin is not None:
        return Check("origin", CheckStatus.OK, f"EKF origin {obs.origin[0]:.6f}, {obs.origin[1]:.6f}")
    if exp.needs_origin:
        return Check(
            "origin",
            CheckStatus.FAIL,
            f"no GPS_GLOBAL_ORIGIN: mission {exp.mission} is in latitude/longitude and needs the EKF origin "
            "set (QGroundControl or BlueOS: set the EKF origin; a USBL or GPS fix sets it too)",
        )
    return Check(
        "origin",
        CheckStatus.OK,
        f"no GPS_GLOBAL_ORIGIN, not needed: mission {exp.mission} is in local metres",
    )


def _mission_radius(exp: Expectations, obs: Observations) -> Check:
    extent = obs.mission_extent_m
    if extent is None:
        return Check("mission_radius", CheckStatus.FAIL, f"mission {exp.mission} not planned yet")
    if extent > exp.radius_m:
        return Check(
            "mission_radius",
            CheckStatus.FAIL,
            f"mission {exp.mission} reaches {extent:.0f} m from the origin, beyond operating_radius_m "
            f"{exp.radius_m:g}: raise --operating-radius-m or plan a mission nearer the origin",
        )
    line = f"mission within {extent:.0f} m of the origin (radius {exp.radius_m:g} m)"
    return Check("mission_radius", CheckStatus.OK, line)


def _signing(exp: Expectations, obs: Observations) -> Check:
    if not exp.signing:
        return Check("signing", CheckStatus.OK, "unsigned, as configured (no --signing-key-file)")
    if not obs.frames_arrived:
        line = "no frame signed with our key from the vehicle yet: check the key"
        return Check("signing", CheckStatus.FAIL, line)
    # a keyed codec drops unsigned and wrongly signed frames: what reached us was signed with our key
    return Check("signing", CheckStatus.OK, "the vehicle's frames arrive signed with our key")


def reference_extent(sample: object, end_time: float, points: int = 400) -> float:
    """The farthest a mission's path goes from the origin, sampled along it (`sample(t).eta`)."""
    span = end_time if math.isfinite(end_time) and end_time > 0 else 0.0
    ts = [span * i / points for i in range(points + 1)]
    return max(math.hypot(*sample(t).eta[:2]) for t in ts)  # type: ignore[operator]


def summary(checks: tuple[Check, ...]) -> str:
    return "; ".join(f"{c.name} {c.status.value}: {c.line}" for c in checks)
