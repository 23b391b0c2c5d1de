"""Events: failsafes, mode and arming changes, errors. One line each on stderr, and to any telemetry sink."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import TextIO

LEVELS = ("debug", "info", "warn", "error")


@dataclass(frozen=True)
class Event:
    wall_time: float
    vehicle_time: float | None
    level: str
    name: str
    message: str
    fields: dict[str, object] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


class EventLog:
    def __init__(self, stream: TextIO | None = None, min_level: str = "info") -> None:
        self._stream = stream if stream is not None else sys.stderr
        self._min = LEVELS.index(min_level)
        self._sinks: list[Callable[[Event], None]] = []
        self.counts: dict[str, int] = {}

    def add_sink(self, sink: Callable[[Event], None]) -> None:
        self._sinks.append(sink)

    def emit(
        self, level: str, name: str, message: str, vehicle_time: float | None = None, **fields: object
    ) -> Event:
        event = Event(time.time(), vehicle_time, level, name, message, fields)
        self.counts[name] = self.counts.get(name, 0) + 1
        if LEVELS.index(level) >= self._min:
            stamp = (
                time.strftime("%H:%M:%S", time.localtime(event.wall_time))
                + f".{int(event.wall_time % 1 * 1000):03d}"
            )
            vt = f" t={vehicle_time:.2f}s" if vehicle_time is not None else ""
            extra = f" {json.dumps(fields, default=str)}" if fields else ""
            print(f"{stamp} {level.upper():5s} {name}{vt}: {message}{extra}", file=self._stream, flush=True)
        for sink in self._sinks:
            sink(event)  # sinks never block (telemetry drops rather than waits)
        return event
