"""The simulated vehicle's settings, each declared once (option, default, help, check): `auv-npc sitl`."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from auv_npc.protocol.connection import connection_problem
from auv_npc.settings.fields import finite, in_range, non_negative, positive, setting, validate
from auv_npc.sitl.link import LinkConfig
from auv_npc.sitl.navigation import NavigationSensors
from auv_npc.sitl.plant import SitlPlant, plant_from_profile
from auv_npc.sitl.tether import tether_from
from auv_npc.sitl.water import Water
from auv_npc.vehicles.profile import VehicleProfile, load_profile, profile_problem


def _name_values(items: tuple[str, ...]) -> str | None:
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            return f"{item!r} is not NAME=VALUE"
        try:
            float(value)
        except ValueError:
            return f"{name}: {value!r} is not a number"
    return None


def _noise_problem(values: tuple[float, ...]) -> str | None:
    if len(values) not in (0, 2, 4):
        return "takes 2 (position m, heading deg) or 4 (and velocity m/s, yaw rate deg/s) values"
    return None if all(v >= 0 and math.isfinite(v) for v in values) else "standard deviations must be >= 0"


def _refused_by(parse: Callable[[tuple[float, ...]], object]) -> Callable[[tuple[float, ...]], str | None]:
    """A setting's check from the parser that builds its value: what the parser refuses, in its words."""

    def problem(values: tuple[float, ...]) -> str | None:
        try:
            parse(values)
        except ValueError as exc:
            return str(exc)
        return None

    return problem


def water(values: tuple[float, ...] | list[float] | None, seed: int) -> Water:
    """SPEED TOWARDS [TURN [GUST [GUST_TIME]]] as a Water (none: still water); ValueError when bad."""
    if not values:
        return Water()
    if not 2 <= len(values) <= 5:
        raise ValueError(
            f"--water takes 2 to 5 numbers (speed, towards, turn, gust, gust time), got {len(values)}"
        )
    names = ("speed", "towards", "turn_rate", "gust", "gust_time")
    return Water(**dict(zip(names, values, strict=False)), seed=seed)


def _injection_problem(value: object) -> str | None:
    from auv_npc.sitl.faults import injection_problem  # the message types: not for --help's sake

    return injection_problem(value)


@dataclass(frozen=True)
class PlantSettings:
    """The simulated plant: a vehicle profile, and what the world or a mis-specification adds to it."""

    profile: str = setting(
        "infante",
        "vehicle profile the plant is built from: infante, bluerov2-heavy or a TOML file",
        check=profile_problem,
        metavar="NAME|FILE",
    )
    current: tuple[float, float] = setting(
        (0.0, 0.0), "constant water current, north and east, m/s", check=finite, metavar=("NORTH", "EAST")
    )
    thruster_lag: float | None = setting(
        None,
        "first-order thruster time constant, s (default: the profile's)",
        check=non_negative,
        metavar="S",
    )
    thruster_limit: tuple[float, float, float] | None = setting(
        None,
        "thruster saturation of the plant: X N, Y N, N N m (default: the profile's)",
        check=positive,
        metavar=("X", "Y", "N"),
    )
    actuators: str = setting(
        "profile",
        "between MANUAL_CONTROL and the hull: ardusub (ArduSub's frame mixing, PWM and the T200 curve of the "
        "profile's [actuators]), ideal (force linear in the sticks, the profile's full scale), profile "
        "(ardusub where the profile has [actuators], else ideal)",
        choices=("profile", "ardusub", "ideal"),
    )
    body: str = setting(
        "planar",
        "the hull: planar (level: the horizontal plane and heave apart) or 6dof (rolls and pitches by the "
        "profile's [roll_pitch], Fossen's 6-DOF form; on the Heavy's published coefficients it pitches over "
        "above about 0.5 m/s through the water: docs/controller.md)",
        choices=("planar", "6dof"),
    )
    water: tuple[float, ...] = setting(
        (),
        "a current that changes, added to --current: SPEED_MPS TOWARDS_DEG [TURN_DEG_PER_S [GUST_MPS "
        "[GUST_TIME_S]]], seeded by --seed (e.g. 0.15 0 0.225 0.05 10: turns 90 deg in 400 s)",
        check=_refused_by(lambda values: water(values, 0)),
        metavar="X",
        together=True,
    )
    tether: tuple[float, ...] = setting(
        (),
        "a tether from a fixed surface point: LENGTH_M [ANCHOR_NORTH_M ANCHOR_EAST_M] (default anchor: the "
        "origin); the water drags on it and it pulls once taut (sitl/tether.py)",
        check=_refused_by(tether_from),
        metavar="X",
        together=True,
    )
    navigation: str = setting(
        "ideal",
        "what the autopilot's estimator reports: the truth, dead reckoning on a DVL and a biased compass "
        "(dvl), or that corrected by late, noisy USBL fixes with outliers (dvl-usbl); sitl/navigation.py",
        choices=("ideal", "dvl", "dvl-usbl"),
    )
    thrust_scale: float = setting(
        1.0,
        "with the ardusub actuators: the thrusters give K times the profile's thrust (a sagging battery, "
        "worn propellers; the service keeps the profile's)",
        check=positive,
        metavar="K",
    )
    noise: tuple[float, ...] = setting(
        (),
        "white measurement noise on what the vehicle reports (never on the truth), standard deviations: "
        "POS_M HEADING_DEG [VEL_MPS YAWRATE_DEGPS]",
        check=_noise_problem,
        metavar="SIGMA",
        together=True,
    )
    param_scale: float = setting(
        1.0,
        "every mass and damping coefficient of the plant times K (the controller keeps its model)",
        check=positive,
        metavar="K",
    )

    def __post_init__(self) -> None:
        validate(self)

    def vehicle(self) -> VehicleProfile:
        return load_profile(self.profile)

    def water_model(self, seed: int) -> Water:
        return water(self.water, seed)

    def navigation_model(self, seed: int) -> NavigationSensors:
        return NavigationSensors(kind=self.navigation, seed=seed)

    def plant(self) -> SitlPlant:
        vehicle = self.vehicle()
        actuators = self.actuators
        if actuators == "profile":
            actuators = "ardusub" if vehicle.actuators is not None else "ideal"
        plant = plant_from_profile(
            vehicle,
            self.current,
            self.param_scale,
            actuators=actuators,
            thrust_scale=self.thrust_scale,
            body=self.body,
        )
        env = plant.env
        if self.thruster_limit is not None:
            env = dataclasses.replace(env, saturation=self.thruster_limit)
        if self.thruster_lag is not None:
            env = dataclasses.replace(env, thruster_lag=self.thruster_lag)
            plant = dataclasses.replace(
                plant, heave=dataclasses.replace(plant.heave, thruster_lag=self.thruster_lag)
            )
        return dataclasses.replace(plant, env=env, tether=tether_from(self.tether))


