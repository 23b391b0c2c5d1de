"""The link model, in simulated time and seeded: uplink (command) delay d, downlink delay, jitter, loss,
duplication and reordering. Pure: it schedules payloads; the server sends them."""

from __future__ import annotations

import heapq
import math
import random
from dataclasses import dataclass, field

REORDER_HOLD_S = 0.1  # a reordered message is held back up to this much more than the rest


@dataclass(frozen=True)
class LinkConfig:
    uplink_delay: float = 0.0  # s, the paper's input delay d: a command acts this long after it arrives
    downlink_delay: float = 0.0  # s, state messages reach the peer this long after they are measured
    jitter: float = 0.0  # s, extra uniform [0, jitter] downlink delay per message
    loss: float = 0.0  # probability a downlink message is lost
    duplicate: float = 0.0  # probability a downlink message arrives twice
    reorder: float = 0.0  # probability a downlink message is held back behind later ones
    uplink_loss: float = 0.0  # probability a command is lost

    def __post_init__(self) -> None:
        for name in ("uplink_delay", "downlink_delay", "jitter"):
            value = getattr(self, name)
            if not (value >= 0 and math.isfinite(value)):
                raise ValueError(f"link {name} must be >= 0 s, got {value}")
        for name in ("loss", "duplicate", "reorder", "uplink_loss"):
            value = getattr(self, name)
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"link {name} must be a probability in [0, 1], got {value}")


@dataclass
class LinkCounters:
    sent: int = 0
    lost: int = 0
    duplicated: int = 0
    reordered: int = 0
    commands_lost: int = 0


@dataclass(order=True)
class Bundle:
    """The telemetry of one instant, as datagrams that share one fate on the link (an ATTITUDE and the
    LOCAL_POSITION_NED it pairs with are lost, delayed or duplicated together)."""

    deliver_at: float
    order: int
    sent_at: float = field(compare=False)
    payloads: list[bytes] = field(compare=False)
    is_state: bool = field(compare=False)  # carries a complete state the peer will answer


class Downlink:
    """Vehicle -> peer: each bundle is delivered at its send time plus delay and jitter, or lost."""

    def __init__(self, config: LinkConfig, rng: random.Random) -> None:
        self.config = config
        self._rng = rng
        self._queue: list[Bundle] = []
        self._order = 0
        self.counters = LinkCounters()

    def push(self, t: float, payloads: list[bytes], is_state: bool = False) -> None:
        c, rng = self.config, self._rng
        self.counters.sent += 1
        if c.loss and rng.random() < c.loss:
            self.counters.lost += 1
            return
        copies = 2 if c.duplicate and rng.random() < c.duplicate else 1
        if copies == 2:
            self.counters.duplicated += 1
        for _ in range(copies):
            delay = c.downlink_delay + (rng.uniform(0.0, c.jitter) if c.jitter else 0.0)
            if c.reorder and rng.random() < c.reorder:
                delay += rng.uniform(0.0, REORDER_HOLD_S)
                self.counters.reordered += 1
            self._order += 1
            heapq.heappush(self._queue, Bundle(t + delay, self._order, t, payloads, is_state))

    def due(self, t: float) -> list[Bundle]:
        out = []
        while self._queue and self._queue[0].deliver_at <= t + 1e-9:
            out.append(heapq.heappop(self._queue))
        return out


class Uplink:
    """Peer -> vehicle: a command received at t acts from t + d (held until the next one acts)."""

    def __init__(self, config: LinkConfig, rng: random.Random) -> None:
        self.config = config
        self._rng = rng
        self._pending: list[tuple[float, int, tuple[float, float, float]]] = []
        self._order = 0
        self.active: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.counters = LinkCounters()

    def receive(self, t: float, wrench: tuple[float, float, float]) -> bool:
        if self.config.uplink_loss and self._rng.random() < self.config.uplink_loss:
            self.counters.commands_lost += 1
            return False
        self._order += 1
        heapq.heappush(self._pending, (t + self.config.uplink_delay, self._order, wrench))
        return True

    def advance(self, t: float) -> tuple[float, float, float]:
        """The command acting at t."""
        while self._pending and self._pending[0][0] <= t + 1e-9:
            self.active = heapq.heappop(self._pending)[2]
        return self.active

    def override(self, wrench: tuple[float, float, float]) -> None:
        """Failsafe or disarm: act now, and forget what was in flight."""
        self._pending.clear()
        self.active = wrench
