"""The service's one loop: wait for a datagram or the next deadline, hand what came to the supervisor, do what
it says. Everything that decides is elsewhere and pure; this is the I/O and the clock."""

from __future__ import annotations

import gc
import select
import time
import traceback
from array import array
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from auv_npc.protocol.command_sender import CommandSender
from auv_npc.protocol.messages import Message
from auv_npc.protocol.state import StateAssembler, VehicleState
from auv_npc.protocol.telemetry import PathRecord, StatusRecord
from auv_npc.protocol.transport import RECEIVE_BATCH
from auv_npc.service.actions import Answer, Engage, RestartController
from auv_npc.service.dispatch import Dispatch
from auv_npc.service.events import EventLog
from auv_npc.service.flight.intake import StateIntake, Verdict
from auv_npc.service.flight.pilot import DIVERGED, Flight, Pilot
from auv_npc.service.flight.pilot_gain import GainReports
from auv_npc.service.link.batch import newest_state_only, pause_notice
from auv_npc.service.link.mission_traffic import MissionTraffic
from auv_npc.service.link.timesync import TimesyncEstimator
from auv_npc.service.link.vehicle_link import VehicleLink
from auv_npc.service.rehearsal.replica import Cue, Rehearsal
from auv_npc.service.report.trace import Trace
from auv_npc.service.supervisor.status import STATUS_EVERY_S, PathCache, Progress, status_record
from auv_npc.service.supervisor.supervisor import Supervisor

MAX_WAIT_S = 0.1
GC_YOUNG_THRESHOLD = 700  # CPython's own default threshold for generation 0
GC_MIDDLE_THRESHOLD = 10


class Telemetry(Protocol):
    """What the loop needs of a telemetry publisher: calls that never block."""

    def publish_step(
        self, state: VehicleState, eta: tuple[float, float, float], flight: Flight, link: dict[str, object]
    ) -> None: ...

    def publish_status(self, record: StatusRecord | PathRecord) -> None: ...

    def close(self) -> None: ...


@dataclass
class LoopStats:
    states: int = 0
    internal_errors: int = 0
    manual_controls: int = 0
    neutral_sent: int = 0
    states_skipped: int = 0  # after a pause: superseded by a newer state of the same batch, never answered
    states_expired: int = 0  # received longer than the stale timeout before they would have been answered
    commands_late: int = 0  # sent more than a control period after their state was received
    latency_us: array[float] = field(default_factory=lambda: array("d"))  # 8 bytes a state, not 32
    flying_since_cpu_s: float | None = None  # the process's CPU time at the first command flown
    trace: Trace = field(default_factory=Trace)


