"""The start-up steps on their own: the no-vehicle message, and what a failed arming leaves to undo."""

from __future__ import annotations

from auv_npc.service.signing_watch import Refused
from auv_npc.service.startup import Startup


def test_no_vehicle_waits_out_its_timeout_then_says_what_signing_refused() -> None:
    s = Startup(sysid=255, arm=True, heartbeat_timeout=30.0, started=0.0)
    assert s.no_vehicle(30.0, Refused(bad_signature=612)).event is None
    step = s.no_vehicle(30.1, Refused(bad_signature=612))
    assert step.event == "no_vehicle" and step.exit_code == 1
    expected = "no autopilot HEARTBEAT within 30 s; 612 frames had a bad signature: the keys differ"
    assert step.message == expected
    assert s.no_vehicle(30.1).message == "no autopilot HEARTBEAT within 30 s"  # nothing refused: nothing more
