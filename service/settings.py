"""The service's settings, each declared once: TOML key, `auv-npc serve` option, default, help and check."""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auv_npc.protocol.connection import connection_problem
from auv_npc.protocol.ids import GCS_SYSID, SERVICE_COMPID, VEHICLE_COMPID, VEHICLE_SYSID
from auv_npc.protocol.telemetry_keys import key_chunk_problem
from auv_npc.protocol.zenoh_session import ZenohSettings
from auv_npc.service.control.reference import CONTROL_PERIOD_S
from auv_npc.settings.fields import in_range, load, non_negative, positive, read_toml, setting, validate

if TYPE_CHECKING:
    from auv_npc.service.mission.catalogue import MissionSpec

# The controller's presets by name, without importing the controller (and its compiler):
# a test holds these equal to the registries themselves.
PRESET_NAMES = ("paper", "anchored", "default", "default-current", "default-linear", "none", "oracle")
ENGAGE_MODES = ("command", "on-arm")
_ID = in_range(1, 255)


def _profile_problem(value: str) -> str | None:
    from auv_npc.vehicles.profile import load_profile, profile_problem  # reads files: not for --help's sake

    problem = profile_problem(value)
    return problem if problem is not None else _controller_problem(load_profile(value).controller)


def _controller_problem(named: str) -> str | None:
    if named and named not in PRESET_NAMES:
        return f"its controller = {named!r} is not a controller preset; choose from {', '.join(PRESET_NAMES)}"
    return None


def flown_preset(asked: str | None, profile: str) -> str:
    """The preset flown: the one asked for, else the vehicle profile's `controller`, else `default`. The
    profile's choice is measured on that vehicle (docs/controller.md, "Which preset flies a vehicle")."""
    if asked is not None:
        return asked
    from auv_npc.vehicles.profile import load_profile  # reads a file: not for --help's sake

    named = load_profile(profile).controller
    if (problem := _controller_problem(named)) is not None:
        raise ValueError(f"vehicle profile {profile}: {problem}")
    return named or "default"


def _mission_problem(name: str) -> str | None:
    from auv_npc.service.mission.catalogue import mission_problem  # parses files: not for --help's sake

    return mission_problem(name)


