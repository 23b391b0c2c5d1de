"""The Supervisor's rules while flying, pure: what a state is answered with, engaging, disengaging and
releasing, the vehicle against its profile, a diverged controller, a new mission.

A part of `Supervisor` (supervisor.py holds its state); split by topic only to keep each file short."""

from __future__ import annotations

import math

from auv_npc.protocol.ids import MAV_SEVERITY_INFO, MAV_SEVERITY_WARNING
from auv_npc.service.actions import Action, Answer, Engage, RestartController, SendStatustext, emit
from auv_npc.service.flight.intake import RESTARTS, Intake, Verdict
from auv_npc.service.supervisor import engagement
from auv_npc.service.supervisor.phases import EXIT_ABORTED, EXIT_OK, FLYING, RUNNING, Phase
from auv_npc.service.supervisor.track_watch import OffTrack

Wrench = tuple[float, float, float]
# states in a row beyond --max-tilt-deg that end the run: one wild attitude is answered with neutral only,
# as the intake never believes one wild state
TILTED_STATES = 2


class FlightRules:
    def on_state(self, now: float, intake: Intake) -> tuple[Answer, list[Action]]:
        """What to send for one state, and what else to do."""
        v = intake.verdict
        if self.phase not in RUNNING or v in (Verdict.DUPLICATE, Verdict.OUT_OF_ORDER):
            return Answer.SILENT, []
        if self.phase in FLYING and v in (Verdict.OK, Verdict.IMPLAUSIBLE):
            mismatch = self._response(intake)  # an implausible speed may be this vehicle's true one
            if mismatch is not None:
                return Answer.NEUTRAL, self._abort(now, mismatch, intake.t)
        if self.phase in FLYING and v is not Verdict.INVALID:
            tilted = self._tilted(intake.tilt)
            self.tilted_states = self.tilted_states + 1 if tilted is not None else 0
            if tilted is not None and self.tilted_states >= TILTED_STATES:
                told = "tilted beyond the limit: stopped"
                stop = self._finish("abort", now, EXIT_ABORTED, tilted, "tilt_limit", intake.t, told)
                return Answer.NEUTRAL, stop
            if tilted is not None:
                return Answer.NEUTRAL, [emit("warn", "state_tilted", f"{tilted}; neutral", intake.t)]
        if v in (Verdict.INVALID, Verdict.IMPLAUSIBLE, Verdict.UNCONFIRMED):
            said = emit("warn", f"state_{v.value}", f"{intake.reason or v.value}; not acted on", intake.t)
            return (Answer.NEUTRAL if self.phase in FLYING else Answer.SILENT), [said]
        if self._last_state_t is not None:
            # vehicle time, across reboots of its clock: after one, it counts from the autopilot's restart
            period = self.rate.median_interval or self.cfg.control_period
            self._elapsed += intake.t + period if v is Verdict.REBOOT else intake.t - self._last_state_t
        self._last_state_wall, self._last_state_t = now, intake.t
        out: list[Action] = [
            emit("warn", "state_rate_low", m) for m in self.rate.observe(intake.t, v in RESTARTS)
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
                emit("info", "state_fresh", "fresh state again", intake.t),
                RestartController("fresh state"),
            ]
            out += [
                emit("info", "guidance_resumed", "the same mission, controller re-initialised", intake.t),
                SendStatustext(MAV_SEVERITY_INFO, "fresh state: guidance resumed"),
            ]
        # the conditions cost a little: looked at in READY only, once a state, never per state flown
        conditions = self._conditions(now) if self.phase is Phase.READY else None
        if conditions is not None and not engagement.may_engage(conditions) and not self.cfg.engage_on_arm:
            # a start holds for the state it was given on: not for whenever the vehicle is flyable again
            reason = engagement.refusal(conditions) or "not ready"
            out += self._release(now, f"the start lapsed: {reason}")
        elif conditions is not None and engagement.may_engage(conditions):
            self._go("engage", now)
            self.neutrals.cancel_burst()  # a disengagement's neutrals must not fall between our commands
            self.engagements += 1
            if self._mission_start is None or not self.cfg.resume:
                self._mission_start = self._elapsed
                self.mission_start_vehicle_time = intake.t
            mission_t = self._elapsed - self._mission_start
            message = f"engagement {self.engagements} at mission time {mission_t:.2f} s"
            told = SendStatustext(MAV_SEVERITY_INFO, f"guidance engaged at mission t {mission_t:.1f} s")
            out += [Engage(), emit("info", "guidance_engaged", message, intake.t), told]
            self.track.restart()
        elif self.phase is Phase.ENGAGED and intake.verdict in RESTARTS:
            name = f"state_{intake.verdict.value}"
            out += [
                RestartController(intake.verdict.value),
                emit("warn", name, "controller re-initialised", intake.t),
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
        self.left_because = reason
        self.neutrals.start_burst(now)
        message = f"{reason}; a neutral burst, then no MANUAL_CONTROL"
        told = SendStatustext(MAV_SEVERITY_WARNING, f"disengaged: {reason}")
        return [emit("warn", "guidance_disengaged", message), told, RestartController("disengaged")]

    def _release(self, now: float, reason: str, by_operator: bool = False) -> list[Action]:
        """Out of guidance until the operator starts again: a neutral burst if it was flying, then silence."""
        if self.phase in FLYING:
            self.neutrals.start_burst(now)
        self._go("release", now)
        self.left_because = reason
        out: list[Action] = [RestartController("released")]
        if self.response is not None:
            self.response.restart()
        message = f"{reason}; a neutral burst, then no MANUAL_CONTROL until the operator starts again"
        out += [emit("warn", "guidance_released", message), SendStatustext(MAV_SEVERITY_WARNING, reason)]
        return out + self._waiting(now, auto_start=not by_operator)

    def on_commanded(
        self,
        now: float,
        t: float,
        wrench: Wrench,
        saturation: Wrench | None,
        off_path: float = 0.0,
        off_depth: float = 0.0,
    ) -> list[Action]:
        """A command the controller flew, the vehicle `off_path` m in the plane and `off_depth` m in depth
        from where its mission says it should be: is it following (no chatter, as its profile says; not off
        its path or its depth plan and not closing)?"""
        if self.phase not in FLYING:
            return []
        lost = self.track.observe(t, off_path, off_depth)
        if lost is not None:
            return self._off_path(now, lost)
        if self.response is None or self.mismatch is not None:
            return []
        mismatch = self.response.commanded(t, wrench, saturation)
        return self._abort(now, mismatch, t) if mismatch is not None else []

    def _off_path(self, now: float, off: OffTrack) -> list[Action]:
        """Off its path or depth plan: as a divergence, that engagement is over, never re-tried by itself."""
        self.off_track, told = off, f"off its {off.what}: stopped"
        if self.cfg.engage_on_arm:
            ends = f"{off.reason}; the run ends"
            return self._finish("abort", now, EXIT_ABORTED, ends, "off_path", off.t, told)
        return [emit("error", "off_path", off.reason, off.t), *self._release(now, told)]

    def _response(self, intake: Intake) -> str | None:
        """The vehicle against its profile's envelope (service/supervisor/response_check.py), while flying."""
        if self.response is None or self.mismatch is not None:
            return None
        return self.response.observe(intake.t, intake.nu)

    def _tilted(self, tilt: tuple[float, float]) -> str | None:
        """Why a vehicle rolled or pitched this far cannot be flown on (the controller's hull is level: its
        horizontal thrust no longer acts in the horizontal plane), None while within --max-tilt-deg."""
        worst, axis = max((abs(tilt[0]), "rolled"), (abs(tilt[1]), "pitched"))
        if worst <= self.cfg.max_tilt:
            return None
        limit = math.degrees(self.cfg.max_tilt)
        return f"the vehicle {axis} to {math.degrees(worst):.0f} deg, beyond --max-tilt-deg {limit:g}"

    def _abort(self, now: float, reason: str, t: float) -> list[Action]:
        self.mismatch = reason
        return self._finish("abort", now, EXIT_ABORTED, reason, "profile_mismatch", t)

    def on_diverged(self, now: float, vehicle_time: float | None, message: str) -> list[Action]:
        """The controller diverged: that engagement is over, never re-tried by itself."""
        self.divergences.append(vehicle_time)
        if self.phase not in FLYING:
            return []
        if self.cfg.engage_on_arm:
            reason = f"the controller diverged ({message}); --engage on-arm: the run ends"
            told = "controller diverged: stopped"
            return self._finish("abort", now, EXIT_ABORTED, reason, "controller_stopped", vehicle_time, told)
        return self._release(now, "controller diverged: stopped")

    def restart_mission(self, now: float, reason: str) -> list[Action]:
        """A new mission (the vehicle's, followed): mission time from 0 at the next engagement, which lays it
        out from where the vehicle is; flying, a disengagement first (its neutral burst)."""
        self._mission_start, self.mission_end = None, None
        if self.phase not in FLYING:
            return []
        if self.cfg.engage_on_arm:
            return self._disengage(now, reason)
        return self._release(now, f"{reason}: start it to fly it")  # consent was for the mission before
