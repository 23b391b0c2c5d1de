"""The SITL's two clocks: realtime (wall clock x speedup) and lockstep (each state waits for its answer).

Functions of the server, which holds the state they step; kept apart from it so that each reads whole.
A lockstep clock held by a peer that is not there says so (`WaitWatch`): a silent wait looks like a hang.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

from auv_npc.protocol.connection import parse_connection

if TYPE_CHECKING:
    from auv_npc.sitl.server import SitlServer

PHYSICS_STEP_S = 0.01
WAIT_FIRST_NOTICE_S = 3.0  # wall time held before the first "waiting" line: well inside 5 s of the banner
WAIT_NOTICE_EVERY_S = 5.0


class WaitWatch:
    """What a lockstep clock is held by, and when to say so: pure, the caller passes the wall time.

    Two waits hold simulated time: for a ground station to ask for the state streams (before it, nothing
    moves), and for the MANUAL_CONTROL answering a state. The first is told apart by whether anything at
    all has come (nobody there, or a peer that stopped before asking); the second lasts from the first
    unanswered wait after the last MANUAL_CONTROL, so that a deadline missed now and then, or a wait after
    the vehicle was disarmed for a while, is not taken for a service that stopped answering.
    """

    def __init__(self, mavlink: str) -> None:
        self.hint = _serve_hint(mavlink)
        self.heard: float | None = None  # wall time of the last datagram from a ground station
        self.since: float | None = None  # start of the present wait
        self.kind: str | None = None  # "streams" or "answer": what the present wait is for
        self.next_notice = math.inf

    def on_datagram(self, now: float) -> None:
        self.heard = now

    def on_answer(self) -> None:
        if self.kind == "answer":
            self._end()

    def on_streams(self) -> None:
        if self.kind == "streams":
            self._end()

    def no_streams(self, now: float, sim_t: float) -> str | None:
        """Called while no state stream is asked for: the line to log now, if one is due."""
        if not self._waiting("streams", now):
            return None
        held = f"sim time held at {sim_t:.2f} s"
        if self.heard is None:
            return (
                f"lockstep: waiting for the service: nothing has come from a ground station in "
                f"{now - self.since:.1f} s of wall time ({held}); {self.hint}"
            )
        return (
            f"lockstep: waiting for the service: a ground station was heard {now - self.heard:.1f} s ago but "
            f"has not asked for the state streams in {now - self.since:.1f} s of wall time ({held}); "
            "is it an `auv-npc serve` still starting, or one that stopped?"
        )

    def no_answer(self, now: float, sim_t: float, missed: int) -> str | None:
        """Called while a state's answer is awaited: the line to log now, if one is due."""
        if not self._waiting("answer", now):
            return None
        heard = "nothing since" if self.heard is None else f"last datagram {now - self.heard:.1f} s ago"
        return (
            f"lockstep: waiting for the service: no MANUAL_CONTROL for {now - self.since:.1f} s of wall time "
            f"(sim time held at {sim_t:.2f} s, {missed} deadlines missed, {heard}); the service stopped "
            f"answering: is it still running? {self.hint}"
        )

    def _waiting(self, kind: str, now: float) -> bool:
        if self.kind != kind:
            self.kind, self.since = kind, now
            self.next_notice = self.since + WAIT_FIRST_NOTICE_S
        if now < self.next_notice:
            return False
        self.next_notice = now + WAIT_NOTICE_EVERY_S
        return True

    def _end(self) -> None:
        self.kind, self.since, self.next_notice = None, None, math.inf


def _serve_hint(mavlink: str) -> str:
    """Where a service must be to answer this SITL: the other end of its connection string."""
    end = parse_connection(mavlink)
    if end.kind == "udpout":
        return f"is `auv-npc serve` listening on udpin:{end.host}:{end.port} (or udpin:0.0.0.0:{end.port})?"
    if end.kind == "udpin":
        return f"is `auv-npc serve` sending to this host's port {end.port} (udpout:HOST:{end.port})?"
    return f"is `auv-npc serve` connected to {end}?"


def run_lockstep(s: SitlServer) -> None:
    """Publish the state for each step, and before simulating past the instant a command would act, wait
    for the command that answers it (or a wall-clock deadline, counted as a miss).

    A command answering the state delivered at t acts at t + d, so the vehicle may simulate up to the
    lookahead L = min(d, FS_PILOT_TIMEOUT / 2) ahead of the answers it still awaits while the peer
    computes: the trajectory is bit for bit that of waiting after every state (L = 0), at up to twice the
    speed on two cores. Simulated time does not move until the peer has asked for a state stream.
    """
    while not s.done():
        s.heartbeat_if_due()
        tick = s.streams.state_interval()
        if tick is None:
            s.receive(0.05)
            s.flush_events()
            s.say_waiting(s.wait_watch.no_streams(time.monotonic(), s.t))
            continue
        s.wait_watch.on_streams()
        if s.clock_started is None:
            s.clock_started = time.monotonic()
        s.emit_streams()
        s.deliver()
        s.receive(0.0)
        await_answers(s, s.t + tick)
        for _ in range(max(1, round(tick / PHYSICS_STEP_S))):
            s.physics_step()
    _final_tick(s)


def _lookahead(s: SitlServer) -> float:
    return min(s.uplink.config.uplink_delay, 0.5 * s.sub.params["FS_PILOT_TIMEOUT"])


def await_answers(s: SitlServer, until: float) -> None:
    """Block until every answer that could act before `until` has arrived (or its deadline passed)."""
    lookahead = _lookahead(s)
    while s.awaiting and s.awaiting[0] + lookahead < until - 1e-9 and not s.stopping:
        deadline = time.monotonic() + s.config.lockstep_deadline
        pending = len(s.awaiting)
        while len(s.awaiting) == pending and not s.stopping:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                s.missed_deadlines += 1
                s.awaiting.popleft()
                break
            s.receive(min(remaining, WAIT_FIRST_NOTICE_S))
            if len(s.awaiting) == pending:  # still unanswered: a wait that may need saying
                s.say_waiting(s.wait_watch.no_answer(time.monotonic(), s.t, s.missed_deadlines))


def run_realtime(s: SitlServer) -> None:
    """Step at wall-clock rate times the speedup; commands act d of simulated time after they arrive."""
    wall0, speedup = time.monotonic(), s.config.speedup
    s.clock_started = wall0
    while not s.done():
        s.heartbeat_if_due()
        target = (time.monotonic() - wall0) * speedup
        while s.t + PHYSICS_STEP_S <= target + 1e-9 and not s.done():
            s.emit_streams()
            s.deliver()
            s.physics_step()
        s.deliver()
        wait = (s.t + PHYSICS_STEP_S - (time.monotonic() - wall0) * speedup) / speedup
        s.receive(max(wait, 0.0005))
    _final_tick(s)


def _final_tick(s: SitlServer) -> None:
    """At the end of the mission the last state is published and every answer awaited, as before."""
    if s.stopping:
        return
    s.emit_streams()
    s.deliver()
    if s.config.clock == "lockstep":
        await_answers(s, math.inf)
    else:
        s.receive(0.05)