@dataclass(frozen=True)
class ServiceConfig:
    mavlink: str = setting(
        "udpin:0.0.0.0:14550",
        "pymavlink connection string to the vehicle",
        check=connection_problem,
        metavar="CONNECTION",
    )
    preset: str | None = setting(
        None,
        "controller preset (default: the one the vehicle profile names as its controller, else default)",
        choices=PRESET_NAMES,
    )
    delay: float = setting(
        2.0, "input delay d to compensate, s (Example 5's)", check=non_negative, metavar="S"
    )
    profile: str = setting(
        "infante",
        "vehicle profile: the controller's nominal model and limits (infante, bluerov2-heavy, or a "
        "TOML file)",
        check=_profile_problem,
        metavar="NAME|FILE",
    )
    mission: str = setting(
        "paper-circle",
        "paper-circle, lawnmower, vehicle (the mission stored on it), a mission file (.toml) "
        "or a QGroundControl plan (.plan)",
        check=_mission_problem,
        metavar="MISSION",
    )
    mission_speed: float | None = setting(
        None,
        "m/s for the lawnmower, plans and vehicle missions (default: 60 % of the profile's speed limit)",
        check=positive,
        metavar="MPS",
    )
    # --mission lawnmower: the standard survey by default (docs/missions.md); its speed is --mission-speed
    lawnmower_length: float = setting(
        40.0, "lawnmower: length of each line, m", check=in_range(1.0, 10_000.0), metavar="M"
    )
    lawnmower_width: float = setting(
        30.0,
        "lawnmower: across the lines, m: a line every --lawnmower-spacing from 0 to this (30 m: 4 lines)",
        check=in_range(1.0, 10_000.0),
        metavar="M",
    )
    lawnmower_spacing: float = setting(
        10.0, "lawnmower: between lines, m (at most the width)", check=in_range(0.5, 10_000.0), metavar="M"
    )
    lawnmower_heading: float = setting(
        0.0,
        "lawnmower: direction of the first line, deg clockwise from north; the next lie to its starboard",
        check=in_range(-360.0, 360.0),
        metavar="DEG",
    )
    lawnmower_depth: float = setting(
        2.0, "lawnmower: depth held, m, positive down", check=in_range(0.0, 1_000.0), metavar="M"
    )
    after_takeover: str = setting(
        "resume",
        "when the pilot hands back: resume the mission where it has got to, or restart it",
        choices=("resume", "restart"),
    )
    on_mission_change: str = setting(
        "hold",
        "the vehicle's mission changed while flying --mission vehicle (a ground station uploaded one): "
        "hold the mission downloaded at start, or follow the new one (downloaded, flown from a fresh rejoin "
        "at its first item)",
        choices=("hold", "follow"),
    )
    arm: bool = setting(
        False,
        "set MANUAL mode and arm the vehicle (never done unless asked; --no-arm undoes a file's arm = true)",
    )
    engage: str = setting(
        "command",
        "when guidance takes the vehicle: command (an operator's MAV_CMD_MISSION_START to this service: "
        "`auv-npc engage`, MAVProxy, QGroundControl's MAVLink console; arming alone never engages) or "
        "on-arm (as soon as it is armed in MANUAL with fresh state: for CI and the SITL)",
        choices=ENGAGE_MODES,
    )
    duration: float | None = setting(
        None, "stop after this much vehicle time from the first state, s", check=positive, metavar="S"
    )
    out: Path | None = setting(
        None,
        "write metrics.json and trace.npz on exit into a new folder DIR/YYYYMMDD-HHMMSS, DIR/latest "
        "pointing at it",
        metavar="DIR",
    )
    sysid: int = setting(GCS_SYSID, "our MAVLink system id (the vehicle's SYSID_MYGCS)", check=_ID)
    compid: int = setting(SERVICE_COMPID, "our MAVLink component id", check=_ID)
    vehicle_sysid: int = setting(VEHICLE_SYSID, "the autopilot's system id", check=_ID)
    vehicle_compid: int = setting(VEHICLE_COMPID, "the autopilot's component id", check=_ID)
    rate_hz: float = setting(
        1.0 / CONTROL_PERIOD_S,
        "state stream and control rate; d must be a multiple of 1/rate",
        check=positive,
        option="--rate",
        metavar="HZ",
    )
    stale_timeout: float = setting(
        0.5, "neutral when no fresh state has come for this long, s", check=positive, metavar="S"
    )
    full_scale: tuple[float, float, float] | None = setting(
        None,
        "wrench at MANUAL_CONTROL +-1000: X N, Y N, N N m (default: the profile's)",
        check=positive,
        metavar=("X", "Y", "N"),
    )
    compensate_age: bool = setting(False, "add the TIMESYNC-measured state age to the predictor's horizon")
    fix_fusion: bool = setting(
        True,
        "fly on the autopilot's LOCAL_POSITION_NED even where it streams raw position fixes (GPS_RAW_INT "
        "from a USBL): no fusion of them at their measurement time, no compass bias learnt",
        option="--no-fix-fusion",
    )
    usbl_latency: float = setting(
        0.5,
        "the USBL's fixes arrive this long after they were measured, s (under the 3 s the fusion keeps)",
        check=lambda v: None if 0.0 <= v < 3.0 else "must be >= 0 s and under 3 s",
        metavar="S",
    )
    usbl_std: float = setting(0.3, "the USBL fixes' noise, each axis, m", check=positive, metavar="M")
    warm_up: bool = setting(
        True,
        "do not rehearse the last state on a replica of the pilot just before the next is due (realtime "
        "only; docs/architecture.md, 'Keeping the loop warm')",
        option="--no-warm-up",
    )
    heartbeat_timeout: float = setting(
        30.0,
        "give up when no autopilot HEARTBEAT has come for this long at start, s",
        check=positive,
        metavar="S",
    )
    signing_key_file: Path | None = setting(
        None,
        "MAVLink 2 signing: a file holding the key (64 hex digits) or MAVProxy passphrase; never the "
        "key itself on the command line",
        metavar="FILE",
    )
    signing_link_id: int = setting(0, "MAVLink 2 signing link id of this service", check=in_range(0, 255))
    operating_radius_m: float = setting(
        10_000.0, "a state farther than this from the origin is implausible, m", check=positive, metavar="M"
    )
    max_speed_mps: float = setting(
        5.0, "a state faster than this is implausible, m/s", check=positive, metavar="MPS"
    )
    max_yaw_rate_dps: float = setting(
        180.0, "a state turning faster than this is implausible, deg/s", check=positive, metavar="DPS"
    )
    max_tilt_deg: float = setting(
        30.0,
        "a vehicle rolled or pitched beyond this while flying ends the run with neutral: the controller "
        "flies a level hull, deg",
        check=in_range(1.0, 90.0),
        metavar="DEG",
    )
    vehicle_id: str = setting("1", "telemetry keys auv/<ID>/...", check=key_chunk_problem, metavar="ID")
    telemetry: bool = setting(True, "do not publish telemetry on Zenoh", option="--no-telemetry")
    zenoh: ZenohSettings = setting(ZenohSettings(), "Zenoh session")

    def __post_init__(self) -> None:
        validate(self)
        _lawnmower_fits(self)

    @property
    def control_period(self) -> float:
        return 1.0 / self.rate_hz

    @functools.cached_property
    def flown_preset(self) -> str:
        """Resolved once: a profile file edited mid-run does not change what the records say flew."""
        return flown_preset(self.preset, self.profile)


