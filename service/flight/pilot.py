"""The controller flying the mission: mission time and a vetted state in, MANUAL_CONTROL out. Pure.

The supervisor decides whether to fly; the pilot builds the mission's reference (from where the vehicle is,
when guidance first engages), runs the controller on mission time for the horizontal plane and the depth
hold for heave, turns both into the MANUAL_CONTROL that carries them (feeding the controller what that
message really delivers), and answers with neutral, and an event, when the controller cannot act on the
state or has diverged.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from dataclasses import dataclass

from auv_npc.protocol.command import neutral
from auv_npc.protocol.messages import ManualControl
from auv_npc.service.actions import Emit
from auv_npc.service.control.config import ControllerConfig, Damping, preset
from auv_npc.service.control.controller import Controller
from auv_npc.service.control.output import ControllerDiverged, ControllerInputError, ControlOutput
from auv_npc.service.control.reference import CONTROL_PERIOD_S
from auv_npc.service.estimation.fix_fusion import FixFusionConfig
from auv_npc.service.flight.command_channel import command_channel
from auv_npc.service.flight.depth_hold import DepthHold
from auv_npc.service.flight.fix_intake import FixIntake
from auv_npc.service.flight.intake import ACCEPTED, Intake
from auv_npc.service.mission import DepthSample, MissionItem, MissionReference
from auv_npc.service.mission.catalogue import MissionSpec
from auv_npc.service.mission.navigation import GeoOrigin
from auv_npc.vehicles.profile import VehicleProfile

NEUTRAL_WRENCH = (0.0, 0.0, 0.0)
DIVERGED = "controller_diverged"  # the event's name: the supervisor ends the engagement on it
HOLD_AT_END_S = 10.0  # s the vehicle is held at the last waypoint before the mission counts as flown
DEFAULT_FIXES = FixFusionConfig()  # the USBL the fix fusion assumes unless the settings say otherwise


@dataclass(frozen=True, slots=True)
class Flight:
    """One answer to a state: what is sent, and the controller's output if it ran."""

    wrench: tuple[float, float, float]  # what the vehicle will get (MANUAL_CONTROL's quantisation)
    manual_control: ManualControl
    output: ControlOutput | None  # None: neutral, the controller did not run
    mission_time: float | None
    event: Emit | None = None
    heave: float = 0.0  # N down, the depth hold's command
    depth_ref: float | None = None  # m, where the depth hold aims now
    depth_rate_ref: float = 0.0  # m/s, the depth plan's rate now (0 where it holds a depth)


def controller_config(
    preset_name: str, profile: VehicleProfile, delay: float, period: float = CONTROL_PERIOD_S
) -> ControllerConfig:
    """The preset for this vehicle: the profile's nominal inertia and thrust limits (none for `paper`, the
    paper's law unsaturated), and its damping where the physics model starts learning (the NN presets
    learn from nothing). The one way from a preset's name to a controller's configuration."""
    base = preset(preset_name)
    damping = Damping.from_coefficients(profile.planar_coefficients()) if base.model == "physics" else None
    return base.replace(
        delay=delay,
        ts=period,
        inertia=profile.nominal_inertia,
        saturation=profile.saturation if preset_name != "paper" else None,
        damping=damping,
    )


