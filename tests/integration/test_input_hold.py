"""A pilot who takes over, sets ArduSub's input hold and hands back: the service does not fly under the hold
(ArduSub would add it to every command the service sends) until the pilot clears it, and then flies on.

Real processes on a real router (`auv-npc router`, as BlueOS runs one): the SITL, the service, and a pilot's
joystick through the ground station, written with pymavlink alone (system 255, as QGC's).
"""

from __future__ import annotations

import json
import re
import subprocess
import time
from pathlib import Path

import pytest
from pymavlink import mavutil

from auv_npc.harness.launch import CLI, Proc, free_udp_port, start
from auv_npc.protocol.ids import SERVICE_COMPID
from auv_npc.protocol.input_hold import INPUT_HOLD_DISABLED, INPUT_HOLD_SET
from auv_npc.sitl.ardusub import INPUT_HOLD_BUTTON

pytestmark = pytest.mark.integration
HOLD = 1 << INPUT_HOLD_BUTTON


class Pilot:
    def __init__(self, port: int) -> None:
        self.mav = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=255, source_component=190
        )
        self.texts: list[str] = []

    def sticks(self, seconds: float, x: int, buttons: int = 0, z: int = 500) -> None:
        """MANUAL_CONTROL at 10 Hz for `seconds` (at least one), as a joystick sends it; the texts kept."""
        end = time.monotonic() + seconds
        while True:
            self.mav.mav.manual_control_send(1, x, 0, z, 0, buttons)
            self.listen(0.1)
            if time.monotonic() >= end:
                return

    def listen(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.mav.mav.heartbeat_send(
                mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0
            )
            msg = self.mav.recv_match(type="STATUSTEXT", blocking=True, timeout=0.05)
            if msg is not None and msg.get_srcSystem() == 1 and msg.get_srcComponent() == 1:
                self.texts.append(msg.text)


def _events(service: Proc, name: str) -> int:
    """How many `name` events the service has logged ("HH:MM:SS.mmm LEVEL name[ t=...]: ...")."""
    return len(re.findall(rf"^\S+ +\w+ +{name}[: ]", service.text(), re.MULTILINE))


def _until(service: Proc, pilot: Pilot, name: str, count: int, timeout: float) -> None:
    end = time.monotonic() + timeout
    while _events(service, name) < count:
        assert time.monotonic() < end, f"no {name} #{count}: {service.text()[-3000:]}"
        pilot.listen(0.2)


def test_after_a_takeover_the_service_waits_out_the_pilots_input_hold_then_flies_on(tmp_path: Path) -> None:
    vehicle_port, gcs_port, service_port = free_udp_port(), free_udp_port(), free_udp_port()
    routes = ["--listen", str(vehicle_port), "--listen", str(gcs_port), "--out", str(service_port)]
    router = subprocess.Popen([*CLI, "router", *routes])
    rov = ["--profile", "bluerov2-heavy", "--delay", "0.5"]
    sitl = start(["sitl", "--mavlink", f"udpout:127.0.0.1:{vehicle_port}", *rov], tmp_path / "sitl.log")
    serve = ["serve", "--mavlink", f"udpin:127.0.0.1:{service_port}", "--arm", "--engage", "on-arm", *rov]
    service = start([*serve, "--no-telemetry", "--out", str(tmp_path)], tmp_path / "s.log")
    pilot = Pilot(gcs_port)
    try:
        _until(service, pilot, "guidance_engaged", 1, 120.0)
        pilot.sticks(1.0, 600)  # the pilot takes over, half a stick ahead
        end = time.monotonic() + 10.0
        while _events(service, "guidance_released") < 1:  # the service yields to his joystick
            assert time.monotonic() < end, service.text()[-3000:]
            pilot.sticks(0.0, 600)
        pilot.sticks(0.5, 600)  # past the service's neutral burst: the sticks ArduSub last got are his
        pilot.sticks(0.0, 600, HOLD)  # and holds them
        pilot.sticks(0.5, 0)  # then lets go and hands back
        _until(service, pilot, "input_hold", 1, 10.0)
        pilot.listen(6.0)  # his joystick quiet: another controller no longer blocks
        assert _events(service, "other_controller_gone") >= 1, service.text()[-3000:]
        assert _events(service, "guidance_engaged") == 1  # not under the hold
        pilot.sticks(0.3, 0)
        pilot.sticks(0.0, 0, HOLD)  # pressed again with the sticks at rest: cleared
        _until(service, pilot, "input_hold_cleared", 1, 10.0)
        _until(service, pilot, "guidance_engaged", 2, 20.0)  # and it flies on
    finally:
        for p in (service, sitl):
            p.stop()
        router.terminate()
        router.wait(10)
    assert INPUT_HOLD_SET in pilot.texts and INPUT_HOLD_DISABLED in pilot.texts, pilot.texts
    log = service.text()
    assert "the pilot's input hold is set" in log and "not engaging" in log


# a full stick ahead, or full up (the vehicle surfaces from its 2 m survey depth)
@pytest.mark.parametrize(("off", "x", "z"), [("path", 1000, 500), ("depth plan", 0, 1000)])
def test_a_hold_set_before_the_service_started_sends_the_vehicle_off_its_path_and_ends_the_run(
    tmp_path: Path, off: str, x: int, z: int
) -> None:
    """The texts came before the service: it cannot know. ArduSub adds the held sticks to all it sends, so
    the controller can never push back; the track watch ends the run, exit 3, not 'mission flown'."""
    vehicle_port, gcs_port, service_port = free_udp_port(), free_udp_port(), free_udp_port()
    # the service sends to a port the router holds from the start: a port it bound itself, long after it was
    # picked, could be taken by then (the pilot's, the SITL's sockets)
    routes = ["--listen", str(vehicle_port), "--listen", str(gcs_port), "--listen", str(service_port)]
    router = subprocess.Popen([*CLI, "router", *routes])
    rov = ["--profile", "bluerov2-heavy", "--delay", "0.5"]
    sitl_args = ["sitl", "--mavlink", f"udpout:127.0.0.1:{vehicle_port}", "--clock", "lockstep", *rov]
    sitl = start(
        [*sitl_args, "--duration", "1500", "--depth", "2", "--out", str(tmp_path)], tmp_path / "sitl.log"
    )
    pilot, service = Pilot(gcs_port), None
    try:
        pilot.listen(0.0)
        end = time.monotonic() + 30.0
        while not pilot.texts and time.monotonic() < end:  # the vehicle there, armed by his button 6
            pilot.sticks(0.3, 0, 1 << 6)
        pilot.sticks(0.3, x, z=z)
        pilot.sticks(0.0, x, HOLD, z=z)
        pilot.sticks(0.3, 0)  # let go: ArduSub flies the held sticks on neutral ones
        assert INPUT_HOLD_SET in pilot.texts, pilot.texts
        serve = ["serve", "--mavlink", f"udpout:127.0.0.1:{service_port}", "--engage", "on-arm", *rov]
        argv = [*serve, "--mission", "lawnmower", "--no-telemetry", "--out", str(tmp_path)]
        service = start(argv, tmp_path / "s.log")
        told, end, last = [], time.monotonic() + 120.0, None
        while time.monotonic() < end:  # what the ground station is told, until 1 s after the service ended
            msg = pilot.mav.recv_match(type="STATUSTEXT", blocking=True, timeout=0.2)
            if msg is not None and msg.get_srcComponent() == SERVICE_COMPID:
                told.append(msg.text)
            if service.popen.poll() is not None:
                last = last or time.monotonic()
                if time.monotonic() - last > 1.0:
                    break
        assert service.wait(10) == 3, service.text()[-3000:]
        assert f"auv-npc: off its {off}: stopped" in told, told
    finally:
        for p in (service, sitl):
            if p is not None:
                p.stop()
        router.terminate()
        router.wait(10)
    metrics = json.loads((tmp_path / "latest" / "metrics.json").read_text())
    assert f"off its {off} and not closing" in metrics["stop_reason"], metrics["stop_reason"]
    assert metrics["events"]["off_path"] == 1 and metrics["exit_code"] == 3
    assert metrics["off_path_kind"] == off
