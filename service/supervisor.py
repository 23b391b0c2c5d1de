"""The service's decisions, pure: typed events and an injected clock in, the actions to take out.

It alone holds the phase (`phases.Phase`, moved only along `phases.TRANSITIONS`), the vehicle's armed state
and mode as its HEARTBEAT says, the mission clock and every timer; the loop around it only does I/O.
`now` is the service's monotonic clock in seconds; vehicle times come with the states.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.ids import MODE_MANUAL, MSG_ID_ATTITUDE, MSG_ID_LOCAL_POSITION_NED
from auv_npc.protocol.vehicle_commands import message_interval, result_name
from auv_npc.service.intake import RESTARTS, Intake, Verdict
from auv_npc.service.neutral_schedule import NeutralSchedule
from auv_npc.service.phases import (
    FLYING,
    RUNNING,
    TRANSITIONS,
    Action,
    Answer,
    Emit,
    Engage,
    Finish,
    Phase,
    RestartController,
    SendCommand,
    SendHeartbeat,
    SendNeutral,
    SendTimesync,
)
from auv_npc.service.rate import RateMonitor
from auv_npc.service.signing_watch import NOTHING_REFUSED, Refused
from auv_npc.service.startup import RETRY_S, Startup, StartupStep

EXIT_OK = 0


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


def _ev(level: str, name: str, message: str, t: float | None = None, **fields: object) -> Emit:
    return Emit(level, name, message, t, fields)


class Supervisor:
    def __init__(self, config: SupervisorConfig, now: float) -> None:
        self.cfg = config
        self.phase = Phase.WAIT_VEHICLE
        self.armed = False
        self.mode: int | None = None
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
                _ev("info", "streams_requested", f"state streams every {period:g} s"),
            ]
        return []

    def _finish(self, event: str, now: float, code: int, reason: str, name: str) -> list[Action]:
        self.flying_when_stopped = self.phase in FLYING or self.neutrals.burst_left > 0
        self._go(event, now)
        self.exit_code, self.stop_reason = code, reason
        return [_ev("error" if code else "info", name, reason), Finish(code, reason)]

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
    def mission_time(self) -> float | None:
        return self._mission_t if self.phase in FLYING else None

    # ---- events --------------------------------------------------------------------------------------------
    def on_heartbeat(self, now: float, armed: bool, mode: int, vehicle_type: int) -> list[Action]:
        changed = (armed, mode) != (self.armed, self.mode)
        self.armed, self.mode = armed, mode
        out: list[Action] = []
        if self.phase is Phase.WAIT_VEHICLE:
            out.append(_ev("info", "vehicle_found", f"autopilot type {vehicle_type}", armed=armed, mode=mode))
            out += self._startup(self.startup.vehicle_found(now), now)
        elif changed:
            out.append(_ev("info", "vehicle_mode", f"armed={armed} mode={mode}", armed=armed, mode=mode))
        if self.phase is Phase.ARMING:
            out += self._startup(self.startup.armed(self.flyable), now)
        if self.phase in FLYING and not self.flyable:
            out += self._disengage(now, "vehicle no longer armed in a flight mode")
        if (
            armed
            and mode not in self.cfg.flight_modes
            and mode != self._mode_reported
            and self.phase in RUNNING
        ):
            self._mode_reported = mode  # said once per mode entered
            out.append(
                _ev(
                    "info",
                    "mode_not_flown",
                    f"mode {mode}: this service flies in MANUAL only (ALT_HOLD "
                    "would read its yaw torque as a yaw rate); the pilot has the vehicle",
                    mode=mode,
                )
            )
        elif mode in self.cfg.flight_modes:
            self._mode_reported = None
        return out

    def on_param(self, now: float, name: str, value: float) -> list[Action]:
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
                _ev(
                    "warn",
                    "command_refused",
                    f"vehicle answered {name} with {text}",
                    command=name,
                    result=text,
                )
            ]
        return []

    def on_state(self, now: float, intake: Intake) -> tuple[Answer, list[Action]]:
        """What to send for one state, and what else to do."""
        v = intake.verdict
        if self.phase not in RUNNING or v in (Verdict.DUPLICATE, Verdict.OUT_OF_ORDER):
            return Answer.SILENT, []
        if v in (Verdict.INVALID, Verdict.IMPLAUSIBLE, Verdict.UNCONFIRMED):
            event = _ev("warn", f"state_{v.value}", f"{intake.reason or v.value}; not acted on", intake.t)
            return (Answer.NEUTRAL if self.phase in FLYING else Answer.SILENT), [event]
        if self._last_state_t is not None:
            # vehicle time, across reboots of its clock: after one, it counts from the autopilot's restart
            period = self.rate.median_interval or self.cfg.control_period
            self._elapsed += intake.t + period if v is Verdict.REBOOT else intake.t - self._last_state_t
        self._last_state_wall, self._last_state_t = now, intake.t
        out: list[Action] = [
            _ev("warn", "state_rate_low", m) for m in self.rate.observe(intake.t, v in RESTARTS)
        ]
        if self.rate.wants_request(now):
            out += self._stream_requests()
        answer = self._engagement(now, intake, out)
        if self.cfg.duration is not None and self._elapsed >= self.cfg.duration - 1e-9:
            reason = f"--duration {self.cfg.duration:g} s of vehicle time reached"
            out += self._finish("duration", now, EXIT_OK, reason, "mission_complete")
        elif answer is Answer.FLY and self.mission_end is not None and self.flight_time >= self.mission_end:
            reason = f"mission flown to its end ({self.mission_end:g} s of mission time)"
            out += self._finish("duration", now, EXIT_OK, reason, "mission_complete")
        return answer, out

    def _engagement(self, now: float, intake: Intake, out: list[Action]) -> Answer:
        if self.phase is Phase.HELD:
            self._go("fresh", now)
            out += [
                _ev("info", "state_fresh", "fresh state again", intake.t),
                RestartController("fresh state"),
            ]
            out.append(
                _ev("info", "guidance_resumed", "the same mission, controller re-initialised", intake.t)
            )
        if self.phase is Phase.STANDBY and self.flyable:
            self._go("engage", now)
            self.engagements += 1
            if self._mission_start is None or not self.cfg.resume:
                self._mission_start = self._elapsed
                self.mission_start_vehicle_time = intake.t
            mission_t = self._elapsed - self._mission_start
            message = f"engagement {self.engagements} at mission time {mission_t:.2f} s"
            out += [Engage(), _ev("info", "guidance_engaged", message, intake.t)]
        elif self.phase is Phase.ENGAGED and intake.verdict in RESTARTS:
            name = f"state_{intake.verdict.value}"
            out += [
                RestartController(intake.verdict.value),
                _ev("warn", name, "controller re-initialised", intake.t),
            ]
        if self.phase is not Phase.ENGAGED:  # not ours to command, but for a disengaging burst's neutrals
            held = self.phase is Phase.HELD
            return Answer.NEUTRAL if not held and self.neutrals.answer_state(now) else Answer.SILENT
        assert self._mission_start is not None
        # mission time runs on the odometer: through a reboot of the vehicle's clock the path goes on
        self._mission_t = self.flight_time = self._elapsed - self._mission_start
        return Answer.FLY

    def _disengage(self, now: float, reason: str) -> list[Action]:
        self._go("disengage", now)
        self.neutrals.start_burst(now)
        message = f"{reason}; a neutral burst, then no MANUAL_CONTROL"
        return [_ev("warn", "guidance_disengaged", message), RestartController("disengaged")]

    def on_stop(self, now: float, reason: str) -> list[Action]:
        if self.phase is Phase.DONE:
            return []
        return self._finish("stop", now, EXIT_OK, reason, "stop_requested")

    # ---- time ----------------------------------------------------------------------------------------------
    def tick(self, now: float, refused: Refused = NOTHING_REFUSED) -> list[Action]:
        out: list[Action] = []
        if now >= self._next_heartbeat:
            out.append(SendHeartbeat())
            self._next_heartbeat = now + 1.0
        if self.phase in RUNNING and now >= self._next_timesync:
            out.append(SendTimesync())
            self._next_timesync = now + 1.0
        if self.phase is Phase.WAIT_VEHICLE:
            out += self._startup(self.startup.no_vehicle(now, refused), now)
        elif self.phase is Phase.CHECK_SYSID:
            out += self._startup(self.startup.ask_sysid(now), now)
        elif self.phase is Phase.ARMING:
            out += self._startup(self.startup.arming_timeout(now), now)
        elif self.phase in RUNNING:
            out += self._liveness(now)
        return out

    def _liveness(self, now: float) -> list[Action]:
        out: list[Action] = []
        if self._last_state_wall is None and now >= self._next_streams:
            out += self._stream_requests()  # no state yet: the requests may have been lost; ask again
            self._next_streams = now + RETRY_S
        age = now - self._last_state_wall if self._last_state_wall is not None else 0.0
        if self.phase is Phase.ENGAGED and age > self.cfg.stale_timeout:
            if self._mission_nearly_over():
                reason = f"--duration {self.cfg.duration:g} s reached (its last states never came)"
                return out + self._finish("duration", now, EXIT_OK, reason, "mission_complete")
            out += self._go("stale", now)
            self.neutrals.hold_from(now)
            message = f"no fresh state for {age:.2f} s; sending neutral"
            out += [_ev("warn", "state_stale", message, self._last_state_t, wall_age_s=round(age, 3))]
            out.append(RestartController("state stale"))
        if self.neutrals.due(now, self.phase is Phase.HELD):
            # held: keeps the vehicle at rest and its pilot-input failsafe quiet; a burst: after disengaging
            out.append(SendNeutral())
        return out

    def _mission_nearly_over(self) -> bool:
        d = self.cfg.duration
        return d is not None and self._elapsed >= d - self.cfg.stale_timeout

    def _stream_requests(self) -> list[Action]:
        period = self.cfg.control_period
        return [
            SendCommand("stream_attitude", *message_interval(MSG_ID_ATTITUDE, period)),
            SendCommand("stream_position", *message_interval(MSG_ID_LOCAL_POSITION_NED, period)),
        ]

    def next_deadline(self) -> float:
        """When `tick` next has something to do (the loop sleeps until then, or until a datagram comes)."""
        times = [self._next_heartbeat]
        if self.phase in RUNNING:
            times.append(self._next_timesync)
            if self._last_state_wall is None:
                times.append(self._next_streams)
            elif self.phase is Phase.ENGAGED:
                times.append(self._last_state_wall + self.cfg.stale_timeout)
            neutral = self.neutrals.deadline(self.phase is Phase.HELD)
            if neutral is not None:
                times.append(neutral)
        elif self.phase is not Phase.DONE:
            times.append(self.startup.deadline(self.phase is Phase.WAIT_VEHICLE, self.phase is Phase.ARMING))
        return min(times)