class Pilot:
    def __init__(
        self,
        config: ControllerConfig,
        mission: MissionSpec,
        profile: VehicleProfile,
        target: int,
        full_scale: tuple[float, float, float] | None = None,
        oracle: Callable[..., tuple[float, float, float]] | None = None,
        fixes: FixFusionConfig | None = DEFAULT_FIXES,
    ) -> None:
        self.config, self.mission, self.profile, self.target = config, mission, profile, target
        self.channel = command_channel(config, profile, target, full_scale)
        # the USBL's raw fixes, where the vehicle has one; None: fly on the autopilot's position
        self.fixes = FixIntake(fixes or FixFusionConfig(), enabled=fixes is not None)
        self._oracle = oracle
        self.depth = self._depth_hold()
        self.reference: MissionReference | None = None
        self.controller: Controller | None = None
        self._origin: GeoOrigin | None = None
        self._items: tuple[MissionItem, ...] = ()
        self._hold_depth: float | None = None  # a mission without depths of its own keeps this one
        if mission.kind == "paper-circle":
            self._build(None)  # a fixed path: ready before there is a vehicle
        elif not mission.needs_origin:
            mission.reference(profile)  # planned once now: an impossible mission stops here, not in flight

    def prepare(self, origin: GeoOrigin | None, items: tuple[MissionItem, ...] = ()) -> None:
        """The vehicle's origin (and mission items): planned once now, so that an impossible mission (a
        speed above the profile's limit, a bad item) is an error before the vehicle is touched."""
        self._origin, self._items = origin, items
        self.mission.reference(self.profile, None, origin, items)

    def replan(self, origin: GeoOrigin | None, items: tuple[MissionItem, ...]) -> None:
        """A new mission of the vehicle's: checked first (ValueError leaves the old one flying), then laid
        out from where the vehicle is at the next engagement, with a fresh controller."""
        self.mission.reference(self.profile, None, origin, items)
        self._origin, self._items = origin, items
        self.reference = self.controller = None

    def _build(self, start: tuple[float, float] | None) -> None:
        self.reference = self.mission.reference(self.profile, start, self._origin, self._items)
        self.controller = self._controller(self.reference)

    def _controller(self, reference: MissionReference) -> Controller:
        return Controller(self.config, reference, oracle=self._oracle, actuator=self.channel.delivered)

    def _depth_hold(self) -> DepthHold:
        return DepthHold(
            self.profile.heave_model(), self.profile.thrusters.z, self.config.delay, self.config.ts
        )

    def off_path(self, flight: Flight) -> float:
        """m from where the mission's reference says the vehicle should be now, as the metrics score it
        (eta_d(t - error_lag), the rejoin left out), to the position the controller acted on; 0 if it did
        not run."""
        if flight.output is None or flight.mission_time is None or self.reference is None:
            return 0.0
        x_ref, y_ref, _ = self.reference.sample(flight.mission_time - self.config.error_lag).eta
        return math.hypot(flight.output.xi[0] - x_ref, flight.output.xi[1] - y_ref)

    def off_depth(self, flight: Flight, depth: float) -> float:
        """m from the depth the plan holds now to `depth`, as the metrics score it (down positive); 0 if the
        depth hold did not run, and while the plan climbs or dives: a vehicle may lag a moving plan by more
        than the track watch allows and still follow it (the Heavy at a 25 % gain, which cannot climb at
        the plan's 0.2 m/s, lags a 10 m climb by up to 1.4 m, as its `pilot_gain` event warns)."""
        if flight.depth_ref is None or abs(flight.depth_rate_ref) > 1e-9:
            return 0.0
        return depth - flight.depth_ref

    def replica(self) -> Pilot:
        """A pilot on the same configuration, vehicle and path, with a controller and depth hold of its own:
        what `service/rehearsal/replica.py` rehearses on. Nothing it does reaches this one."""
        twin = copy.copy(self)
        twin.depth = self._depth_hold()
        twin.fixes = copy.deepcopy(self.fixes)
        if self.reference is not None:
            twin.controller = self._controller(self.reference)
        return twin

    def engage(self, intake: Intake, depth: float) -> None:
        """Guidance engages: the first time, the mission is laid out from the vehicle's position."""
        if self.reference is None:
            self._build((intake.eta[0], intake.eta[1]))
        if self._hold_depth is None:
            self._hold_depth = depth
        self.restart()

    @property
    def prepared_origin(self) -> GeoOrigin | None:
        """The vehicle's origin the mission was planned about (None: none, or not one that needs it)."""
        return self._origin

    @property
    def mission_items(self) -> tuple[MissionItem, ...]:
        """The items downloaded from the vehicle (none for other missions)."""
        return self._items

    @property
    def mission_end(self) -> float | None:
        """Mission time the mission is over at: its end, and a while held there; None for the circle."""
        if self.reference is None or self.mission.kind == "paper-circle":
            return None
        return self.reference.end_time + HOLD_AT_END_S

    def reset(self) -> None:
        """Forget everything (the controller diverged)."""
        if self.controller is not None:
            self.controller.reset()
        self.depth.reset()

    def restart(self) -> None:
        """Fly on from the next state, keeping what the controller has learnt of the vehicle."""
        if self.controller is not None:
            self.controller.restart()
        self.depth.restart()

    def after_send(self) -> Emit | None:
        """The controller's learning on the interval just closed, and the fixes that came: after the command
        is out, off its path."""
        self.fixes.fuse()
        if self.controller is None:
            return None
        try:
            self.controller.learn()
        except ControllerDiverged as exc:
            self.reset()
            return Emit("error", DIVERGED, f"{exc} (learning); re-initialising")
        return None

    def idle(self, intake: Intake, mission_time: float | None) -> Flight:
        """A state not flown: the fix fusion follows it all the same (no gap on the next engagement)."""
        if intake.verdict in ACCEPTED and all(math.isfinite(v) for v in (*intake.eta, *intake.nu)):
            self.fixes.pose(intake.t, intake.eta, intake.nu)
            self.fixes.fuse()
        return self.neutral(mission_time)

    def neutral(self, mission_time: float | None = None, event: Emit | None = None) -> Flight:
        return Flight(NEUTRAL_WRENCH, neutral(self.target), None, mission_time, event)

    def depth_at(self, t: float) -> DepthSample:
        assert self.reference is not None
        if self.mission.kind == "paper-circle" and self._hold_depth is not None:
            return DepthSample(self._hold_depth, 0.0, 0.0)  # the planar circle keeps the depth it began at
        return self.reference.depth(t)

    def fly(
        self, mission_time: float, intake: Intake, depth: float, heave_rate: float, age: float = 0.0
    ) -> Flight:
        assert self.controller is not None, "engage() first"
        try:
            eta = self.fixes.pose(intake.t, intake.eta, intake.nu)
            out = self.controller.command(mission_time, eta, intake.nu, age)
            now, ahead = self.depth_at(mission_time), self.depth_at(mission_time + self.config.delay)
            heave = self.depth.command(mission_time, depth, heave_rate, now, ahead)
        except ControllerInputError as exc:
            return self.neutral(mission_time, Emit("warn", "state_refused", str(exc), intake.t))
        except ControllerDiverged as exc:
            self.reset()
            message = f"{exc}; sending neutral and re-initialising"
            return self.neutral(mission_time, Emit("error", DIVERGED, message, intake.t))
        mc = self.channel.encode(out.wrench, heave)
        return Flight(out.wrench, mc, out, mission_time, None, heave, now.z, now.z_dot)