class ServiceLoop(Dispatch):
    def __init__(
        self,
        link: VehicleLink,
        supervisor: Supervisor,
        pilot: Pilot,
        intake: StateIntake,
        events: EventLog,
        telemetry: Telemetry | None,
        *,
        compensate_age: bool,
        warm_up: bool,
        clock: Callable[[], float] = time.monotonic,
        run_id: str = "",
    ) -> None:
        self.link, self.sup, self.pilot, self.intake, self.events = link, supervisor, pilot, intake, events
        self.telemetry = telemetry
        self.compensate_age = compensate_age
        self.clock = clock
        self.assembler = StateAssembler()
        self.timesync = TimesyncEstimator()
        self.sender = CommandSender(link.vehicle, link.us)
        self.stats = LoopStats()
        self.mission = MissionTraffic(pilot, link)
        self.rehearsal = Rehearsal(pilot) if warm_up else None
        self.gain_reports = GainReports()  # what the vehicle said of its gain: each thing is said once
        self._stop_reason: str | None = None
        self._waited = False  # this batch was found waiting after a rehearsal
        self._wake_by = 0.0  # the latest the loop asked to wake: later than that, it was held up
        self._overrun = 0.0  # how much later than _wake_by the pass before this one ended
        self.run_id = run_id
        self._latest: tuple[VehicleState, float | None] | None = None  # the last state flown, its depth aim
        self._next_status, self._status_failed, self._path = 0.0, False, PathCache()
        self._stale_s = supervisor.cfg.stale_timeout
        self._period_ns = round(supervisor.cfg.control_period * 1e9)

    def on_state(self, state: VehicleState, now: float, t_in: int) -> None:
        """The critical path: vet, decide, fly, send; then what the command did not need."""
        self.stats.states += 1
        if self.clock() - now > self._stale_s:
            # received before a pause in this batch: no command for it, the supervisor's timer holds neutral
            self.stats.states_expired += 1
            return
        intake = self.intake.accept(state)
        rebooted = self._after_reboot(now) if intake.verdict is Verdict.REBOOT else None
        answer, actions = self.sup.on_state(now, intake)
        for a in actions:
            if isinstance(a, Engage):
                self.pilot.engage(intake, state.z)  # the mission laid out from here, the first time
                self.sup.mission_end = self.pilot.mission_end
            elif isinstance(a, RestartController):
                self.pilot.restart()
        if answer is Answer.FLY:
            mission_time = self.sup.flight_time
            assert mission_time is not None
            t0 = time.perf_counter_ns()
            flight = self.pilot.fly(mission_time, intake, state.z, state.w, self._state_age(state))
            t1 = time.perf_counter_ns()
        else:
            flight = self.pilot.idle(intake, self.sup.mission_time)
        if answer is not Answer.SILENT:
            self._send(flight)
        t2 = time.perf_counter_ns()
        # ---- after the send: nothing below delays the command
        self.stats.commands_late += answer is not Answer.SILENT and t2 - t_in > self._period_ns
        if answer is Answer.FLY:
            learnt = self.pilot.after_send()
            if learnt is not None:
                self.execute([learnt, *self.sup.on_diverged(now, state.t, learnt.message)], now)
            if self.rehearsal is not None:
                self.rehearsal.flown(now, Cue(mission_time, intake, state.z, state.w), waited=self._waited)
        self._waited = False  # only the batch's first state can have waited for the rehearsal
        if intake.verdict is not Verdict.INVALID:  # the intake found its values finite
            self._latest = (state, flight.depth_ref)
        later = [a for a in actions if not isinstance(a, RestartController | Engage)]
        self.execute([*later, rebooted] if rebooted is not None else later, now)
        if flight.event is not None:
            self.execute([flight.event], now)
            if flight.event.name == DIVERGED:
                self.execute(self.sup.on_diverged(now, flight.event.vehicle_time, flight.event.message), now)
        if flight.output is not None:
            self.stats.flying_since_cpu_s = self.stats.flying_since_cpu_s or time.process_time()  # once
            self.stats.latency_us.append((t2 - t_in) / 1000.0)
            self.stats.trace.append(
                flight.output.t,
                intake.eta,
                flight.wrench,
                (t1 - t0) / 1000.0,
                self.sup.engagements,
                state.z,
                flight.depth_ref,
            )
            self.execute(self.mission.progress(flight.output.t, state.t), now)
            off = self.pilot.off_path(flight), self.pilot.off_depth(flight, state.z)
            limits = self.pilot.config.saturation
            self.execute(self.sup.on_commanded(now, state.t, flight.wrench, limits, *off), now)
        if self.telemetry is not None and answer is not Answer.SILENT:
            self.telemetry.publish_step(state, intake.eta, flight, self.link_summary())

    def _state_age(self, state: VehicleState) -> float:
        """How old the state is when we act on it, from the TIMESYNC clock offset (if asked to)."""
        offset = self.timesync.clock_offset_s
        if not self.compensate_age or offset is None:
            return 0.0
        return min(max(time.monotonic() + offset - state.t, 0.0), 1.0)

    def link_summary(self) -> dict[str, object]:
        c = self.intake.counts
        return {
            "rtt_s": self.timesync.rtt_s,
            "clock_offset_s": self.timesync.clock_offset_s,
            "states_received": self.stats.states,
            "commands_sent": self.stats.manual_controls,
            "dropped_states": sum(c[k] for k in ("duplicate", "out_of_order", "invalid", "implausible")),
            "unpaired_positions": self.assembler.unpaired,
            "states_skipped": self.stats.states_skipped,
            "states_expired": self.stats.states_expired,
            "commands_late": self.stats.commands_late,
            **self.link.counters(),
        }

    def status(self, now: float) -> StatusRecord:
        state, depth_ref = self._latest or (None, None)
        progress = Progress(*(self.mission.leg or (None, None)), depth_ref=depth_ref)
        counters, signing, gain = self.link.counters(), self.link.codec.signing, self.pilot.channel.pilot_gain
        wall = time.time()
        return status_record(self.sup, now, wall, self.run_id, state, progress, counters, signing, gain)

    def _publish_status(self, now: float) -> None:
        """Every STATUS_EVERY_S, the path now and then: a failure is said once, never the loop's end."""
        if self.telemetry is None or now < self._next_status:
            return
        self._next_status = now + STATUS_EVERY_S
        try:
            self.telemetry.publish_status(self.status(now))
            path = self._path.due(self.pilot.reference, time.time())
            if path is not None:
                self.telemetry.publish_status(path)
        except Exception as exc:  # a bug in a report must not end the loop that keeps the vehicle safe
            if not self._status_failed:  # said once, not five times a second
                self._status_failed = True
                self.events.emit("error", "status_failed", f"{exc!r}; no status published")

    # ---- the loop ------------------------------------------------------------------------------------------
    def stop(self, reason: str) -> None:
        self._stop_reason = reason  # from a signal handler: acted on at the top of the loop

    def run(self) -> int:
        gc.collect()
        gc.freeze()  # garbage collection pauses would land on a state being answered: collect between states
        gc.disable()
        self._wake_by = self.clock()
        try:
            while self.sup.exit_code is None:
                now = self.clock()
                self._overrun = now - self._wake_by  # a pause after the last wakeup, while it was handled
                if self._stop_reason is not None:
                    self.execute(self.sup.on_stop(now, self._stop_reason), now)
                    break
                self.execute(self.sup.tick(now, self.link.refused()), now)
                self._publish_status(now)
                planned = self.mission.tick(now)
                self.execute(list(self.mission.take_events()), now)  # the vehicle's mission changing
                if planned is not None:
                    if planned.note:
                        self.events.emit("warn", "mission_origin", planned.note)
                    self.sup.preflight.mission_extent(planned.extent_m)
                    if planned.rejoin:
                        self.execute(self.sup.restart_mission(now, "the vehicle's new mission"), now)
                    self.execute(self.sup.on_mission(now, planned.problem), now)
                self._commands_due(now)
                wake = min(self.sup.next_deadline(), self.sender.next_deadline())
                if self.telemetry is not None:
                    wake = min(wake, self._next_status)
                rehearse_at = self.rehearsal.due_at() if self.rehearsal is not None else None
                if rehearse_at is not None:
                    wake = min(wake, rehearse_at)
                wait = min(max(wake - now, 0.0), MAX_WAIT_S)
                self._wake_by = now + wait
                ready = bool(select.select([self.link], [], [], wait)[0])
                since = None  # the state-in time, when not the moment it is received (see Rehearsal.warm)
                if not ready and rehearse_at is not None and self.clock() >= rehearse_at:
                    ready, since = self.rehearsal.warm(self.link)  # type: ignore[union-attr]
                if ready:
                    self._receive(since)
                    self._collect_garbage()  # after answering, never between a rehearsal and its state
        finally:
            gc.enable()
        return self.sup.exit_code if self.sup.exit_code is not None else 0

    def _receive(self, since: int | None = None) -> None:
        t_in = since if since is not None else time.perf_counter_ns()
        self._waited = since is not None
        now = self.clock()
        read_before = self.link.transport.counters.datagrams
        messages, events = self.link.receive(now)
        self.execute(list(events), now)
        # a full read left more of a backlog in the socket: the newest state is in a later read
        more = self.link.transport.counters.datagrams - read_before >= RECEIVE_BATCH
        late = max(now - self._wake_by, self._overrun)
        batch = newest_state_only(messages, late, self._stale_s, more_waiting=more)
        # awake from here: the next pass measures from this read, unless it is still the same backlog
        self._wake_by, self._overrun = now, (late if more else 0.0)
        for msg in batch.messages:
            try:
                self.handle(msg, now, t_in)
            except Exception as exc:  # a bug must not end the loop that keeps the vehicle safe
                self._internal_error(exc, msg)
            if self.sup.exit_code is not None:
                break  # a stop ends the batch too: no state is answered after it
        if batch.pause_s:  # said after the answer, which it must not delay
            self.stats.states_skipped += batch.skipped
            self.execute([pause_notice(batch)], now)

    def _internal_error(self, exc: Exception, msg: Message) -> None:
        self.stats.internal_errors += 1
        where = traceback.extract_tb(exc.__traceback__)[-1]
        text = f"{type(exc).__name__}: {exc} (handling {msg.NAME}, {where.filename}:{where.lineno})"
        self.events.emit("error", "internal_error", f"{text}; neutral, and carrying on")
        if self.sup.mission_time is not None:
            self._send(self.pilot.neutral())

    def _commands_due(self, now: float) -> None:
        resend, failed = self.sender.due(now)
        for message in resend:
            self.link.send(message)
        for result in failed:
            self.execute(self.sup.on_command_result(now, result.name, result.result), now)

    def _collect_garbage(self) -> None:
        """A young-generation collection right after answering, when the next state is a period away."""
        young, middle, _ = gc.get_count()
        if young > GC_YOUNG_THRESHOLD:
            gc.collect(1 if middle > GC_MIDDLE_THRESHOLD else 0)