@dataclass(frozen=True)
class SitlConfig:
    mavlink: str = setting(
        "udpout:127.0.0.1:14550",
        "pymavlink connection string (towards a service on udpin:)",
        check=connection_problem,
        metavar="CONNECTION",
    )
    clock: str = setting(
        "realtime",
        "realtime: wall clock x speedup; lockstep: each state waits for its command (and says every 5 s "
        "what it waits for when nothing answers)",
        choices=("realtime", "lockstep"),
    )
    speedup: float = setting(
        1.0,
        "realtime speed factor (--clock realtime only: lockstep is as fast as the service answers)",
        check=positive,
        metavar="K",
    )
    seed: int = setting(0, "link model seed (same seed, same run)")
    start: tuple[float, float, float] = setting(
        (0.0, 20.0, 0.0),
        "start pose at rest: north m, east m, psi rad (Example 5's)",
        check=finite,
        metavar=("NORTH", "EAST", "PSI"),
    )
    duration: float | None = setting(
        None,
        "stop after this much simulated time, s (default: when stopped)",
        check=positive,
        metavar="S",
    )
    out: Path | None = setting(None, "write sitl.json here on exit", metavar="DIR")
    lockstep_deadline: float = setting(
        1.0,
        "wall time a lockstep step waits for its command before counting a miss, s",
        check=positive,
        metavar="S",
    )
    param: tuple[str, ...] = setting(
        (),
        "a vehicle parameter at boot, e.g. SYSID_MYGCS=254 or FS_PILOT_INPUT=2 (repeatable)",
        check=_name_values,
        metavar="NAME=VALUE",
    )
    home: tuple[float, float] = setting(
        (38.7369, -9.1427),
        "latitude and longitude of the local origin, deg (Lisbon, INFANTE's waters)",
        check=lambda v: None if abs(v[0]) <= 90 and abs(v[1]) <= 180 else "must be a latitude and longitude",
        metavar=("LAT", "LON"),
    )
    depth: float = setting(5.0, "depth at the start, m", check=non_negative, metavar="M")
    signing_key_file: Path | None = setting(
        None,
        "MAVLink 2 signing from boot: a file with the key (64 hex digits) or MAVProxy passphrase",
        metavar="FILE",
    )
    inject: tuple[str, ...] = setting(
        (),
        "commit a fault at a simulated time: KIND@T, KIND one of spike, jump, speed, future, reboot "
        "(repeatable; see sitl/faults.py)",
        check=_injection_problem,
        metavar="KIND@T",
    )
    takeover: tuple[float, float] | None = setting(
        None,
        "the pilot takes over: STABILIZE at simulated time START for DURATION s, then MANUAL again",
        check=non_negative,
        metavar=("START", "DURATION"),
    )
    takeover_gain: int = setting(
        0,
        "during the takeover the pilot presses the joystick's gain buttons this many times (negative: "
        "gain_dec), and the gain stays so after the hand-back, as ArduSub's does",
        check=in_range(-10, 10),
        metavar="PRESSES",
    )
    has_position: bool = setting(
        True,
        "play a vehicle without a position estimate (no DVL or USBL): no LOCAL_POSITION_NED, and EKF flags "
        "without a horizontal position",
        option="--no-position",
    )
    link: LinkConfig = setting(LinkConfig(), "the emulated link")
    plant: PlantSettings = setting(PlantSettings(), "the simulated plant")

    def __post_init__(self) -> None:
        validate(self)
        if self.takeover_gain and self.takeover is None:
            raise ValueError(f"--takeover-gain {self.takeover_gain} needs --takeover, when the pilot presses")
        if self.clock == "lockstep" and self.speedup != 1.0:
            raise ValueError(
                f"--clock lockstep and --speedup {self.speedup:g} do not go together: lockstep runs as fast "
                "as the service answers, --speedup is for --clock realtime"
            )

    @property
    def params(self) -> dict[str, float]:
        return {n.strip().upper(): float(v) for n, _, v in (p.partition("=") for p in self.param)}
