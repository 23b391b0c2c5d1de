"""The service's message handling, without a link: what it does with bad frames and foreign heartbeats."""

import io

from protocol.mavlink import mav
from service.app import Phase, ServiceApp
from service.config import ServiceConfig
from service.events import EventLog


def _app() -> tuple[ServiceApp, io.StringIO]:
    log = io.StringIO()
    return ServiceApp(ServiceConfig(), EventLog(log)), log


def test_corrupt_frames_are_counted_with_an_event_and_nothing_else() -> None:
    app, log = _app()
    bad = mav.MAVLink_bad_data(b"\xfd\x09garbage", "invalid MAVLink CRC")
    for _ in range(12):
        app._handle(bad, 0)
    assert app.link.bad_frames == 12
    assert log.getvalue().count("bad_frame") == 2  # at the 1st and the 10th, not every one
    assert app.states_received == 0 and app.phase is Phase.WAIT_HEARTBEAT


def test_a_companion_heartbeat_is_not_the_vehicle() -> None:
    app, _ = _app()
    companion = mav.MAVLink_heartbeat_message(
        mav.MAV_TYPE_ONBOARD_CONTROLLER, mav.MAV_AUTOPILOT_INVALID, mav.MAV_MODE_FLAG_SAFETY_ARMED, 0, 0, 3
    )
    companion._header.srcSystem = 1
    app._handle(companion, 0)
    assert not app.vehicle.seen and not app.vehicle.armed
    autopilot = mav.MAVLink_heartbeat_message(
        mav.MAV_TYPE_SUBMARINE,
        mav.MAV_AUTOPILOT_ARDUPILOTMEGA,
        mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        19,
        3,
        3,
    )
    autopilot._header.srcSystem = 1
    app._handle(autopilot, 0)
    assert app.vehicle.seen and app.vehicle.mode == 19 and app.phase is Phase.CHECK_SYSID


def test_messages_from_other_systems_are_ignored() -> None:
    app, _ = _app()
    hb = mav.MAVLink_heartbeat_message(mav.MAV_TYPE_SUBMARINE, mav.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 19, 3, 3)
    hb._header.srcSystem = 42
    app._handle(hb, 0)
    assert not app.vehicle.seen
