"""The SITL vehicle behind a MAVLink endpoint that behaves like ArduSub, in realtime or lockstep.

Imperative shell around pure parts: dynamics (`sitl.dynamics`), ArduSub's rules (`sitl.ardusub`), its
answers to a ground station (`sitl.gcs`), its streams (`sitl.streams`), what it reports (`sitl.reports`) and
the link model (`sitl.link`). Simulated time is the vehicle's clock: time_boot_ms in every message it sends.
"""

from __future__ import annotations

import json
import logging
import math
import random
import select
import signal
import time
from collections import Counter, deque

import numpy as np

from auv_npc.protocol.codec import Codec, Frame
from auv_npc.protocol.connection import parse_connection
from auv_npc.protocol.ids import VEHICLE_COMPID
from auv_npc.protocol.messages import (
    CommandLong,
    ManualControl,
    Message,
    RequestDataStream,
    SetupSigning,
    Statustext,
)
from auv_npc.protocol.signing import load_key
from auv_npc.protocol.transport import Transport
from auv_npc.sitl import reports
from auv_npc.sitl.ardusub import text_severity
from auv_npc.sitl.boot import boot_vehicle
from auv_npc.sitl.clocks import PHYSICS_STEP_S, WaitWatch, run_lockstep, run_realtime
from auv_npc.sitl.dynamics import PlantState, initial_state
from auv_npc.sitl.faults import FaultPlan, parse_injection
from auv_npc.sitl.gcs import GroundStationHandler
from auv_npc.sitl.heave import HeaveState, heave_state
from auv_npc.sitl.home import Home, answer_command
from auv_npc.sitl.link import Downlink, Uplink, link_from_params
from auv_npc.sitl.mission_current import CurrentItem
from auv_npc.sitl.mission_store import MissionStore
from auv_npc.sitl.navigation import NavigationSchedule
from auv_npc.sitl.operator import ModeLog, ScriptedOperator
from auv_npc.sitl.plant import step
from auv_npc.sitl.rigid_body import LEVEL, estimated_velocity
from auv_npc.sitl.run_report import sitl_report
from auv_npc.sitl.sensor_noise import SensorNoise
from auv_npc.sitl.settings import SitlConfig
from auv_npc.sitl.streams import MISSION_CURRENT, STATE_BUNDLE, Streams
from auv_npc.sitl.water import WATER_PERIOD_S, WaterSchedule

log = logging.getLogger("auv_npc.sitl")

REST = (0.0, 0.0, 0.0, 0.0)  # no thrust on any axis


