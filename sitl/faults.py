"""Faults the simulated vehicle can be told to commit, at given simulated times, to see what a peer does.

`KIND@T` (T in s of simulated time), each acting on the first state report at or after T:
- `spike`: x = 1e30 in one state; `jump`: the position 100 m off for one state; `speed`: 40 m/s in one state;
- `future`: one state stamped 1000 s ahead; `reboot`: the autopilot's clock restarts at 0 from T on (the
  vehicle stays armed, as after a watchdog reset of the flight controller's clock).
Pure: state messages in, state messages out.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from auv_npc.protocol.messages import Attitude, LocalPositionNed, Message

KINDS = ("spike", "jump", "speed", "future", "reboot")


@dataclass(frozen=True)
class Injection:
    kind: str
    at: float


def parse_injection(text: str) -> Injection:
    kind, sep, at = text.partition("@")
    if not sep or kind not in KINDS:
        raise ValueError(f"fault {text!r}: expected KIND@SECONDS with KIND one of {', '.join(KINDS)}")
    try:
        t = float(at)
    except ValueError:
        raise ValueError(f"fault {text!r}: {at!r} is not a time in seconds") from None
    if not (t >= 0 and math.isfinite(t)):  # before the start is a typo (it would fire at once); inf/nan never
        raise ValueError(f"fault {text!r}: the time must be >= 0 s and finite")
    return Injection(kind, t)


def injection_problem(items: tuple[str, ...]) -> str | None:
    for item in items:
        try:
            parse_injection(item)
        except ValueError as exc:
            return str(exc)
    return None


class FaultPlan:
    def __init__(self, injections: tuple[Injection, ...]) -> None:
        self._pending = sorted(injections, key=lambda i: i.at)
        self._reboot_at: float | None = None
        self.just_rebooted = False  # the last apply restarted the autopilot
        self.done: list[Injection] = []

    def apply(self, t: float, messages: list[Message]) -> list[Message]:
        """The state messages of one instant as the faulty vehicle sends them."""
        once = [i for i in self._pending if i.at <= t + 1e-9]
        for i in once:
            self._pending.remove(i)
            self.done.append(i)
            if i.kind == "reboot":
                self._reboot_at = t
        self.just_rebooted = any(i.kind == "reboot" for i in once)
        kinds = {i.kind for i in once if i.kind != "reboot"}
        if not kinds and self._reboot_at is None:
            return messages  # the common case, every step of a run without faults: nothing to rewrite
        return [self._fault(m, t, kinds) for m in messages]

    def _fault(self, m: Message, t: float, kinds: set[str]) -> Message:
        if not isinstance(m, Attitude | LocalPositionNed):
            return m
        ms = m.time_boot_ms
        if self._reboot_at is not None:
            ms = round((t - self._reboot_at) * 1000.0)
        if "future" in kinds:
            ms += 1_000_000
        m = dataclasses.replace(m, time_boot_ms=ms)
        if isinstance(m, LocalPositionNed):
            if "spike" in kinds:
                m = dataclasses.replace(m, x=1e30)
            if "jump" in kinds:
                m = dataclasses.replace(m, x=m.x + 100.0)
            if "speed" in kinds:
                m = dataclasses.replace(m, vx=40.0)
        return m
