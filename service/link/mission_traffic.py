"""The mission's traffic with the vehicle: fetching its origin (and stored mission) before the mission is
planned, reporting progress along it (an event per leg, and a STATUSTEXT the ground station shows), and
noticing the vehicle's mission changing under `--mission vehicle` (`MissionWatch`, pure): held, or downloaded
again and followed from a fresh rejoin, as `on_mission_change` says."""

from __future__ import annotations

from dataclasses import dataclass

from auv_npc.protocol.ids import MAV_CMD_DO_SET_MISSION_CURRENT, MAV_SEVERITY_INFO
from auv_npc.protocol.messages import Message, Statustext
from auv_npc.protocol.mission_ids import MAV_MISSION_ACCEPTED, MAV_MISSION_TYPE_MISSION
from auv_npc.protocol.mission_messages import MissionAck, MissionCount, MissionCurrent
from auv_npc.service.actions import Action, Emit, SendCommand
from auv_npc.service.flight.pilot import Pilot
from auv_npc.service.link.vehicle_link import VehicleLink
from auv_npc.service.mission.fetch import OriginFetch, VehicleMissionFetch
from auv_npc.service.supervisor.preflight_checks import reference_extent


@dataclass(frozen=True)
class Planned:
    problem: str | None  # None: the mission is planned and flyable
    note: str = ""
    extent_m: float | None = None  # the farthest the mission goes from the origin (the preflight's)
    rejoin: bool = False  # a new mission of the vehicle's, planned: fly it from a fresh rejoin


def mission_extent(pilot: Pilot) -> float:
    """How far from the origin the pilot's mission goes, laid out as planned (not yet from the vehicle)."""
    spec = pilot.mission
    ref = spec.reference(pilot.profile, None, pilot.prepared_origin, pilot.mission_items)
    return reference_extent(ref.sample, ref.end_time)


NO_MISSION = 65535  # MISSION_CURRENT.total when the vehicle has no mission (0: the field is not supported)


class MissionWatch:
    """Has the vehicle's mission changed since we downloaded its `count` items (home included)? Pure.

    Signs, all from the autopilot: a MISSION_ACK(ACCEPTED) of the mission type, which ArduPilot sends only to
    the ground station that completed an upload or a clear (this service never uploads: through a router it
    hears the ack addressed to the other station, system 255 as it is); MISSION_CURRENT's `total`, which
    excludes home on ArduPilot (mavlink common.xml), differing from ours; a MISSION_COUNT sent to another
    station that differs from ours."""

    def __init__(self, count: int, us: tuple[int, int]) -> None:
        self.count, self.us = count, us
        self._total_seen: int | None = None  # the last MISSION_CURRENT.total reported on, not to repeat

    def observe(self, msg: Message) -> str | None:
        """Why the mission has changed, or None."""
        if isinstance(msg, MissionAck) and msg.mission_type == MAV_MISSION_TYPE_MISSION:
            if msg.type == MAV_MISSION_ACCEPTED:
                to = f"{msg.target_system}/{msg.target_component}"
                return f"the vehicle accepted a mission upload (MISSION_ACK ACCEPTED to {to})"
        elif isinstance(msg, MissionCurrent) and msg.total not in (0, NO_MISSION, self._total_seen):
            if msg.total != self.count - 1:
                self._total_seen = msg.total
                return f"MISSION_CURRENT total {msg.total}, the mission flown has {self.count - 1} items"
        elif isinstance(msg, MissionCount) and msg.mission_type == MAV_MISSION_TYPE_MISSION:
            others = (msg.target_system, msg.target_component) != self.us
            if others and msg.count != self.count:
                return f"MISSION_COUNT {msg.count} to another station, the mission flown has {self.count}"
        return None


