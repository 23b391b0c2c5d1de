"""The service's situation as the status record says it, pure: the supervisor and the loop's latest state in,
one `StatusRecord` out. Published every STATUS_EVERY_S from the loop's clock, not from states, so that it
goes on when the link does not (a monitor or the web page tells a lost link from a dead service by it)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from auv_npc.protocol.ids import mode_name
from auv_npc.protocol.state import VehicleState
from auv_npc.protocol.telemetry import PathRecord, StatusRecord
from auv_npc.service.supervisor.phases import FLYING, Phase
from auv_npc.service.supervisor.supervisor import Supervisor

STATUS_EVERY_S = 0.2  # 5 Hz: what a page or a monitor shows can be no fresher than this
PATH_EVERY = 10  # status records between two of the path's (2 s): a page that joins late has it soon
PATH_POINTS = 300
REJECTED = (
    "bad_frames",
    "unsigned_rejected",
    "bad_signature",
    "replayed",
    "foreign_frames",
    "foreign_datagrams",
)

_STARTING = {
    Phase.WAIT_VEHICLE: "waiting for the vehicle's HEARTBEAT",
    Phase.CHECK_SYSID: "asking the vehicle which ground station it obeys (SYSID_MYGCS)",
    Phase.MISSION: "fetching the vehicle's origin and mission",
    Phase.ARMING: "setting MANUAL and arming (--arm)",
    Phase.ENGAGED: "flying the mission",
    Phase.HELD: "held: no fresh state, neutral every period",
}


@dataclass(frozen=True)
class Progress:
    """Where along the mission the loop is (mission_traffic.py and the pilot know it)."""

    leg: int | None = None  # from 1
    legs: int | None = None
    depth_ref: float | None = None  # m, while flying


def situation(sup: Supervisor, now: float) -> str:
    """What the service is doing, or waiting for, in a line."""
    phase = sup.phase
    if phase in _STARTING:
        return _STARTING[phase]
    if phase is Phase.DONE:
        return f"stopped: {sup.stop_reason}"
    if phase is Phase.READY:
        return "started: " + (sup.why_not_engaging(now) or "engaging on the next state")
    what = "a resume (auv-npc resume)" if sup.cfg.engage_on_arm else "the operator's start (auv-npc engage)"
    because = f" (out of guidance: {sup.left_because})" if sup.left_because else ""
    blocked = sup.blocking(now)  # what would refuse the start now: another controller, an input hold
    return f"waiting for {what}{because}" + (f"; not while {blocked}" if blocked else "")


def status_record(
    sup: Supervisor,
    now: float,
    wall: float,
    run_id: str,
    state: VehicleState | None,
    progress: Progress,
    counters: dict[str, int],
    signing: bool,
    pilot_gain: float | None,
) -> StatusRecord:
    interval = sup.rate.median_interval
    last_state = sup.state_at
    end, mission_t = sup.mission_end, sup.mission_time
    return StatusRecord(
        wall_time=wall,
        run_id=run_id,
        phase=sup.phase.value,
        engaged=sup.phase in FLYING,
        why=situation(sup, now),
        armed=sup.armed if sup.heartbeat_at is not None else None,
        mode=mode_name(sup.mode) if sup.mode is not None else None,
        heartbeat_age_s=_age(now, sup.heartbeat_at),
        state_age_s=_age(now, last_state),
        state_rate_hz=1.0 / interval if interval else None,
        depth_m=state.z if state is not None else None,
        target_depth_m=progress.depth_ref if sup.phase in FLYING else None,
        position=(state.x, state.y) if state is not None else None,
        heading_deg=math.degrees(state.psi) % 360.0 if state is not None else None,
        leg=progress.leg,
        legs=progress.legs,
        time_to_go_s=max(end - mission_t, 0.0) if end is not None and mission_t is not None else None,
        signing=signing,
        rejected_frames=sum(counters.get(k, 0) for k in REJECTED),
        pilot_gain=pilot_gain,
    )


def _age(now: float, then: float | None) -> float | None:
    return max(now - then, 0.0) if then is not None else None


def path_record(sample: Callable[[float], Any], duration: float, wall: float) -> PathRecord:
    """The path sampled evenly in mission time (`sample(t).eta`), start to end."""
    n = PATH_POINTS
    points = [(float(e[0]), float(e[1])) for e in (sample(duration * k / (n - 1)).eta for k in range(n))]
    return PathRecord(wall, points, duration)


class PathCache:
    """The mission's path as last drawn, drawn again only when the reference changes (none: an empty path,
    so a map drops the old one), and due every PATH_EVERY-th status."""

    def __init__(self) -> None:
        self._reference: object = None
        self._record: PathRecord | None = None
        self._count = 0

    def due(self, reference: Any, wall: float) -> PathRecord | None:
        if self._record is None or reference is not self._reference:
            self._reference, self._count = reference, 0
            self._record = (
                path_record(reference.sample, reference.end_time, wall)
                if reference is not None
                else PathRecord(wall, [], 0.0)
            )
        self._count += 1
        return self._record if self._count % PATH_EVERY == 1 else None
