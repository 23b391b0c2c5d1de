"""Vehicle profiles: what the vehicle (or the SITL playing it) and the guidance service must agree on.

One TOML file per vehicle (`vehicles/profiles/<name>.toml`), selected by name or by a path. It lives in
protocol/ because both sides read it: the SITL builds its plant from it, the service its nominal model,
saturation, MANUAL_CONTROL scaling and path-planning limits. Pure: reading the one file is the only I/O.

Sign conventions are Fossen's (and the paper's): hydrodynamic derivatives such as X_udot, X_u, X_u|u| are
negative for a body that resists motion, so added mass is `-X_udot` and damping force is `-X_u u`. The sway
and yaw linear terms are taken at a reference surge speed U (eq. (43) of Zhao 2018: `-Y_v U v - Y_r U r`);
surge and heave linear terms are not scaled by U (as in `sitl/dynamics.py`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from auv_npc.vehicles.ardusub_mixer import FRAMES
from auv_npc.vehicles.profile_file import FRAME_CONFIGS, parse_profile_file, read_profile_text
from auv_npc.vehicles.thrust_chain import ThrustChain
from auv_npc.vehicles.thrust_curve import ThrustCurve

PROFILE_PACKAGE_DIR = "profiles"


def _f(rule: str, unit: str) -> dataclasses.Field:  # type: ignore[type-arg]
    # The rule and unit ride on the field so the file reader validates every key from one table.
    return dataclasses.field(metadata={"rule": rule, "unit": unit})


@dataclass(frozen=True)
class RigidBody:
    mass: float = _f("positive", "kg")  # m
    yaw_inertia: float = _f("positive", "kg m^2")  # I_z about the centre of gravity


@dataclass(frozen=True)
class AddedMass:
    x_udot: float = _f("nonpositive", "kg")
    y_vdot: float = _f("nonpositive", "kg")
    z_wdot: float = _f("nonpositive", "kg")
    n_rdot: float = _f("nonpositive", "kg m^2")


@dataclass(frozen=True)
class Damping:
    u_ref: float = _f("positive", "m/s")  # U of eq. (43): sway/yaw linear terms are taken at this surge speed
    x_u: float = _f("nonpositive", "kg/s")
    y_v: float = _f("nonpositive", "kg/m")  # times U gives kg/s
    z_w: float = _f("nonpositive", "kg/s")
    n_r: float = _f("nonpositive", "kg m")  # times U gives kg m^2/s
    y_r: float = _f("any", "kg")  # sway-yaw cross terms (INFANTE); any sign
    n_v: float = _f("any", "kg")
    x_uu: float = _f("nonpositive", "kg/m")
    y_vv: float = _f("nonpositive", "kg/m")
    z_ww: float = _f("nonpositive", "kg/m")
    n_rr: float = _f("nonpositive", "kg m^2")
    n_vv: float = _f("any", "kg")


@dataclass(frozen=True)
class Heave:
    # Net weight minus buoyancy, positive down (NED): a vehicle with 1 N > 0 sinks when it does nothing.
    buoyancy_offset: float = _f("any", "N")


@dataclass(frozen=True)
class Thrusters:
    x: float = _f("positive", "N")  # the largest |force| or |torque| per axis the thrusters give
    y: float = _f("positive", "N")
    z: float = _f("positive", "N")
    n: float = _f("positive", "N m")
    time_constant: float = _f("nonnegative", "s")  # first-order lag; 0 = instant


@dataclass(frozen=True)
class Actuators:
    """ArduSub's MANUAL chain to T200 thrusters (vehicles/thrust_chain.py); the frame is the profile's."""

    forward_max: float = _f("positive", "N")  # one thruster, full output in its strong direction
    reverse_max: float = _f("positive", "N")
    deadband_us: float = _f("deadband_us", "us")  # the ESC's: no thrust within 1500 +- this
    pilot_gain: float = _f("pilot_gain", "")  # JS_GAIN_DEFAULT the vehicle runs with


@dataclass(frozen=True)
class RollPitch:
    """What roll and pitch add to the planar and heave models (sitl/rigid_body.py), body axes at the centre
    of gravity; the centre of buoyancy above it gives the righting moment."""

    roll_inertia: float = _f("positive", "kg m^2")  # I_x
    pitch_inertia: float = _f("positive", "kg m^2")  # I_y
    k_pdot: float = _f("nonpositive", "kg m^2")
    m_qdot: float = _f("nonpositive", "kg m^2")
    k_p: float = _f("nonpositive", "N m s/rad")
    m_q: float = _f("nonpositive", "N m s/rad")
    k_pp: float = _f("nonpositive", "N m s^2/rad^2")
    m_qq: float = _f("nonpositive", "N m s^2/rad^2")
    righting_moment: float = _f("nonnegative", "N m")  # B * BG: restoring moment per sine of roll or pitch


@dataclass(frozen=True)
class ManualControlScale:
    # Force or torque at full deflection: x, y, r at +-1000, z at 0 or 1000 (500 is neutral).
    x: float = _f("positive", "N")
    y: float = _f("positive", "N")
    z: float = _f("positive", "N")
    r: float = _f("positive", "N m")


@dataclass(frozen=True)
class PlanningLimits:
    """What the mission planner may ask of the vehicle (choices for tracking, not the vehicle's maxima)."""

    max_speed: float = _f("positive", "m/s")
    max_yaw_rate: float = _f("positive", "rad/s")
    max_accel: float = _f("positive", "m/s^2")  # tangential, lateral and vertical alike
    max_yaw_accel: float = _f("positive", "rad/s^2")
    max_jerk: float = _f("positive", "m/s^3")
    max_depth_rate: float = _f("positive", "m/s")


@dataclass(frozen=True)
class HeaveModel:
    """Heave, body z down: `inertia * w_dot = Z + buoyancy_offset + z_w w + z_ww |w| w`."""

    inertia: float  # m - Z_wdot, kg
    z_w: float
    z_ww: float
    buoyancy_offset: float

    def steady_force(self, w: float) -> float:
        """The thrust (N down) that holds the heave rate `w` (m/s down) against damping and net weight."""
        return -(self.buoyancy_offset + self.z_w * w + self.z_ww * abs(w) * w)


SECTIONS: dict[str, type] = {
    "rigid_body": RigidBody,
    "added_mass": AddedMass,
    "damping": Damping,
    "heave": Heave,
    "thrusters": Thrusters,
    "manual_control": ManualControlScale,
    "planning": PlanningLimits,
    "actuators": Actuators,
    "roll_pitch": RollPitch,
}
# without [actuators] MANUAL_CONTROL is taken as linear; without [roll_pitch] the hull stays level
OPTIONAL_SECTIONS = frozenset({"actuators", "roll_pitch"})


@dataclass(frozen=True)
class VehicleProfile:
    name: str
    source: str  # where the numbers come from (citation, table, units)
    rigid_body: RigidBody
    added_mass: AddedMass
    damping: Damping
    heave: Heave
    thrusters: Thrusters
    manual_control: ManualControlScale
    planning: PlanningLimits
    description: str = ""
    frame: str = ""  # ArduSub's frame (a FRAME_CONFIGS name), "" if the profile names none
    controller: str = ""  # the preset that flies it unless told (service/settings.py); "": `default`
    actuators: Actuators | None = None
    roll_pitch: RollPitch | None = None

    def thrust_chain(self) -> ThrustChain | None:
        """MANUAL_CONTROL -> thrust as ArduSub and the T200s make it; None: the profile describes none."""
        a = self.actuators
        if a is None:
            return None
        return ThrustChain(self.frame, ThrustCurve(a.forward_max, a.reverse_max, a.deadband_us), a.pilot_gain)

    @property
    def frame_config(self) -> int | None:
        """The FRAME_CONFIG value the vehicle should report, None if the profile names no frame."""
        return FRAME_CONFIGS[self.frame] if self.frame else None

    @property
    def nominal_inertia(self) -> tuple[float, float, float]:
        """The controller's M = diag(m - X_udot, m - Y_vdot, Iz - N_rdot), centre of gravity at the origin."""
        m, a = self.rigid_body.mass, self.added_mass
        return (m - a.x_udot, m - a.y_vdot, self.rigid_body.yaw_inertia - a.n_rdot)

    @property
    def saturation(self) -> tuple[float, float, float]:
        """|X|, |Y|, |N| the controller may ask for (ControllerConfig.saturation)."""
        return (self.thrusters.x, self.thrusters.y, self.thrusters.n)

    @property
    def full_scale(self) -> tuple[float, float, float]:
        """(x, y, r) full scale in the order protocol/command.py takes it."""
        return (self.manual_control.x, self.manual_control.y, self.manual_control.r)

    def planar_coefficients(self) -> dict[str, float]:
        """The horizontal-plane plant in `sitl.dynamics.InfanteParams` field names: `InfanteParams(**c)`.

        `n_rr` (N_r|r|, yaw quadratic damping) is 0 for INFANTE, so its plant is today's exactly.
        """
        d, a = self.damping, self.added_mass
        return {
            "m": self.rigid_body.mass,
            "iz": self.rigid_body.yaw_inertia,
            "x_udot": a.x_udot,
            "y_vdot": a.y_vdot,
            "n_rdot": a.n_rdot,
            "x_u": d.x_u,
            "x_uu": d.x_uu,
            "y_v": d.y_v,
            "y_r": d.y_r,
            "n_v": d.n_v,
            "n_r": d.n_r,
            "y_vv": d.y_vv,
            "n_vv": d.n_vv,
            "u_ref": d.u_ref,
            "n_rr": d.n_rr,
        }

    def heave_model(self) -> HeaveModel:
        return HeaveModel(
            inertia=self.rigid_body.mass - self.added_mass.z_wdot,
            z_w=self.damping.z_w,
            z_ww=self.damping.z_ww,
            buoyancy_offset=self.heave.buoyancy_offset,
        )

    def scaled(self, factor: float) -> VehicleProfile:
        """Every mass and damping coefficient times `factor` (not U): a mis-specified plant, for mismatch."""
        if isinstance(factor, bool) or not (factor > 0 and math.isfinite(factor)):
            raise ValueError(f"profile scale must be a positive finite number, got {factor!r}")

        def times(record: object, skip: tuple[str, ...] = ()) -> object:
            names = [f.name for f in dataclasses.fields(record) if f.name not in skip]  # type: ignore[arg-type]
            return dataclasses.replace(record, **{n: getattr(record, n) * factor for n in names})  # type: ignore[type-var]

        return dataclasses.replace(
            self,
            name=f"{self.name}*{factor:g}",
            rigid_body=times(self.rigid_body),
            added_mass=times(self.added_mass),
            damping=times(self.damping, skip=("u_ref",)),
            roll_pitch=None if self.roll_pitch is None else times(self.roll_pitch, skip=("righting_moment",)),
        )


def known_profiles() -> tuple[str, ...]:
    folder = resources.files(__package__).joinpath(PROFILE_PACKAGE_DIR)
    return tuple(sorted(p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")))


def load_profile(name_or_path: str | Path) -> VehicleProfile:
    """A shipped profile by name (`infante`, `bluerov2-heavy`) or any profile file by path."""
    text, where = _profile_source(name_or_path)
    fields = parse_profile_file(text, where, SECTIONS, OPTIONAL_SECTIONS)
    sections = {
        name: cls(**fields.sections[name]) for name, cls in SECTIONS.items() if name in fields.sections
    }
    if "actuators" in sections and fields.frame not in FRAMES:
        raise ValueError(
            f"{where}: frame {fields.frame or '(none)'!r} has no mixer for [actuators]; "
            f"known: {', '.join(FRAMES)}"
        )
    return VehicleProfile(
        name=fields.name,
        source=fields.source,
        description=fields.description,
        frame=fields.frame,
        controller=fields.controller,
        **sections,
    )


def _profile_source(name_or_path: str | Path) -> tuple[str, str]:
    if isinstance(name_or_path, str) and name_or_path in known_profiles():
        resource = resources.files(__package__).joinpath(PROFILE_PACKAGE_DIR, f"{name_or_path}.toml")
        return resource.read_text(encoding="utf-8"), f"profile {name_or_path!r}"
    path = Path(name_or_path)
    if isinstance(name_or_path, Path) or path.suffix == ".toml" or "/" in str(name_or_path):
        return read_profile_text(path), str(path)
    raise ValueError(
        f"unknown vehicle profile {str(name_or_path)!r}; known: {', '.join(known_profiles())}"
        " (or give a path to a .toml file)"
    )


def profile_problem(name_or_path: str) -> str | None:
    """What is wrong with a profile setting (for settings checks), None if it loads."""
    try:
        load_profile(name_or_path)
    except ValueError as exc:
        return str(exc)
    return None
