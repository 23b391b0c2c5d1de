"""When guidance may take the vehicle, and how an operator's command is answered. Pure.

Arming is not consent: with `--engage command` (the default) guidance engages only after an operator's start
(operator_commands.py), and a start is accepted only when the service could fly at once: the vehicle armed in
a flight mode, fresh state, no other controller on the link, every preflight check passed. A refusal says
why, to the operator's ground station (a STATUSTEXT) and in the events. `--engage on-arm` (CI, the SITL)
starts by itself whenever it is waiting, as it always did: its preflight is reported in the events but
not waited for, so that a lockstep run engages on the same state every time (CI's figures stay exact).
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.ids import MAV_RESULT_ACCEPTED, MAV_RESULT_DENIED, MAV_RESULT_TEMPORARILY_REJECTED
from auv_npc.service.supervisor.operator_commands import Intent
from auv_npc.service.supervisor.phases import FLYING, RUNNING, Phase

STATUSTEXT_CHARS = 50  # MAVLink 1's STATUSTEXT field: what every ground station shows whole


@dataclass(frozen=True)
class Conditions:
    """What the engagement decision looks at, as the supervisor sees it now."""

    phase: Phase
    flyable: bool  # armed in a flight mode
    fresh: bool  # a state came within the stale timeout
    blocking: str | None  # another controller on the link (service/supervisor/peers.py)
    preflight: tuple[str, ...]  # the failed checks, one line each
    flight_modes: str  # e.g. "MANUAL", for the messages


@dataclass(frozen=True)
class Reply:
    result: int  # MAV_RESULT_*
    event: str  # what the transition is (phases.TRANSITIONS), or "" for none
    message: str  # for the operator: what happened, or why not


def reply(intent: Intent, c: Conditions) -> Reply:
    """The reply to an operator's start, stop or resume (actions.Answer is what a state is answered with)."""
    if intent is Intent.STOP:
        if c.phase in FLYING or c.phase is Phase.READY:
            return Reply(MAV_RESULT_ACCEPTED, "release", "stopped by the operator: neutral, disengaged")
        return Reply(MAV_RESULT_ACCEPTED, "", "not engaged: nothing to stop")
    if c.phase in FLYING or c.phase is Phase.READY:
        return Reply(MAV_RESULT_ACCEPTED, "", "already started")
    problem = refusal(c)
    if problem is not None:
        temporary = c.phase not in RUNNING or not c.fresh or bool(c.preflight)
        return Reply(MAV_RESULT_TEMPORARILY_REJECTED if temporary else MAV_RESULT_DENIED, "", problem)
    return Reply(MAV_RESULT_ACCEPTED, "start", f"{intent.value} accepted: engaging")


def refusal(c: Conditions) -> str | None:
    """Why guidance may not start now (None: it may)."""
    if c.phase not in RUNNING:
        return f"still starting up ({c.phase.value}): try again in a moment"
    if not c.flyable:
        return f"the vehicle is not armed in {c.flight_modes}: arm it in {c.flight_modes}, then start"
    if c.blocking is not None:
        return c.blocking
    if not c.fresh:
        return "no fresh state from the vehicle: is it streaming LOCAL_POSITION_NED and ATTITUDE?"
    if c.preflight:
        return "preflight: " + "; ".join(c.preflight)
    return None


def may_engage(c: Conditions) -> bool:
    """In READY: engage on this (fresh) state?"""
    return c.phase is Phase.READY and c.flyable and c.blocking is None and not c.preflight


def statustext(text: str, most: int = 4) -> tuple[str, ...]:
    """A message in lines a ground station shows whole (50 characters), our name in front so the ground
    station's log says whose; at most `most` lines, the last cut short."""
    lines: list[str] = []
    line = "auv-npc:"
    for word in text.split():
        if len(line) + 1 + len(word) > STATUSTEXT_CHARS:
            lines.append(line)
            line = ".."
        line = f"{line} {word}"[:STATUSTEXT_CHARS]
    lines.append(line)
    if len(lines) > most:
        lines = [*lines[: most - 1], lines[most - 1][: STATUSTEXT_CHARS - 1] + "~"]
    return tuple(lines)
