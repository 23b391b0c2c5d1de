"""The loop's hands: what comes in from the link handed to the supervisor, what it says carried out, and the
stop's neutrals and disarm.

A part of `ServiceLoop` (loop.py holds its state and the critical path); split only to keep each file
short."""

from __future__ import annotations

import select
import time

from auv_npc.protocol.command import neutral
from auv_npc.protocol.command_sender import CommandResult
from auv_npc.protocol.ids import GPS_FIX_TYPE_3D, MAV_TYPE_ONBOARD_CONTROLLER
from auv_npc.protocol.input_hold import input_hold_from_text
from auv_npc.protocol.messages import (
    Attitude,
    CommandAck,
    CommandLong,
    EkfStatusReport,
    GpsGlobalOrigin,
    GpsRawInt,
    Heartbeat,
    LocalPositionNed,
    ManualControl,
    Message,
    NamedValueFloat,
    Odometry,
    ParamValue,
    Statustext,
    Timesync,
)
from auv_npc.protocol.pilot_gain import gain_from_named_value, gain_from_text
from auv_npc.protocol.vehicle_commands import arm, companion_heartbeat, param_request, result_name
from auv_npc.service.actions import (
    Action,
    Emit,
    FetchMission,
    Finish,
    RequestParams,
    RestartController,
    SendAck,
    SendCommand,
    SendHeartbeat,
    SendNeutral,
    SendStatustext,
    SendTimesync,
)
from auv_npc.service.flight import pilot_gain
from auv_npc.service.flight.pilot import Flight
from auv_npc.service.link.vehicle_link import FromOther
from auv_npc.service.mission.navigation import GeoOrigin, local_north_east
from auv_npc.service.supervisor.engagement import statustext
from auv_npc.service.supervisor.operator_commands import operator_command

NEUTRAL_ON_EXIT = 5
DISARM_WAIT_S = 2.0