class SitlServer:
    def __init__(self, config: SitlConfig) -> None:
        self.config = config
        self.plant = config.plant.plant()
        self.sub = boot_vehicle(config)
        self._rng = random.Random(config.seed)
        self.downlink = Downlink(config.link, self._rng)
        self.uplink = Uplink(config.link, self._rng)
        self._apply_link_params()
        self.streams = Streams(PHYSICS_STEP_S)
        self.vehicle = config.plant.vehicle()
        self.gcs = GroundStationHandler(self.sub, self.streams, self.vehicle.manual_control, self.plant.chain)
        key = load_key(config.signing_key_file) if config.signing_key_file is not None else None
        self.codec = Codec(self.sub.sysid, VEHICLE_COMPID, key, clock=time.time)
        self.transport = Transport(parse_connection(config.mavlink), self.codec)
        self.water = WaterSchedule(self.plant.env, config.plant.water_model(config.seed))
        self.navigation = NavigationSchedule(
            config.plant.navigation_model(config.seed), config.start, WATER_PERIOD_S
        )
        self.faults = FaultPlan(tuple(parse_injection(i) for i in config.inject))
        self.noise = SensorNoise.from_values(config.plant.noise) if config.plant.noise else SensorNoise()
        self._noise_rng = np.random.default_rng(config.seed)  # the offline loop's noise stream, seed for seed
        self.pilot = ScriptedOperator(config.takeover, config.takeover_gain)
        self.truth: list[tuple[float, ...]] = []  # t, north, east, psi, depth, roll, pitch
        self.home = Home(config.home[0], config.home[1], 0.0)
        self.missions = MissionStore(self.home, self.sub.sysid, VEHICLE_COMPID)
        self.current_item = CurrentItem()
        self.modes = ModeLog()
        self._stopped_at = -math.inf
        self.state: PlantState = initial_state(*config.start)
        self.heave: HeaveState = heave_state(config.depth)
        self.tilt = LEVEL  # roll, pitch, p, q: level for a planar hull
        self.t = 0.0
        self.missed_deadlines = 0
        self.received: Counter[str] = Counter()
        self.manual_control_by_mode: Counter[int] = Counter()
        self.awaiting: deque[float] = deque()  # lockstep: delivery instants of states not yet answered
        self.superseded: deque[float] = deque()  # lockstep: those still unanswered when thrust was stopped
        self._last_state_delivered = -math.inf
        self._last_heartbeat_wall = -math.inf
        self.stopping = False
        self.clock_started: float | None = None  # wall time when simulated time began to move
        self.wait_watch = WaitWatch(config.mavlink)

    def _apply_link_params(self) -> None:
        """SIM_* parameters into the link model, keeping what is in flight and the counters."""
        self.downlink.config = self.uplink.config = link_from_params(self.sub.params)

    # ---- sending -------------------------------------------------------------------------------------------
    def deliver(self) -> None:
        """Send the bundles due now; in lockstep, note each new state the peer will answer."""
        for bundle in self.downlink.due(self.t):
            for payload in bundle.payloads:
                self.transport.send_bytes(payload)
            if bundle.is_state and bundle.sent_at > self._last_state_delivered:
                # The peer answers each newer state once (duplicates and older ones it drops), and only while
                # it may command the vehicle: armed in MANUAL. Its answer is stamped with this instant.
                self._last_state_delivered = bundle.sent_at
                if self.config.clock == "lockstep" and self.sub.armed and self.sub.in_manual:
                    self.awaiting.append(self.t)

    def _message(self, msg_id: int) -> list[Message]:
        if msg_id == MISSION_CURRENT:
            return [self.current_item.report(self.missions.count)]
        now = (self.t, self.state, self.heave, self.plant.env)
        seen = {
            "current": self.water.current,
            "navigated": self.navigation.reported,
            "fix": self.navigation.last_fix,
            "tilt": self.tilt,
        }
        return reports.stream_message(msg_id, *now, self.config, self.sub, **seen)

    def emit_streams(self) -> None:
        due = self.streams.due(self.t)
        if due:
            truth = [m for msg_id in due for m in self._message(msg_id)]
            messages = self.faults.apply(self.t, self.noise.report(self._noise_rng, truth))
            if self.faults.just_rebooted:
                self.sub.restart_joystick()
            payloads = [self.codec.encode(m) for m in messages]
            is_state = set(due) >= STATE_BUNDLE and self.config.has_position
            self.downlink.push(self.t, payloads, is_state=is_state)
            if is_state:  # the truth behind each report: what a noisy run is scored on
                self.truth.append((self.t, *self.state[:3], self.heave[0], *self.tilt[:2]))
        self.flush_events()

    def flush_events(self) -> None:
        for text in self.sub.events:
            self.transport.send(Statustext(text_severity(text), text[:50]))
            log.info("vehicle: %s at t=%.2f s", text, self.t)
            self.transport.send(reports.heartbeat(self.sub))  # arming, failsafe changes are seen at once
        self.sub.events.clear()

    def heartbeat_if_due(self) -> None:
        """Wall-clock duties: HEARTBEAT at 1 Hz, and the mission protocol's re-requests and timeouts (which
        run on wall time: in lockstep simulated time stands still until a peer asks for the state)."""
        now = time.monotonic()
        for out in self.missions.tick(now):
            self.transport.send(out)
        for text in self.missions.events:
            log.info("mission: %s", text)
        self.missions.events.clear()
        if now - self._last_heartbeat_wall >= self.streams.heartbeat_interval():
            self._last_heartbeat_wall = now
            self.transport.send(reports.heartbeat(self.sub))

    # ---- receiving -----------------------------------------------------------------------------------------
    def _handle(self, frame: Frame) -> None:
        msg = frame.message
        self.received[frame.msg_name] += 1
        if msg is None:
            return
        if isinstance(msg, ManualControl):
            self.wait_watch.on_answer()
            # In lockstep the answer to a state counts from the instant that state was delivered.
            stamp = self._answered_state_stamp()
            self.manual_control_by_mode[self.modes.at(stamp, self.sub.mode)] += 1  # its state's mode
            if stamp <= self._stopped_at + 1e-9:
                self.sub.ignored["superseded"] += 1  # answers a state from before the thrust was stopped
                return
            before = (self.sub.armed, self.sub.mode)
            wrench = self.gcs.manual_control(msg, frame.src_system, stamp)
            if wrench is not None:
                self.uplink.receive(stamp, wrench)
            if (self.sub.armed, self.sub.mode) != before:  # a joystick button: told at once, as a command is
                self.transport.send(reports.heartbeat(self.sub))
                if wrench is None:
                    self._stop_thrust()  # disarmed, or out of MANUAL: the pilot has the vehicle
            return
        src = (frame.src_system, frame.src_component)
        if self.missions.wants(msg):
            for out in self.missions.handle(msg, src, time.monotonic()):
                self.transport.send(out)
            return
        if isinstance(msg, CommandLong) and msg.target_system in (0, self.sub.sysid):
            replies = answer_command(msg, src, self.home, self.t) or self.current_item.answer(
                msg, src, self.missions.count
            )
            if replies is not None:  # home or the local origin asked for
                for out in replies:
                    self.transport.send(out)
                return
        mode_before = self.sub.mode
        reply = self.gcs.handle(msg, src, self.t)
        if isinstance(msg, RequestDataStream):
            asked = (frame.src_system, msg.req_stream_id, msg.req_message_rate)
            log.info("streams set by REQUEST_DATA_STREAM from %d: group %d at %d Hz", *asked)
        for out in reply.messages:
            self.transport.send(out)
        for msg_id in reply.send_now:
            for out in self._message(msg_id):
                self.transport.send(out)
        if reply.stop_thrust or (self.sub.mode != mode_before and not self.sub.in_manual):
            self._stop_thrust()  # disarmed, or the pilot took over with sticks at rest
        if reply.heartbeat:
            self.transport.send(reports.heartbeat(self.sub))
        if reply.link_params:
            self._apply_link_params()
        if isinstance(msg, SetupSigning):
            self.codec.set_key(reply.signing_key)
            log.info("signing %s by SETUP_SIGNING", "set up" if reply.signing_key else "turned off")

    def _stop_thrust(self) -> None:
        """Disarm, failsafe or the pilot taking over: thrust stops now and what was in flight is forgotten,
        including answers still on their way to states sent before now (pipelined lockstep)."""
        self.uplink.override(REST)
        self._stopped_at = self.t
        self.superseded.extend(self.awaiting)  # their answers will be superseded: nothing to wait for
        self.awaiting.clear()

    def _answered_state_stamp(self) -> float:
        """The delivery instant of the state a MANUAL_CONTROL answers: answers come in order, those to states
        sent before thrust was stopped first; one that answers no state (a neutral burst) counts from now."""
        if self.superseded:
            return self.superseded.popleft()
        return self.awaiting.popleft() if self.awaiting else self.t

    def receive(self, timeout: float) -> None:
        """Handle what has arrived, waiting up to `timeout` wall seconds for the first datagram."""
        if timeout > 0:
            ready, _, _ = select.select([self.transport], [], [], timeout)
            if not ready:
                return
        now = time.monotonic()
        for frame in self.transport.receive(now):
            self.wait_watch.on_datagram(now)
            self._handle(frame)
            self.modes.note(self.t, self.sub.mode)
        if self.sub.events:
            self.flush_events()

    def say_waiting(self, line: str | None) -> None:
        if line is not None:
            log.warning("%s", line)

    # ---- simulated time ------------------------------------------------------------------------------------
    def physics_step(self) -> None:
        if self.pilot.act(self.t, self.sub):
            self._stop_thrust()  # the pilot has the vehicle, sticks at rest
        self.modes.note(self.t, self.sub.mode)
        if self.sub.check_failsafe(self.t):
            self._stop_thrust()
        command = self.uplink.advance(self.t) if self.sub.armed else REST
        current = self.water.advance(self.t)
        seen = estimated_velocity(self.plant.env, self.state, self.heave, self.tilt, current)[0]
        self.navigation.advance(self.t, self.state[:3], seen)
        self.state, self.heave, self.tilt = step(
            self.plant, self.state, self.heave, command, PHYSICS_STEP_S, current, self.tilt
        )
        self.t = round(self.t + PHYSICS_STEP_S, 9)

    def done(self) -> bool:
        return self.stopping or (self.config.duration is not None and self.t >= self.config.duration - 1e-9)

    def stop(self, *_: object) -> None:
        self.stopping = True

    def run(self) -> dict[str, object]:
        wall0 = time.monotonic()
        self.transport.open()
        signal.signal(signal.SIGINT, self.stop)
        signal.signal(signal.SIGTERM, self.stop)
        log.info(
            "SITL %s on %s, d = %.3f s",
            self.config.clock,
            self.config.mavlink,
            self.uplink.config.uplink_delay,
        )
        try:
            if self.config.clock == "lockstep":
                run_lockstep(self)
            else:
                run_realtime(self)
        finally:
            report = sitl_report(self, time.monotonic() - wall0)
            if self.config.out is not None:
                self.config.out.mkdir(parents=True, exist_ok=True)
                (self.config.out / "sitl.json").write_text(json.dumps(report, indent=2) + "\n")
                np.save(self.config.out / "truth.npy", np.asarray(self.truth, dtype=float).reshape(-1, 7))
            self.transport.close()
        return report
