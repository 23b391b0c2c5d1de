"""The mission's traffic with the vehicle: fetching its origin (and stored mission) before the mission is
planned, and reporting progress along it (an event per leg, and a STATUSTEXT the ground station shows)."""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.messages import Message, Statustext
from auv_npc.service.mission_fetch import OriginFetch, VehicleMissionFetch
from auv_npc.service.phases import Emit
from auv_npc.service.pilot import Pilot
from auv_npc.service.preflight import reference_extent
from auv_npc.service.vehicle_link import VehicleLink

SEVERITY_INFO = 6


@dataclass(frozen=True)
class Planned:
    problem: str | None  # None: the mission is planned and flyable
    note: str = ""
    extent_m: float | None = None  # the farthest the mission goes from the origin (the preflight's)


def mission_extent(pilot: Pilot) -> float:
    """How far from the origin the pilot's mission goes, laid out as planned (not yet from the vehicle)."""
    spec = pilot.mission
    ref = spec.reference(pilot.profile, None, pilot.prepared_origin, pilot.mission_items)
    return reference_extent(ref.sample, ref.end_time)


class MissionLink:
    def __init__(self, pilot: Pilot, link: VehicleLink) -> None:
        self.pilot, self.link = pilot, link
        self._fetch: OriginFetch | VehicleMissionFetch | None = None
        self._leg: int | None = None

    # ---- before flying -------------------------------------------------------------------------------------
    def start(self, now: float) -> None:
        target = self.link.vehicle
        vehicle = self.pilot.mission.kind == "vehicle"
        self._fetch = VehicleMissionFetch(target, self.link.us) if vehicle else OriginFetch(target)
        self._send(self._fetch.start(now))

    def handle(self, msg: Message, now: float) -> None:
        if self._fetch is not None and not self._fetch.done:
            self._send(self._fetch.handle(msg, self.link.vehicle, now))

    def tick(self, now: float) -> Planned | None:
        """The outcome once the fetch is over (the mission planned, or why it cannot be), else None."""
        fetch = self._fetch
        if fetch is None:
            return None
        if not fetch.done:
            self._send(fetch.tick(now))
            if not fetch.done:
                return None
        self._fetch = None
        failure = fetch.failure if isinstance(fetch, VehicleMissionFetch) else None
        result = fetch.result
        if failure is not None or result is None:
            return Planned(failure or "the vehicle's mission could not be read")
        try:
            self.pilot.prepare(result.origin, result.items)
        except ValueError as exc:
            return Planned(str(exc))
        return Planned(None, result.note, mission_extent(self.pilot))

    def _send(self, messages: list[Message]) -> None:
        for m in messages:
            self.link.send(m)

    # ---- along the mission ---------------------------------------------------------------------------------
    def progress(self, mission_time: float, vehicle_time: float) -> Emit | None:
        """An event (and a STATUSTEXT to the ground station) when the mission enters a new leg."""
        ref = self.pilot.reference
        if ref is None or len(ref.legs) < 2:
            return None
        leg = ref.leg_at(mission_time)
        if leg == self._leg:
            return None
        self._leg = leg
        total = len(ref.legs)
        item = ref.legs[leg].target_seq
        text = f"auv-npc: leg {leg + 1}/{total}" + (f" to item {item}" if item is not None else "")
        self.link.send(Statustext(SEVERITY_INFO, text[:50]))
        return Emit("info", "mission_leg", text, vehicle_time, {"leg": leg, "legs": total, "item": item})