class Dispatch:
    # ---- doing what the supervisor says --------------------------------------------------------------------
    def execute(self, actions: list[Action], now: float) -> None:
        for a in actions:
            if isinstance(a, Emit):
                self.events.emit(a.level, a.name, a.message, a.vehicle_time, **a.fields)
            elif isinstance(a, SendCommand):
                self.link.send(self.sender.submit(now, a.name, a.command, a.params))
            elif isinstance(a, RequestParams):
                for name in a.names:
                    self.link.send(param_request(self.link.vehicle, name))
            elif isinstance(a, SendHeartbeat):
                self.link.send(companion_heartbeat(a.uptime_s, a.engaged))
            elif isinstance(a, SendStatustext):
                for line in statustext(a.text):
                    self.link.tell_ground_station(Statustext(a.severity, line))
            elif isinstance(a, SendAck):
                self.link.send(CommandAck(a.command, a.result, 0, 0, a.to[0], a.to[1]))
            elif isinstance(a, SendTimesync):
                self.link.send(self.timesync.request(time.monotonic_ns()))
            elif isinstance(a, SendNeutral):
                self._send(self.pilot.neutral())
            elif isinstance(a, RestartController):
                self.pilot.restart()
            elif isinstance(a, FetchMission):
                self.mission.start(now)
            elif isinstance(a, Finish):
                pass  # the supervisor's exit code ends the loop

    def _send(self, flight: Flight) -> None:
        self.link.send(flight.manual_control)
        self.stats.manual_controls += 1
        self.stats.neutral_sent += flight.output is None

    # ---- incoming ------------------------------------------------------------------------------------------
    def handle(self, msg: Message | FromOther, now: float, t_in: int) -> None:
        if isinstance(msg, FromOther):
            self._from_other(msg, now)
            return
        self.mission.handle(msg, now)
        if isinstance(msg, Attitude | LocalPositionNed | Odometry):
            state = self.assembler.feed(msg)
            if state is not None:
                self.on_state(state, now, t_in)
        elif isinstance(msg, Heartbeat):
            if msg.is_autopilot:  # a companion's armed bit is not the vehicle's
                self.execute(self.sup.on_heartbeat(now, msg.armed, msg.custom_mode, msg.type), now)
        elif isinstance(msg, ParamValue):
            self.execute(self.sup.on_param(now, msg.param_id, msg.param_value), now)
        elif isinstance(msg, CommandAck):
            result = self.sender.on_ack(msg, now)
            if result is not None:
                self.execute(self.sup.on_command_result(now, result.name, result.result), now)
        elif isinstance(msg, Timesync):
            self.timesync.answer(msg, time.monotonic_ns())
        elif isinstance(msg, Statustext):
            self.events.emit("info", "vehicle_text", msg.text)
            self._gain_said(gain_from_text(msg.text), now, streamed=False)
            held = input_hold_from_text(msg.text)
            if held is not None:
                self.execute(self.sup.on_input_hold(now, held), now)
        elif isinstance(msg, NamedValueFloat):
            self._gain_said(gain_from_named_value(msg.name, msg.value), now, streamed=True)
        elif isinstance(msg, EkfStatusReport):
            self.sup.preflight.ekf(msg.flags)
        elif isinstance(msg, GpsGlobalOrigin):
            self.sup.preflight.origin(msg.latitude / 1e7, msg.longitude / 1e7)
        elif isinstance(msg, GpsRawInt):
            self._usbl_fix(msg)
        if isinstance(msg, LocalPositionNed):  # after any answer: the preflight times the streams
            self.sup.preflight.position(now, msg.time_boot_ms / 1000.0)
        elif isinstance(msg, Attitude):
            self.sup.preflight.attitude(now)

    def _joystick(self) -> dict[str, float]:
        """The joystick parameters the preflight read from the vehicle (empty until they come)."""
        return dict(self.sup.preflight.obs.joystick)

    def _gain_said(self, said: float | None, now: float, *, streamed: bool) -> None:
        """The pilot gain the vehicle said: a text after a button press, or its stream's repeated report."""
        if said is None:
            return
        args = (self.pilot.channel, self.pilot.profile, said, self._joystick())
        if streamed:
            self.sup.preflight.running_gain(said)
        followed = self.gain_reports.heard(*args) if streamed else self.gain_reports.told(*args)
        if followed is not None:
            self.execute([followed], now)

    def _after_reboot(self, now: float) -> Emit | None:
        self.execute(self.sup.on_input_hold(now, False, "the vehicle restarted"), now)
        self.gain_reports.forget()  # the next streamed gain is decided afresh: the boot gain, or a new press
        self.sup.preflight.running_gain(None)
        return pilot_gain.after_reboot(self.pilot.channel, self.pilot.profile, self._joystick())

    def _usbl_fix(self, msg: GpsRawInt) -> None:
        """A position fix (a USBL's, fed to the autopilot as GPS) about the vehicle's origin, to the pilot."""
        origin = self.sup.preflight.obs.origin
        if msg.fix_type < GPS_FIX_TYPE_3D or origin is None:
            return
        north, east = local_north_east(msg.lat / 1e7, msg.lon / 1e7, GeoOrigin(*origin))
        if self.pilot.fixes.add(msg.time_usec, north, east) and self.pilot.fixes.received == 1:
            self.events.emit(
                "info", "usbl_fixes", "position fixes from the vehicle: fusing them (fix_fusion)"
            )

    def _from_other(self, other: FromOther, now: float) -> None:
        """Another sender on the link: an operator's command, or another controller."""
        msg, source = other.message, other.source
        if isinstance(msg, CommandLong):
            cmd = operator_command(msg, source, self.link.us, self.link.vehicle[0])
            if cmd is not None:
                self.execute(self.sup.on_operator(now, cmd), now)
        elif source[0] != self.link.us[0]:
            return  # another system's controller does not command the vehicle through ArduSub's gate
        elif isinstance(msg, Heartbeat) and msg.type == MAV_TYPE_ONBOARD_CONTROLLER:
            self.execute(self.sup.on_peer_heartbeat(now, source, msg.custom_mode), now)
        elif isinstance(msg, ManualControl) and msg.target in (0, self.link.vehicle[0]):
            self.execute(self.sup.on_peer_manual_control(now, source), now)

    # ---- at the stop ---------------------------------------------------------------------------------------
    def shutdown(self) -> None:
        """Neutral a few times if we were flying; disarm a vehicle we armed that is still armed (or may be: a
        start-up that failed after the arm), and wait for its answer."""
        sup, link = self.sup, self.link
        if sup.flying_when_stopped or (sup.exit_code is None and sup.mission_time is not None):
            for _ in range(NEUTRAL_ON_EXIT):
                link.send(neutral(link.vehicle[0]))
                time.sleep(0.01)
        if sup.disarm_due:
            self._disarm()
        c = self.stats
        self.events.emit(
            "info",
            "service_stop",
            f"stopping ({sup.stop_reason or 'error'})",
            states_received=c.states,
            commands_sent=c.manual_controls,
        )

    def _disarm(self) -> None:
        now = self.clock()
        self.link.send(self.sender.submit(now, "disarm", *arm(False)))
        deadline = now + DISARM_WAIT_S
        done: CommandResult | None = None  # the disarm's answer, or its last retry gone unanswered
        while done is None and self.clock() < deadline:
            select.select([self.link], [], [], 0.05)
            now = self.clock()
            acks = [m for m in self.link.receive(now)[0] if isinstance(m, CommandAck)]
            results = [r for m in acks if (r := self.sender.on_ack(m, now)) is not None]
            resend, failed = self.sender.due(now)
            for message in resend:
                self.link.send(message)
            # the disarm's answer, not a stream request's
            done = next((r for r in (*results, *failed) if r.name == "disarm"), None)
        if done is not None and done.result is not None:
            text = f"disarm of the vehicle this service armed: {result_name(done.result)}"
            self.events.emit("info" if done.result == 0 else "warn", "disarming", text)
        else:
            text = f"the vehicle did not answer the disarm within {DISARM_WAIT_S:g} s: it may still be armed"
            self.events.emit("warn", "disarm_unanswered", text)
