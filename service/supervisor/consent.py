"""The Supervisor's rules of consent, pure: the operator's start, stop and resume, other controllers on
the link, the pilot's input hold (ArduSub adds it to every command: protocol/input_hold.py), and the
conditions a start is judged by (engagement.py decides; this carries it out).

A part of `Supervisor` (supervisor.py holds its state); split by topic only to keep each file short."""

from __future__ import annotations

from auv_npc.protocol.ids import MAV_SEVERITY_INFO, MAV_SEVERITY_WARNING, mode_name
from auv_npc.protocol.vehicle_commands import result_name
from auv_npc.service.actions import Action, SendAck, SendStatustext, emit
from auv_npc.service.supervisor import engagement
from auv_npc.service.supervisor.engagement import Conditions
from auv_npc.service.supervisor.operator_commands import OperatorCommand
from auv_npc.service.supervisor.phases import FLYING

WAITING_EVERY_S = 30.0  # while waiting for the operator, said again this often
# ArduSub says "#Input Hold Disabled" only when a hold was set: with that text lost, a press at rest says
# nothing, and only a hold set and cleared again (or a disarm) tells the service
INPUT_HOLD = (
    "the pilot's input hold is set (ArduSub adds it to every MANUAL_CONTROL, ours too): clear it "
    '(input_hold_set, sticks at rest; if no "#Input Hold Disabled" comes, set it and clear it again) '
    "or disarm"
)


class Consent:
    def on_operator(self, now: float, cmd: OperatorCommand) -> list[Action]:
        """An operator's start, stop or resume: answered (ACK and STATUSTEXT), and acted on."""
        reply = engagement.reply(cmd.intent, self._conditions(now))
        out: list[Action] = [SendAck(cmd.command, reply.result, cmd.source)]
        who = f"system {cmd.source[0]} component {cmd.source[1]}"
        level = "info" if reply.result == 0 else "warn"
        result = result_name(reply.result)
        message = f"operator {cmd.intent.value} from {who}: {result}, {reply.message}"
        out.append(emit(level, f"operator_{cmd.intent.value}", message, source=list(cmd.source)))
        if reply.event == "release":
            return out + self._release(now, reply.message, by_operator=True)
        severity = MAV_SEVERITY_INFO if reply.result == 0 else MAV_SEVERITY_WARNING
        out.append(SendStatustext(severity, reply.message))
        if reply.event == "start":
            self._go("start", now)
        return out

    def on_peer_heartbeat(self, now: float, source: tuple[int, int], uptime_s: int) -> list[Action]:
        self.peers.heard_heartbeat(now, source, uptime_s)
        return self._other_controllers(now)

    def on_peer_manual_control(self, now: float, source: tuple[int, int]) -> list[Action]:
        self.peers.heard_manual_control(now, source)
        return self._other_controllers(now)

    def _other_controllers(self, now: float) -> list[Action]:
        who = self.peers.blocker(now)
        if who == self._blocked:
            return []
        self._blocked = who
        reason = self.peers.blocking(now)
        if reason is None:
            return [emit("info", "other_controller_gone", "no other controller heard on the link")]
        out: list[Action] = [emit("warn", "other_controller", f"{reason}; not engaging")]
        if self.phase in FLYING:
            out += self._release(now, "another controller on the link")
        return out

    def on_input_hold(self, now: float, held: bool, why: str = "#Input Hold Disabled") -> list[Action]:
        """ArduSub's input hold was set (its "#Input Hold Set") or cleared (its text, a disarm, a restart)."""
        if held == self.input_hold:
            return []
        self.input_hold = held
        if not held:
            return [emit("info", "input_hold_cleared", f"ArduSub's input hold is cleared ({why})")]
        out: list[Action] = [emit("warn", "input_hold", f"{INPUT_HOLD}; not engaging")]
        if self.phase in FLYING:
            out += self._release(now, "the pilot's input hold is set")
        return out

    def blocking(self, now: float) -> str | None:
        """Another controller on the link, or the pilot's held input: either adds to what we send."""
        return self.peers.blocking(now) or (INPUT_HOLD if self.input_hold else None)

    def _fresh(self, now: float) -> bool:
        return self._last_state_wall is not None and now - self._last_state_wall <= self.cfg.stale_timeout

    def _conditions(self, now: float) -> Conditions:
        return Conditions(
            self.phase,
            self.flyable,
            self._fresh(now),
            self.blocking(now),
            () if self.cfg.engage_on_arm else self.preflight_problems(now),  # on-arm: said, not waited for
            self._mode_names(),
        )

    def why_not_engaging(self, now: float) -> str | None:
        """What keeps a start from engaging now, None if nothing does."""
        return engagement.refusal(self._conditions(now))

    def preflight_problems(self, now: float) -> tuple[str, ...]:
        """One line per failing preflight check (service/supervisor/preflight.py); none: clear to engage."""
        return self.preflight.problems(now)

    def _waiting(self, now: float, auto_start: bool) -> list[Action]:
        """Standby: --engage on-arm starts by itself (but never after the operator's stop); otherwise say
        what the service waits for."""
        if self.cfg.engage_on_arm and auto_start:
            self._go("start", now)
            modes = self._mode_names()
            return [emit("info", "waiting_for_arm", f"--engage on-arm: engaging once armed in {modes}")]
        self._next_waiting = now + WAITING_EVERY_S
        what = "a resume (auv-npc resume)" if self.cfg.engage_on_arm else "the operator's start"
        text = f"waiting for {what}: auv-npc engage/resume, or MAV_CMD_MISSION_START to system "
        text += f"{self.cfg.sysid} component 191; arming alone does not engage"
        told = SendStatustext(MAV_SEVERITY_INFO, "waiting for start")
        return [emit("info", "waiting_for_start", text), told]

    def _mode_names(self) -> str:
        return "/".join(mode_name(m) for m in sorted(self.cfg.flight_modes))
