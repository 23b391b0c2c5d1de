"""The service's loop (service/loop.py) on a link that only records: what it sends for what comes, in order,
on a clock the test holds. The real link, sockets and processes are tests/integration's."""

from __future__ import annotations

import gc
import io
import os
from collections.abc import Iterator
from types import SimpleNamespace

import pytest

from auv_npc.protocol.command import DEFAULT_FULL_SCALE, is_neutral
from auv_npc.protocol.ids import (
    EKF_ATTITUDE,
    EKF_POS_HORIZ_REL,
    EKF_VELOCITY_HORIZ,
    MAV_AUTOPILOT_ARDUPILOTMEGA,
    MAV_CMD_MISSION_START,
    MAV_CMD_REQUEST_MESSAGE,
    MAV_MODE_FLAG_SAFETY_ARMED,
    MAV_RESULT_ACCEPTED,
    MAV_RESULT_DENIED,
    MAV_TYPE_ONBOARD_CONTROLLER,
    MAV_TYPE_SUBMARINE,
    MODE_MANUAL,
)
from auv_npc.protocol.messages import (
    Attitude,
    CommandAck,
    CommandLong,
    EkfStatusReport,
    Heartbeat,
    LocalPositionNed,
    ManualControl,
    Message,
    ParamRequestRead,
    ParamValue,
    Statustext,
    Timesync,
)
from auv_npc.protocol.telemetry import PathRecord, StatusRecord
from auv_npc.service.actions import (
    Emit,
    FetchMission,
    RequestParams,
    SendAck,
    SendCommand,
    SendHeartbeat,
    SendNeutral,
    SendStatustext,
    SendTimesync,
)
from auv_npc.service.control.config import preset
from auv_npc.service.events import EventLog
from auv_npc.service.flight.intake import Limits, StateIntake
from auv_npc.service.flight.pilot import Pilot
from auv_npc.service.link.mission_traffic import mission_extent
from auv_npc.service.link.vehicle_link import FromOther
from auv_npc.service.loop import ServiceLoop
from auv_npc.service.mission.catalogue import MissionSpec
from auv_npc.service.supervisor.operator_commands import Intent, command_for
from auv_npc.service.supervisor.phases import Phase
from auv_npc.service.supervisor.signing_watch import NOTHING_REFUSED, Refused
from auv_npc.service.supervisor.supervisor import Supervisor, SupervisorConfig
from auv_npc.vehicles.profile import load_profile

US, VEHICLE, GCS = (255, 191), (1, 1), (255, 190)
PERIOD, STALE = 0.05, 0.5
GOOD_EKF = EKF_ATTITUDE | EKF_VELOCITY_HORIZ | EKF_POS_HORIZ_REL


