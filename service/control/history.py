"""The delay buffer: commands already sent, and when each starts acting on the vehicle."""

from __future__ import annotations

import bisect
import math

Command = tuple[float, float, float]
NEUTRAL: Command = (0.0, 0.0, 0.0)
_EPS = 1e-9


class CommandHistory:
    """Sent commands, each held from `t_sent + d` until the next one acts (zero before the first)."""

    def __init__(self, delay: float) -> None:
        self._delay = delay
        self._active_from: list[float] = []
        self._commands: list[Command] = []

    def record(self, t_sent: float, command: Command) -> None:
        t_active = t_sent + self._delay
        if self._active_from and t_active <= self._active_from[-1] + _EPS:
            # A later command for the same instant replaces the earlier one.
            self._active_from[-1], self._commands[-1] = t_active, command
            return
        self._active_from.append(t_active)
        self._commands.append(command)

    def active_at(self, t: float) -> Command:
        i = bisect.bisect_right(self._active_from, t + _EPS) - 1
        return self._commands[i] if i >= 0 else NEUTRAL

    def forget_before(self, t: float) -> None:
        """Drop commands superseded before t; the one acting at t is kept."""
        i = bisect.bisect_right(self._active_from, t + _EPS) - 1
        if i > 0:
            del self._active_from[:i]
            del self._commands[:i]

    def segments(self, start: float, end: float, max_step: float) -> tuple[list[Command], list[float]]:
        """The held commands over [start, end) split where a command changes and into pieces <= max_step."""
        commands: list[Command] = []
        durations: list[float] = []
        active_from, sent = self._active_from, self._commands
        n = len(active_from)
        i = bisect.bisect_right(active_from, start + _EPS) - 1
        t = start
        limit = max_step + _EPS
        while t < end - _EPS:
            seg_end = active_from[i + 1] if i + 1 < n and active_from[i + 1] < end else end
            command = sent[i] if i >= 0 else NEUTRAL
            span = seg_end - t
            if span <= limit:  # the usual case: one command per control period
                commands.append(command)
                durations.append(span)
            else:
                pieces = math.ceil(span / max_step - _EPS)
                commands.extend([command] * pieces)
                durations.extend([span / pieces] * pieces)
            t = seg_end
            i += 1
        return commands, durations

    def __len__(self) -> int:
        return len(self._commands)