def _lawnmower_fits(config: ServiceConfig) -> None:
    if config.lawnmower_spacing > config.lawnmower_width:
        raise ValueError(
            f"lawnmower_spacing (--lawnmower-spacing) = {config.lawnmower_spacing:g} is more than "
            f"lawnmower_width (--lawnmower-width) = {config.lawnmower_width:g}: a lawnmower needs two lines"
        )


def mission_spec(config: ServiceConfig) -> MissionSpec:
    """The mission `serve`'s settings name, with the lawnmower shaped by its own."""
    from auv_npc.service.mission.catalogue import MissionSpec
    from auv_npc.service.mission.lawnmower import Lawnmower

    survey = Lawnmower(
        length=config.lawnmower_length,
        width=config.lawnmower_width,
        spacing=config.lawnmower_spacing,
        heading=math.radians(config.lawnmower_heading),
    )
    return MissionSpec(
        config.mission, config.mission_speed, survey=survey, survey_depth=config.lawnmower_depth
    )


def add_serve_options(parser: argparse.ArgumentParser) -> None:
    from auv_npc.settings.fields import add_options

    parser.add_argument(
        "--config", default=None, metavar="FILE", help="TOML file of settings (command line wins)"
    )
    add_options(parser, ServiceConfig)


def config_from_args(args: argparse.Namespace) -> ServiceConfig:
    """defaults < --config FILE < command line; a bad value is one ValueError line naming the setting."""
    path = Path(args.config) if getattr(args, "config", None) else None
    file_values = read_toml(path) if path is not None else {}
    return load(ServiceConfig, file_values, args, source=f"config file {path}" if path else "command line")


def config_from_file(path: Path) -> ServiceConfig:
    return load(ServiceConfig, read_toml(path), None, source=f"config file {path}")


def settings_of(config: ServiceConfig) -> dict[str, Any]:
    """Every setting as JSON-able values (published with the telemetry, kept in the recording)."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(config):
        value = getattr(config, f.name)
        if dataclasses.is_dataclass(value):
            out[f.name] = {k: _jsonable(v) for k, v in dataclasses.asdict(value).items()}
        else:
            out[f.name] = _jsonable(value)
    out["preset"] = config.flown_preset  # what flies, when the profile chose it
    return out


def _jsonable(value: Any) -> Any:
    if isinstance(value, tuple):
        return list(value)
    return str(value) if isinstance(value, Path) else value
