"""The service's decisions, pure: typed events and an injected clock in, the actions to take out.

It alone holds the phase (`phases.Phase`, moved only along `phases.TRANSITIONS`), the vehicle's armed state
and mode as its HEARTBEAT says, the mission clock and every timer; the loop around it only does I/O.
`now` is the service's monotonic clock in seconds; vehicle times come with the states.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from auv_npc.protocol.ids import MAV_SEVERITY_ERROR, MAV_SEVERITY_INFO, MODE_MANUAL, mode_name
from auv_npc.protocol.vehicle_commands import result_name
from auv_npc.service.actions import (
    Action,
    Finish,
    SendStatustext,
    emit,
)
from auv_npc.service.supervisor.consent import Consent
from auv_npc.service.supervisor.flight_rules import FlightRules
from auv_npc.service.supervisor.neutral_schedule import NeutralSchedule
from auv_npc.service.supervisor.peers import PeerWatch
from auv_npc.service.supervisor.phases import EXIT_ABORTED, EXIT_OK, FLYING, RUNNING, TRANSITIONS, Phase
from auv_npc.service.supervisor.preflight import Preflight
from auv_npc.service.supervisor.preflight_checks import Expectations
from auv_npc.service.supervisor.rate import RateMonitor
from auv_npc.service.supervisor.response_check import ResponseCheck
from auv_npc.service.supervisor.startup import RETRY_S, Startup, StartupStep
from auv_npc.service.supervisor.timers import Timers
from auv_npc.service.supervisor.track_watch import OffTrack, TrackWatch


@dataclass(frozen=True)
class SupervisorConfig:
    sysid: int
    arm: bool
    control_period: float
    stale_timeout: float
    heartbeat_timeout: float
    duration: float | None
    flight_modes: frozenset[int] = frozenset({MODE_MANUAL})
    resume: bool = True  # after a takeover: go on with the mission clock (False: restart it at 0)
    fetch_mission: bool = False  # the origin (and maybe the mission) must come from the vehicle first
    engage_on_arm: bool = False  # start by itself (CI, the SITL) instead of on the operator's command
    preflight: Expectations = field(default_factory=Expectations)  # by the profile and settings
    max_tilt: float = math.radians(30.0)  # rad of roll or pitch flying: beyond it the run ends


class Supervisor(FlightRules, Consent, Timers):
    """The phase machine; its rules by topic in flight_rules.py, consent.py and timers.py."""

    def __init__(self, config: SupervisorConfig, now: float, response: ResponseCheck | None = None) -> None:
        self.cfg = config
        self.started = now
        self.response = response
        self.peers = PeerWatch(now)
        self.divergences: list[float | None] = []  # vehicle times the controller diverged at
        self.mismatch: str | None = None  # the vehicle is not the profile's: why
        self.tilted_states = 0  # flown states in a row beyond --max-tilt-deg
        self.track = TrackWatch()  # the vehicle off its path (track_watch.py)
        self.off_track: OffTrack | None = None  # when and how it was last found off its path or depth plan
        self._blocked: tuple[str, tuple[int, int]] | None = None  # the other controller last said
        self.input_hold = False  # ArduSub said the pilot's input hold is set (consent.py)
        self._next_waiting = 0.0
        self.phase = Phase.WAIT_VEHICLE
        self.armed = False
        self.mode: int | None = None
        self.heartbeat_at: float | None = None  # when the vehicle's last HEARTBEAT came
        self.left_because: str | None = None  # why guidance last ended (released or disengaged)
        self.exit_code: int | None = None
        self.stop_reason: str | None = None
        self.we_armed = False
        self.mission_end: float | None = None  # mission time the mission is over at (None: open-ended)
        self._mode_reported: int | None = None
        self.flying_when_stopped = False
        self.engagements = 0
        self.rate = RateMonitor(config.control_period)
        self.startup = Startup(config.sysid, config.arm, config.heartbeat_timeout, now, config.fetch_mission)
        self._next_heartbeat = self._next_timesync = now
        self._next_streams = 0.0
        self.neutrals = NeutralSchedule(config.control_period)
        self._last_state_wall: float | None = None
        self._elapsed = 0.0  # vehicle time since the first state
        self._last_state_t: float | None = None
        self._mission_start: float | None = None  # the vehicle-time odometer (_elapsed) at mission time 0
        self._mission_t: float | None = None
        self.flight_time: float | None = None  # mission time of the state last answered with FLY
        self.mission_start_vehicle_time: float | None = None  # the vehicle's clock at mission time 0
        self.preflight = Preflight(config.preflight)

    # ---- phases --------------------------------------------------------------------------------------------
    def _go(self, event: str, now: float) -> list[Action]:
        """Take the transition `event` from the current phase, with what entering the new phase entails."""
        to = next((dst for src, ev, dst, _ in TRANSITIONS if ev == event and src in (self.phase, None)), None)
        if to is None or self.phase is Phase.DONE:
            raise RuntimeError(f"supervisor: no transition {event!r} from {self.phase.value}")
        self.phase = to
        if to is Phase.STANDBY and event in ("sysid_ok", "armed", "mission_ready"):
            self._last_state_wall, self._next_streams = None, now + RETRY_S
            period = self.cfg.control_period
            return [
                *self._stream_requests(),
                emit("info", "streams_requested", f"state streams every {period:g} s"),
                *self._waiting(now, auto_start=True),
            ]
        return []

    def _finish(
        self,
        event: str,
        now: float,
        code: int,
        reason: str,
        name: str,
        t: float | None = None,
        told: str | None = None,
    ) -> list[Action]:
        """The run's end, every way it comes: an event, the ground station told (`told`, or the reason), and
        the exit code."""
        self.flying_when_stopped = self.phase in FLYING or self.neutrals.burst_left > 0
        self._go(event, now)
        off = self.off_track
        if code == EXIT_OK and (self.divergences or self.mismatch or off is not None):
            code = EXIT_ABORTED  # the exit code tells a run that diverged or went off its path
            if self.divergences:
                reason += f" (the controller diverged {len(self.divergences)} time(s))"
            if off is not None:
                reason += f" (off its {off.what} at vehicle time {off.t:.1f} s)"
        self.exit_code, self.stop_reason = code, reason
        complete = name == "mission_complete" and not code
        text = told or ("mission complete" if complete else f"stopped: {reason}")
        said = SendStatustext(MAV_SEVERITY_ERROR if code else MAV_SEVERITY_INFO, text)
        return [emit("error" if code else "info", name, reason, t), said, Finish(code, reason)]

    def _startup(self, step: StartupStep, now: float) -> list[Action]:
        out = list(step.actions)
        if step.event is None:
            return out
        if step.exit_code:
            named = ("sysid_mismatch", "no_vehicle", "mission_failed")
            name = step.event if step.event in named else "startup_failed"
            return out + self._finish(step.event, now, step.exit_code, step.message, name)
        if step.event in ("sysid_ok_arm", "mission_ready_arm"):
            self.we_armed = not self.armed  # disarm at the end only a vehicle we armed
        return out + self._go(step.event, now)

    def on_mission(self, now: float, problem: str | None) -> list[Action]:
        """The mission was fetched and planned (problem None), or could not be."""
        if self.phase is not Phase.MISSION:
            return []
        return self._startup(self.startup.mission_ready(now, problem), now)

    @property
    def disarm_due(self) -> bool:
        """At the stop: a vehicle this service armed and that is still armed, as its HEARTBEAT says, or whose
        arming was given up on before a HEARTBEAT showed it (a disarm then costs nothing; an armed vehicle
        left behind could)."""
        return self.we_armed and (self.armed or not self.startup.arming_confirmed)

    @property
    def flyable(self) -> bool:
        return self.armed and self.mode in self.cfg.flight_modes

    @property
    def state_at(self) -> float | None:
        """When the last state came (the service's clock), None before the first."""
        return self._last_state_wall

    @property
    def mission_time(self) -> float | None:
        return self._mission_t if self.phase in FLYING else None

    # ---- events --------------------------------------------------------------------------------------------
    def on_heartbeat(self, now: float, armed: bool, mode: int, vehicle_type: int) -> list[Action]:
        changed = (armed, mode) != (self.armed, self.mode)
        self.armed, self.mode, self.heartbeat_at = armed, mode, now
        self.preflight.heartbeat(vehicle_type)
        out: list[Action] = []
        name = mode_name(mode)
        if self.phase is Phase.WAIT_VEHICLE:
            found = f"autopilot type {vehicle_type}, {'armed' if armed else 'disarmed'} in {name}"
            out.append(emit("info", "vehicle_found", found, armed=armed, mode=mode, mode_name=name))
            out += self._startup(self.startup.vehicle_found(now), now)
        elif changed:
            said = f"{'armed' if armed else 'disarmed'} in {name}"
            out.append(emit("info", "vehicle_mode", said, armed=armed, mode=mode, mode_name=name))
        if not armed:
            out += self.on_input_hold(now, False, "the vehicle disarmed")  # ArduSub's disarm clears it
        if self.phase is Phase.ARMING:
            out += self._startup(self.startup.armed(self.flyable), now)
        if self.phase in FLYING and not self.flyable:
            reason = "vehicle no longer armed in a flight mode"
            out += self._disengage(now, reason) if self.cfg.engage_on_arm else self._release(now, reason)
        elif self.phase is Phase.READY and not self.flyable and not self.cfg.engage_on_arm:
            out += self._release(now, "the start lapsed: the vehicle is no longer armed in a flight mode")
        if (
            armed
            and mode not in self.cfg.flight_modes
            and mode != self._mode_reported
            and self.phase in RUNNING
        ):
            self._mode_reported = mode  # said once per mode entered
            out.append(
                emit(
                    "info",
                    "mode_not_flown",
                    f"{name}: this service flies in MANUAL only (ALT_HOLD "
                    "would read its yaw torque as a yaw rate); the pilot has the vehicle",
                    mode=mode,
                    mode_name=name,
                )
            )
        elif mode in self.cfg.flight_modes:
            self._mode_reported = None
        return out

    def on_param(self, now: float, name: str, value: float) -> list[Action]:
        self.preflight.param(name, value)
        if self.phase is not Phase.CHECK_SYSID:
            return []
        return self._startup(self.startup.gcs_id(now, name, value), now)

    def on_command_result(self, now: float, name: str, result: int | None) -> list[Action]:
        if self.phase is Phase.ARMING and name in ("arm", "mode"):
            if name == "arm" and result not in (0, None):
                self.we_armed = False  # refused: the vehicle did not arm. A refused mode leaves it armed
            return self._startup(self.startup.arm_result(name, result, self.flyable), now)
        if result != 0:
            text = result_name(result)
            return [
                emit(
                    "warn",
                    "command_refused",
                    f"vehicle answered {name} with {text}",
                    command=name,
                    result=text,
                )
            ]
        return []

    def on_stop(self, now: float, reason: str) -> list[Action]:
        if self.phase is Phase.DONE:
            return []
        return self._finish("stop", now, EXIT_OK, reason, "stop_requested")