class MissionTraffic:
    def __init__(self, pilot: Pilot, link: VehicleLink, on_change: str = "hold") -> None:
        self.pilot, self.link = pilot, link
        self.on_change = on_change  # the vehicle's mission changing while flown: "hold" or "follow"
        self._fetch: OriginFetch | VehicleMissionFetch | None = None
        self._leg: int | None = None
        self._watch: MissionWatch | None = None
        self._refetch: VehicleMissionFetch | None = None  # following: the new mission's download
        self.events: list[Emit] = []  # what the loop is to emit (the mission changing), taken by take_events

    # ---- before flying -------------------------------------------------------------------------------------
    def start(self, now: float) -> None:
        target = self.link.vehicle
        vehicle = self.pilot.mission.kind == "vehicle"
        self._fetch = (
            VehicleMissionFetch(target, self.link.us) if vehicle else OriginFetch(target, self.link.us)
        )
        self._send(self._fetch.start(now))

    def handle(self, msg: Message, now: float) -> None:
        if self._fetch is not None and not self._fetch.done:
            self._send(self._fetch.handle(msg, self.link.vehicle, now))
        elif self._refetch is not None:
            self._send(self._refetch.handle(msg, self.link.vehicle, now))
        elif self._watch is not None and (why := self._watch.observe(msg)) is not None:
            self._changed(why, now)

    def _changed(self, why: str, now: float) -> None:
        if self.on_change == "hold":
            text = f"the vehicle's mission changed: {why}; holding the mission downloaded at start"
            self.events.append(Emit("warn", "mission_changed", f"{text} (on_mission_change = hold)"))
            return
        text = f"the vehicle's mission changed: {why}; downloading it, to fly it from a fresh rejoin"
        self.events.append(Emit("warn", "mission_changed", f"{text} (on_mission_change = follow)"))
        self._refetch = VehicleMissionFetch(self.link.vehicle, self.link.us)
        self._send(self._refetch.start(now))

    def take_events(self) -> list[Emit]:
        out, self.events = self.events, []
        return out

    def tick(self, now: float) -> Planned | None:
        """The outcome once the fetch is over (the mission planned, or why it cannot be), else None."""
        if self._refetch is not None:
            return self._follow(now)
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
        if self.pilot.mission.kind == "vehicle":
            self._watch = MissionWatch(len(result.items), self.link.us)
        return Planned(None, result.note, mission_extent(self.pilot))

    def _follow(self, now: float) -> Planned | None:
        """The new mission's download: once in and planned, the loop restarts the mission from a rejoin."""
        fetch = self._refetch
        assert fetch is not None
        self._send(fetch.tick(now))
        if not fetch.done:
            return None
        self._refetch = None
        result = fetch.result
        if result is None:
            why = fetch.failure or "the vehicle's mission could not be read"
            self.events.append(Emit("warn", "mission_follow_failed", f"{why}; holding the old mission"))
            return None
        try:
            self.pilot.replan(result.origin, result.items)
        except ValueError as exc:
            self.events.append(Emit("warn", "mission_follow_failed", f"{exc}; holding the old mission"))
            return None
        self._watch = MissionWatch(len(result.items), self.link.us)
        n = len(result.items)
        text = f"flying the vehicle's new mission ({n} items) from a fresh rejoin at its first item"
        self.events.append(Emit("info", "mission_followed", text, None, {"items": n}))
        return Planned(None, "", mission_extent(self.pilot), rejoin=True)

    def _send(self, messages: list[Message]) -> None:
        for m in messages:
            self.link.send(m)

    # ---- along the mission ---------------------------------------------------------------------------------
    @property
    def leg(self) -> tuple[int, int] | None:
        """(the leg flown from 1, the legs) as last reported; None before it or for a mission of one leg."""
        ref = self.pilot.reference
        if self._leg is None or ref is None:
            return None
        return self._leg + 1, len(ref.legs)

    def progress(self, mission_time: float, vehicle_time: float) -> list[Action]:
        """When the mission enters a new leg: an event, a STATUSTEXT the ground station shows, and, flying the
        vehicle's own mission, its current item set to the leg's (MAV_CMD_DO_SET_MISSION_CURRENT): the
        autopilot's MISSION_CURRENT is what QGroundControl follows the flown item by. A `.plan` or a mission
        file is not on the vehicle: its items are named in the text only."""
        ref = self.pilot.reference
        if ref is None or len(ref.legs) < 2:
            return []
        leg = ref.leg_at(mission_time)
        if leg == self._leg:
            return []
        self._leg = leg
        total = len(ref.legs)
        item = ref.legs[leg].target_seq
        text = f"auv-npc: leg {leg + 1}/{total}" + (f" to item {item}" if item is not None else "")
        self.link.tell_ground_station(Statustext(MAV_SEVERITY_INFO, text[:50]))
        out: list[Action] = [
            Emit("info", "mission_leg", text, vehicle_time, {"leg": leg, "legs": total, "item": item})
        ]
        if item is not None and self.pilot.mission.kind == "vehicle":
            out.append(SendCommand("set_mission_current", MAV_CMD_DO_SET_MISSION_CURRENT, (float(item),)))
        return out
