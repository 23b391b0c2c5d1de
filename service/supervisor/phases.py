"""The supervisor's phases and every transition between them (one table)."""

from __future__ import annotations

from enum import Enum


class Phase(Enum):
    WAIT_VEHICLE = "wait_vehicle"  # no autopilot HEARTBEAT yet
    CHECK_SYSID = "check_sysid"  # does the vehicle take MANUAL_CONTROL from our system id?
    MISSION = "mission"  # the vehicle's origin (and its stored mission) asked for, the mission planned
    ARMING = "arming"  # --arm: MANUAL mode and arming asked for
    STANDBY = "standby"  # streams asked for; not flying, waiting for the operator's start
    READY = "ready"  # started (or --engage on-arm): engages once armed in a flight mode with fresh state
    ENGAGED = "engaged"  # the controller flies
    HELD = "held"  # engaged but the state went stale: neutral every period until it is fresh again
    DONE = "done"  # stopping, with an exit code


EXIT_OK = 0
EXIT_ABORTED = 3  # not the profile's vehicle, a divergence, off its path: the run did not go well

RUNNING = frozenset({Phase.STANDBY, Phase.READY, Phase.ENGAGED, Phase.HELD})
FLYING = frozenset({Phase.ENGAGED, Phase.HELD})

# (from, event, to, what happens). `None` as from: any phase but DONE. The supervisor refuses any other move.
TRANSITIONS: tuple[tuple[Phase | None, str, Phase, str], ...] = (
    (Phase.WAIT_VEHICLE, "heartbeat", Phase.CHECK_SYSID, "ask for SYSID_MYGCS and MAV_GCS_SYSID"),
    (Phase.WAIT_VEHICLE, "no_vehicle", Phase.DONE, "exit 1: no autopilot HEARTBEAT in time"),
    (Phase.CHECK_SYSID, "sysid_ok_arm", Phase.ARMING, "set MANUAL mode and arm (asked for with --arm)"),
    (Phase.CHECK_SYSID, "sysid_ok", Phase.STANDBY, "ask for the state streams; the operator arms"),
    (Phase.CHECK_SYSID, "sysid_ok_mission", Phase.MISSION, "ask for the origin (and the stored mission)"),
    (Phase.MISSION, "mission_ready_arm", Phase.ARMING, "the mission is planned: MANUAL mode and arm"),
    (Phase.MISSION, "mission_ready", Phase.STANDBY, "the mission is planned: ask for the state streams"),
    (Phase.MISSION, "mission_failed", Phase.DONE, "exit 1: no mission, or one this vehicle cannot fly"),
    (
        Phase.CHECK_SYSID,
        "sysid_mismatch",
        Phase.DONE,
        "exit 2: the vehicle would not obey our MANUAL_CONTROL",
    ),
    (Phase.CHECK_SYSID, "no_answer", Phase.DONE, "exit 1: the vehicle did not report its GCS id"),
    (Phase.ARMING, "armed", Phase.STANDBY, "armed in MANUAL: ask for the state streams"),
    (Phase.ARMING, "arming_failed", Phase.DONE, "exit 1: refused, or no answer"),
    (Phase.STANDBY, "start", Phase.READY, "the operator's start accepted (or --engage on-arm)"),
    (Phase.READY, "release", Phase.STANDBY, "the operator's stop before engaging"),
    (Phase.READY, "engage", Phase.ENGAGED, "armed in a flight mode, fresh state: the controller starts"),
    (Phase.ENGAGED, "disengage", Phase.READY, "--engage on-arm, disarmed or another mode: burst, silence"),
    (Phase.ENGAGED, "release", Phase.STANDBY, "stop, takeover, divergence, off path, other controller, hold"),
    (Phase.ENGAGED, "stale", Phase.HELD, "no fresh state: neutral every period, controller restarted"),
    (Phase.HELD, "fresh", Phase.ENGAGED, "fresh state again: the same mission, a fresh rejoin"),
    (Phase.HELD, "disengage", Phase.READY, "--engage on-arm, disarmed or another mode while held"),
    (Phase.HELD, "release", Phase.STANDBY, "a stop, a takeover, another controller or a hold while held"),
    (None, "duration", Phase.DONE, "exit 0: --duration of vehicle time reached"),
    (None, "stop", Phase.DONE, "exit 0: a signal or the caller asked to stop"),
    (None, "abort", Phase.DONE, "exit 3: not the profile's vehicle, or diverged or off its path with on-arm"),
)
