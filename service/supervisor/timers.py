"""The Supervisor's clock, pure: heartbeats, timesync, the startup's timeouts, stale state, the neutral
schedule, and when it next has something to do.

A part of `Supervisor` (supervisor.py holds its state); split by topic only to keep each file short."""

from __future__ import annotations

from auv_npc.protocol.ids import (
    MAV_SEVERITY_WARNING,
    MSG_ID_ATTITUDE,
    MSG_ID_GPS_RAW_INT,
    MSG_ID_LOCAL_POSITION_NED,
)
from auv_npc.protocol.vehicle_commands import message_interval
from auv_npc.service.actions import (
    Action,
    RestartController,
    SendCommand,
    SendHeartbeat,
    SendNeutral,
    SendStatustext,
    SendTimesync,
    emit,
)
from auv_npc.service.supervisor.phases import EXIT_OK, FLYING, RUNNING, Phase
from auv_npc.service.supervisor.signing_watch import NOTHING_REFUSED, Refused
from auv_npc.service.supervisor.startup import RETRY_S

FIX_STREAM_PERIOD_S = 0.2  # a 1 Hz USBL's fixes within 0.2 s of their arrival


class Timers:
    def tick(self, now: float, refused: Refused = NOTHING_REFUSED) -> list[Action]:
        out: list[Action] = []
        if now >= self._next_heartbeat:
            out.append(SendHeartbeat(now - self.started, self.phase in FLYING))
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
        return out + self.preflight.tick(now, self.phase in RUNNING)

    def _liveness(self, now: float) -> list[Action]:
        out: list[Action] = []
        if self.phase is Phase.STANDBY and now >= self._next_waiting:
            out += self._waiting(now, auto_start=False)
        if self._blocked is not None:
            out += self._other_controllers(now)  # gone: said, and no longer in the way
        if self.phase is Phase.READY and not self.cfg.engage_on_arm and not self._fresh(now):
            out += self._release(now, "the start lapsed: no fresh state from the vehicle")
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
            out += [
                emit("warn", "state_stale", message, self._last_state_t, wall_age_s=round(age, 3)),
                SendStatustext(MAV_SEVERITY_WARNING, f"no fresh state for {age:.1f} s: neutral"),
            ]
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
            # a USBL's fixes, where the vehicle has one (ArduSub sends GPS_RAW_INT with no fix otherwise)
            SendCommand("stream_fixes", *message_interval(MSG_ID_GPS_RAW_INT, FIX_STREAM_PERIOD_S)),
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
            if self.phase is Phase.STANDBY:
                times.append(self._next_waiting)
            neutral = self.neutrals.deadline(self.phase is Phase.HELD)
            if neutral is not None:
                times.append(neutral)
        elif self.phase is not Phase.DONE:
            times.append(self.startup.deadline(self.phase is Phase.WAIT_VEHICLE, self.phase is Phase.ARMING))
        return min(times)
