"""After a pause, only the newest state of what was waiting is answered. Pure.

A service frozen for a second (SIGSTOP, a swapped-out page, a stalled VM) finds the states of that second
queued in its socket. Answering each in turn would send a burst of commands for a vehicle that has moved on
since: the newest state is the only one worth a command. A pause is what the loop saw (it woke later than it
asked to by more than the stale timeout) or what the batch shows (its states span more vehicle time than the
stale timeout). Without one, nothing is dropped: in lockstep the states of a batch are each awaited.
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.messages import Attitude, LocalPositionNed, Message, Odometry
from auv_npc.protocol.state import time_of
from auv_npc.service.phases import Emit


@dataclass(frozen=True, slots=True)
class Batch:
    messages: list[Message]  # what to handle, in the order it came
    skipped: int = 0  # states dropped: superseded by a newer one of the same batch, after a pause
    pause_s: float = 0.0  # how long the pause was (0: none), as the loop or the batch measured it


def _is_trigger(msg: Message) -> bool:
    """A message that completes a state (StateAssembler's trigger)."""
    return isinstance(msg, LocalPositionNed | Odometry)


def newest_state_only(messages: list[Message], late_s: float, stale_timeout: float) -> Batch:
    """The batch to handle. `late_s`: how much later than it asked to the loop woke for it (<= 0: on time).

    After a pause every state but the last to complete is dropped with the ATTITUDEs it would have been
    paired with; the ATTITUDE before the last trigger is kept (the assembler pairs the trigger with it), and
    so is everything that is not a state (HEARTBEATs, ACKs, parameters) and whatever follows the last trigger.
    """
    triggers = [i for i, m in enumerate(messages) if _is_trigger(m)]
    if len(triggers) < 2:
        return Batch(messages, 0, max(late_s, 0.0) if late_s > stale_timeout else 0.0)
    first, last = time_of(messages[triggers[0]]), time_of(messages[triggers[-1]])
    assert first is not None and last is not None
    span = max(last - first, 0.0)  # the vehicle clock going back (a reboot) shows no pause
    pause = max(late_s, span)
    if pause <= stale_timeout:
        return Batch(messages)
    newest = triggers[-1]
    pairing = max((i for i in range(newest) if isinstance(messages[i], Attitude)), default=None)
    kept = [
        m
        for i, m in enumerate(messages)
        if i >= newest or i == pairing or not isinstance(m, Attitude | LocalPositionNed | Odometry)
    ]
    return Batch(kept, len(triggers) - 1, pause)


def pause_notice(batch: Batch) -> Emit:
    text = (
        f"the loop was held up {batch.pause_s:.2f} s: {batch.skipped} states that waited meanwhile skipped, "
        "only the newest handled"
    )
    return Emit(
        "warn",
        "loop_paused",
        text,
        fields={"pause_s": round(batch.pause_s, 3), "states_skipped": batch.skipped},
    )