class Clock:
    """The loop's monotonic clock, moved by the test."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


class RecordingLink:
    """What the loop uses of `VehicleLink`: the ids, `send` (recorded here, in order), and for `run` a file
    to wait on (a pipe's read end) and the batches `receive` hands out, one per call."""

    def __init__(self) -> None:
        self.vehicle, self.us = VEHICLE, US
        self.sent: list[Message] = []
        self.told: list[Message] = []
        self.batches: list[list[Message | FromOther]] = []
        self.transport = SimpleNamespace(counters=SimpleNamespace(datagrams=0))
        self.codec = SimpleNamespace(signing=False)
        self.on_empty = lambda: None  # what to do once every batch is handed out
        self._read, self._write = os.pipe()

    def send(self, message: Message) -> bool:
        self.sent.append(message)
        return True

    def tell_ground_station(self, message: Message) -> bool:
        """Recorded with the rest; `told` keeps what went out as the vehicle's companion."""
        self.told.append(message)
        return self.send(message)

    def take(self, kind: type[Message] = Message) -> list[Message]:
        """What was sent since the last take, of this kind; the record starts afresh."""
        out = [m for m in self.sent if isinstance(m, kind)]
        self.sent = []
        return out

    def counters(self) -> dict[str, int]:
        return {"bad_frames": 0}

    def refused(self) -> Refused:
        return NOTHING_REFUSED

    def fileno(self) -> int:
        return self._read

    def readable(self) -> None:
        os.write(self._write, b"x")  # never read: `select` finds the link readable from now on

    def receive(self, now: float) -> tuple[list[Message | FromOther], list[Emit]]:
        if not self.batches:
            self.on_empty()
            return [], []
        return self.batches.pop(0), []

    def close(self) -> None:
        os.close(self._read)
        os.close(self._write)


def heartbeat(armed: bool = True, mode: int = MODE_MANUAL) -> Heartbeat:
    flags = MAV_MODE_FLAG_SAFETY_ARMED if armed else 0
    return Heartbeat(MAV_TYPE_SUBMARINE, MAV_AUTOPILOT_ARDUPILOTMEGA, flags, mode, 4)


def state(t: float) -> list[Message]:
    """The vehicle at vehicle time t: ATTITUDE, then the LOCAL_POSITION_NED that makes it a state."""
    ms = round(t * 1000)
    return [Attitude(ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), LocalPositionNed(ms, 0.0, 20.0, 1.0, 0.0, 0.0, 0.0)]


class Bench:
    """A loop, its recording link, its clock and its events, and the vehicle's side of the conversation."""

    def __init__(self, engage_on_arm: bool = False) -> None:
        self.clock, self.link = Clock(), RecordingLink()
        cfg = SupervisorConfig(255, False, PERIOD, STALE, 30.0, None, engage_on_arm=engage_on_arm)
        sup = Supervisor(cfg, self.clock.now)
        profile = load_profile("infante")
        pilot = Pilot(preset("default"), MissionSpec("paper-circle"), profile, 1, DEFAULT_FULL_SCALE)
        sup.preflight.mission_extent(mission_extent(pilot))  # as service/run.py's build does
        self.log = io.StringIO()
        self.events = EventLog(self.log)
        self.loop = ServiceLoop(
            self.link,  # type: ignore[arg-type]
            sup,
            pilot,
            StateIntake(Limits()),
            self.events,
            None,
            compensate_age=False,
            warm_up=False,
            clock=self.clock,
        )
        self.t = 10.0  # vehicle time of the next state

    @property
    def sup(self) -> Supervisor:
        return self.loop.sup

    def hear(self, msg: Message | FromOther) -> None:
        """One message in, the loop's clock where it is."""
        self.loop.handle(msg, self.clock.now, 0)

    def next_state(self) -> None:
        """A period later on both clocks, the vehicle's next state."""
        self.clock.now += PERIOD
        self.t += PERIOD
        for m in state(self.t):
            self.hear(m)

    def standby(self) -> None:
        """Found, its SYSID_MYGCS ours, its EKF good, its states streaming: waiting for the operator."""
        self.hear(heartbeat())
        self.hear(ParamValue("SYSID_MYGCS", 255.0, 9, 1, 0))
        self.hear(EkfStatusReport(GOOD_EKF))
        for _ in range(5):
            self.next_state()
        assert self.sup.phase is Phase.STANDBY

    def operator(self, intent: Intent, source: tuple[int, int] = GCS) -> None:
        self.hear(FromOther(source, command_for(intent, US)))

    def engaged(self) -> None:
        self.standby()
        self.operator(Intent.START)
        self.next_state()
        assert self.sup.phase is Phase.ENGAGED
        self.link.take()


@pytest.fixture
def bench() -> Iterator[Bench]:
    b = Bench()
    yield b
    b.link.close()


def test_the_vehicle_found_is_asked_for_its_ground_station_id_at_the_next_tick(bench: Bench) -> None:
    bench.hear(heartbeat())
    assert bench.sup.phase is Phase.CHECK_SYSID and bench.link.sent == []  # decided now, sent on the timer
    bench.loop.execute(bench.sup.tick(bench.clock.now), bench.clock.now)
    sent = bench.link.take()
    assert isinstance(sent[0], Heartbeat) and sent[0].type == MAV_TYPE_ONBOARD_CONTROLLER  # we are here
    requests = [m for m in sent if isinstance(m, ParamRequestRead)]
    assert "SYSID_MYGCS" in [r.param_id for r in requests]
    assert {(r.target_system, r.target_component) for r in requests} == {VEHICLE}


def test_states_before_the_operators_start_are_not_answered_at_all(bench: Bench) -> None:
    bench.standby()
    bench.link.take()
    for _ in range(40):
        bench.next_state()
    assert bench.link.sent == [] and bench.loop.stats.states == 45
    assert bench.loop.stats.manual_controls == 0 and len(bench.loop.stats.trace.t) == 0


def test_the_operators_start_is_acknowledged_to_its_sender_and_the_next_state_engages(bench: Bench) -> None:
    bench.standby()
    bench.link.take()
    bench.operator(Intent.START)
    (ack,) = bench.link.take(CommandAck)
    assert (ack.command, ack.result, (ack.target_system, ack.target_component)) == (
        MAV_CMD_MISSION_START,
        MAV_RESULT_ACCEPTED,
        GCS,
    )
    bench.next_state()
    assert bench.sup.phase is Phase.ENGAGED and bench.events.counts["guidance_engaged"] == 1


def test_engaged_each_state_is_answered_with_one_manual_control_from_the_controller(bench: Bench) -> None:
    bench.engaged()
    for k in range(1, 21):
        bench.next_state()
        sent = bench.link.take()
        assert [type(m) for m in sent] == [ManualControl], sent  # nothing but the command for it
        assert sent[0].target == VEHICLE[0]
        assert bench.loop.stats.manual_controls == k + 1 and bench.loop.stats.neutral_sent == 0
    trace = bench.loop.stats.trace
    assert len(trace.t) == 21 and len(bench.loop.stats.latency_us) == 21  # one row per command flown
    assert trace.t[-1] == pytest.approx(20 * PERIOD)  # mission time: from the engaging state


def test_a_state_received_longer_ago_than_the_stale_timeout_is_not_answered(bench: Bench) -> None:
    bench.engaged()
    bench.t += PERIOD
    received = bench.clock.now + PERIOD
    bench.clock.now = received + STALE + 0.01  # e.g. the process was paused after the read
    for m in state(bench.t):
        bench.loop.handle(m, received, 0)
    assert bench.link.sent == [] and bench.loop.stats.states_expired == 1


def test_when_states_stop_the_supervisor_holds_and_the_loop_sends_neutral(bench: Bench) -> None:
    bench.engaged()
    bench.clock.now += STALE + 0.01
    bench.loop.execute(bench.sup.tick(bench.clock.now), bench.clock.now)
    assert bench.sup.phase is Phase.HELD and bench.events.counts["state_stale"] == 1
    commands = bench.link.take(ManualControl)
    assert commands and all(is_neutral(c) and c.target == VEHICLE[0] for c in commands)
    assert bench.loop.stats.neutral_sent == len(commands)


def test_the_supervisors_actions_are_each_carried_out_on_the_link(bench: Bench) -> None:
    loop, now, link = bench.loop, bench.clock.now, bench.link
    loop.execute([Emit("info", "hello", "an event")], now)
    assert bench.events.counts["hello"] == 1 and "an event" in bench.log.getvalue() and link.sent == []
    long_text = "a message longer than one STATUSTEXT can carry, so it goes out in lines of its own"
    loop.execute([SendStatustext(6, long_text)], now)
    texts = link.take(Statustext)
    assert len(texts) > 1 and all(len(t.text) <= 50 for t in texts) and texts[0].text.startswith("auv-npc:")
    assert all(t.severity == 6 for t in texts) and link.told == texts  # as the vehicle's companion
    loop.execute([SendAck(MAV_CMD_MISSION_START, MAV_RESULT_DENIED, GCS)], now)
    (ack,) = link.take(CommandAck)
    assert (ack.command, ack.result, ack.target_system, ack.target_component) == (
        MAV_CMD_MISSION_START,
        MAV_RESULT_DENIED,
        *GCS,
    )
    loop.execute([SendHeartbeat(12.7, engaged=True)], now)
    (beat,) = link.take(Heartbeat)
    assert beat.type == MAV_TYPE_ONBOARD_CONTROLLER and beat.custom_mode == 12 and not beat.is_autopilot
    loop.execute([RequestParams(("FRAME_CONFIG", "SYSID_MYGCS"))], now)
    requests = link.take(ParamRequestRead)
    assert [(r.target_system, r.target_component, r.param_id) for r in requests] == [
        (*VEHICLE, "FRAME_CONFIG"),
        (*VEHICLE, "SYSID_MYGCS"),
    ]
    loop.execute([SendNeutral()], now)
    (neutral,) = link.take(ManualControl)
    assert is_neutral(neutral) and neutral.target == VEHICLE[0] and loop.stats.neutral_sent == 1
    assert link.sent == []


def test_a_command_is_sent_retried_and_its_answer_goes_back_to_the_supervisor(bench: Bench) -> None:
    loop, now = bench.loop, bench.clock.now
    loop.execute([SendCommand("origin", MAV_CMD_REQUEST_MESSAGE, (49.0,))], now)
    (first,) = bench.link.take(CommandLong)
    assert (first.target_system, first.target_component, first.command) == (*VEHICLE, MAV_CMD_REQUEST_MESSAGE)
    loop._commands_due(now + loop.sender.timeout + 0.01)  # no answer: asked again
    (again,) = bench.link.take(CommandLong)
    assert again.command == MAV_CMD_REQUEST_MESSAGE and again.confirmation == first.confirmation + 1
    bench.hear(CommandAck(MAV_CMD_REQUEST_MESSAGE, MAV_RESULT_DENIED, 0, 0, *US))
    assert bench.events.counts["command_refused"] == 1  # the supervisor was told, and said so
    loop._commands_due(now + 10.0)
    assert bench.link.take(CommandLong) == []  # answered: never sent again


def test_a_timesync_round_trip_gives_the_link_its_rtt(bench: Bench) -> None:
    bench.loop.execute([SendTimesync()], bench.clock.now)
    (request,) = bench.link.take(Timesync)
    assert request.tc1 == 0 and bench.loop.timesync.sent == 1
    bench.hear(Timesync(123_000_000_000, request.ts1))
    summary = bench.loop.link_summary()
    assert summary["rtt_s"] is not None and summary["rtt_s"] >= 0.0 and summary["clock_offset_s"] is not None


def test_fetching_the_mission_asks_the_vehicle_for_its_origin(bench: Bench) -> None:
    bench.loop.execute([FetchMission()], bench.clock.now)
    (request,) = bench.link.take(CommandLong)
    assert request.command == MAV_CMD_REQUEST_MESSAGE and request.param1 == 49.0  # GPS_GLOBAL_ORIGIN


def test_another_controllers_commands_on_the_link_keep_the_service_from_engaging(bench: Bench) -> None:
    bench.standby()
    other = (US[0], 192)  # another controller of our system: ArduSub takes its MANUAL_CONTROL too
    bench.hear(FromOther(other, ManualControl(1, 0, 0, 500, 0)))
    assert bench.events.counts["other_controller"] == 1
    bench.hear(FromOther((42, 1), ManualControl(1, 0, 0, 500, 0)))  # another system's: not through the gate
    bench.hear(FromOther((42, 1), Heartbeat(MAV_TYPE_ONBOARD_CONTROLLER, 8, 0, 5, 4)))
    assert bench.events.counts["other_controller"] == 1
    bench.link.take()
    bench.operator(Intent.START)
    (ack,) = bench.link.take(CommandAck)
    assert ack.result != MAV_RESULT_ACCEPTED and bench.sup.phase is Phase.STANDBY


def test_arduSubs_input_hold_texts_reach_the_supervisor_and_a_vehicle_restart_clears_the_hold(
    bench: Bench,
) -> None:
    bench.standby()
    bench.hear(Statustext(6, "#Input Hold Set"))
    assert bench.sup.input_hold and bench.events.counts["input_hold"] == 1
    bench.hear(Statustext(6, "#Input Hold Disabled"))
    assert not bench.sup.input_hold and bench.events.counts["input_hold_cleared"] == 1
    bench.hear(Statustext(6, "#Input Hold Set"))
    bench.t = 1.0  # the vehicle's clock went back: it restarted, and ArduSub holds nothing after a boot
    for _ in range(5):
        bench.next_state()
    assert not bench.sup.input_hold and bench.events.counts["input_hold_cleared"] == 2


def test_a_failure_while_answering_is_an_event_and_neutral_and_the_loop_goes_on(
    bench: Bench, monkeypatch: pytest.MonkeyPatch
) -> None:
    bench.engaged()

    def broken(*args: object, **kwargs: object) -> object:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(bench.loop.pilot, "fly", broken)
    bench.t += PERIOD
    bench.link.batches = [[*state(bench.t)]]
    bench.clock.now += PERIOD
    bench.loop._receive()
    assert bench.loop.stats.internal_errors == 1 and "ZeroDivisionError: a bug" in bench.log.getvalue()
    (command,) = bench.link.take(ManualControl)
    assert is_neutral(command)
    monkeypatch.undo()
    bench.next_state()
    assert [type(m) for m in bench.link.take()] == [ManualControl]  # the next state is flown again


def test_run_answers_what_the_link_brings_and_ends_on_a_stop(bench: Bench) -> None:
    bench.engaged()
    bench.link.readable()
    for _ in range(10):
        bench.t += PERIOD
        bench.link.batches.append(state(bench.t))

    def receive(now: float) -> tuple[list[Message | FromOther], list[Emit]]:
        bench.clock.now += PERIOD  # a period between reads, on the loop's clock
        return RecordingLink.receive(bench.link, now)

    bench.link.receive = receive  # type: ignore[method-assign]
    bench.link.on_empty = lambda: bench.loop.stop("SIGTERM")
    try:
        code = bench.loop.run()
    finally:
        gc.unfreeze()  # run() froze what there was, for its own process's life
    assert code == 0 and bench.events.counts["stop_requested"] == 1 and bench.sup.phase is Phase.DONE
    commands = bench.link.take(ManualControl)
    assert len(commands) == 10 and bench.loop.stats.states_expired == 0  # one command for each state


class RecordingTelemetry:
    def __init__(self) -> None:
        self.statuses: list[StatusRecord | PathRecord] = []

    def publish_step(self, *_: object) -> None:
        pass

    def publish_status(self, record: StatusRecord | PathRecord) -> None:
        self.statuses.append(record)

    def close(self) -> None:
        pass


def test_the_status_says_where_the_vehicle_is_and_what_the_service_does(bench: Bench) -> None:
    before = bench.loop.status(bench.clock.now)
    assert (before.phase, before.armed, before.position, before.leg) == ("wait_vehicle", None, None, None)
    bench.engaged()
    for _ in range(3):
        bench.next_state()
    s = bench.loop.status(bench.clock.now)
    assert (s.phase, s.engaged, s.armed, s.mode) == ("engaged", True, True, "MANUAL")
    assert s.why == "flying the mission"
    assert s.position == (0.0, 20.0) and s.depth_m == 1.0 and s.signing is False  # the states' z
    assert s.heartbeat_age_s is not None and s.state_age_s == 0.0


def test_run_publishes_the_status_on_its_own_clock_whatever_the_states_do(bench: Bench) -> None:
    telemetry = RecordingTelemetry()
    bench.loop.telemetry = telemetry
    bench.standby()
    bench.link.readable()
    for _ in range(20):  # empty reads: no state comes, a second of the loop's clock goes by
        bench.link.batches.append([])

    def receive(now: float) -> tuple[list[Message | FromOther], list[Emit]]:
        bench.clock.now += PERIOD
        return RecordingLink.receive(bench.link, now)

    bench.link.receive = receive  # type: ignore[method-assign]
    bench.link.on_empty = lambda: bench.loop.stop("SIGTERM")
    try:
        assert bench.loop.run() == 0
    finally:
        gc.unfreeze()
    paths = [s for s in telemetry.statuses if isinstance(s, PathRecord)]
    telemetry.statuses = [s for s in telemetry.statuses if isinstance(s, StatusRecord)]
    ages = [s.state_age_s for s in telemetry.statuses]
    assert 4 <= len(ages) <= 6  # every STATUS_EVERY_S (0.2 s) of the second
    assert ages == sorted(ages) and ages[-1] > 0.8  # states stopped: the age grows, and is said
    assert {s.phase for s in telemetry.statuses} == {"standby"}
    # the path, once the mission is laid out, with the first status (then every PATH_EVERY of them)
    assert len(paths) == 1 and len(paths[0].points) == 300
