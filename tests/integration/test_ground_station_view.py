"""What QGroundControl shows of a mission the service flies: the item being flown and the service's messages.

A ground station beside the service on the vehicle's router (`auv-npc router`, as BlueOS runs one), written
with pymavlink alone, that keeps what QGC keeps: QGC's Vehicle drops every message whose system id is not the
vehicle's (Vehicle::_mavlinkMessageReceived; only RADIO_STATUS passes), and its MissionManager follows the
flown item by MISSION_CURRENT from that system. It asks for the EXTENDED_STATUS stream at 2 Hz, as QGC's
ArduPilot plugin does, and uploads the mission as QGC does (MISSION_COUNT, then each item it is asked for).
"""

from __future__ import annotations

import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from pymavlink import mavutil

from auv_npc.harness.launch import CLI, Proc, free_udp_port, start
from auv_npc.protocol.pilot_gain import GAIN_DEC_BUTTON

pytestmark = pytest.mark.integration
HOME = (56.1509, 10.2252)
ROV = ["--profile", "bluerov2-heavy", "--delay", "0.5"]
PLAN = Path(__file__).resolve().parents[1] / "service" / "mission" / "fixtures" / "harbour_survey.plan"
# home, a speed change, then a 10 m square at 2 m depth: (command, frame, param1, param2, lat, lon, alt)
SQUARE = [
    (16, 0, 0.0, 0.0, HOME[0], HOME[1], 0.0),
    (178, 3, 1.0, 0.3, 0.0, 0.0, 0.0),
    (16, 3, 0.0, 0.0, 56.1509000, 10.2253617, -2.0),
    (16, 3, 0.0, 0.0, 56.1509898, 10.2253617, -2.0),
    (16, 3, 0.0, 0.0, 56.1509898, 10.2252000, -2.0),
]


@dataclass
class Seen:
    current: list[int] = field(default_factory=list)  # MISSION_CURRENT.seq, each change
    texts: list[tuple[int, str]] = field(default_factory=list)  # (component, STATUSTEXT) from the vehicle
    dropped: dict[int, int] = field(default_factory=dict)  # system id -> messages QGC would drop


class GroundStation(threading.Thread):
    def __init__(self, port: int) -> None:
        super().__init__(daemon=True)
        self.mav = mavutil.mavlink_connection(
            f"udpout:127.0.0.1:{port}", source_system=255, source_component=190, dialect="ardupilotmega"
        )
        self.vehicle: int | None = None
        self.seen = Seen()
        self.lock = threading.Lock()
        self._stop_event = threading.Event()

    def find_vehicle(self, timeout: float = 60.0) -> int:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self._beat()
            msg = self.mav.recv_match(type="HEARTBEAT", blocking=True, timeout=1.0)
            if msg is not None and msg.autopilot != mavutil.mavlink.MAV_AUTOPILOT_INVALID:
                self.vehicle = msg.get_srcSystem()
                return self.vehicle
        raise AssertionError("no vehicle heartbeat")

    def _beat(self) -> None:
        gcs, invalid = mavutil.mavlink.MAV_TYPE_GCS, mavutil.mavlink.MAV_AUTOPILOT_INVALID
        self.mav.mav.heartbeat_send(gcs, invalid, 0, 0, 0)

    def upload(self, items: list[tuple[int, int, float, float, float, float, float]]) -> None:
        assert self.vehicle is not None
        self.mav.mav.mission_count_send(self.vehicle, 1, len(items), 0)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            wanted = ["MISSION_REQUEST_INT", "MISSION_REQUEST", "MISSION_ACK"]
            msg = self.mav.recv_match(type=wanted, timeout=1.0)
            if msg is None or msg.get_srcSystem() != self.vehicle or msg.target_system != 255:
                continue
            if msg.get_type() == "MISSION_ACK":
                assert msg.type == mavutil.mavlink.MAV_MISSION_ACCEPTED, msg
                return
            command, frame, p1, p2, lat, lon, alt = items[msg.seq]
            self.mav.mav.mission_item_int_send(
                self.vehicle, 1, msg.seq, frame, command, int(msg.seq == 0), 1, p1, p2, 0, 0,
                round(lat * 1e7), round(lon * 1e7), alt, 0,
            )  # fmt: skip
        raise AssertionError("the upload was not acknowledged")

    def press_gain_dec(self, times: int) -> None:
        """The pilot's joystick through QGC: gain_dec (button 12) pressed and released, sticks at rest."""
        assert self.vehicle is not None
        for _ in range(times):
            for buttons in (1 << GAIN_DEC_BUTTON, 0):
                self.mav.mav.manual_control_send(self.vehicle, 0, 0, 500, 0, buttons)
                time.sleep(0.1)

    def run(self) -> None:
        assert self.vehicle is not None
        next_beat = 0.0
        while not self._stop_event.is_set():
            if time.monotonic() >= next_beat:
                next_beat = time.monotonic() + 1.0
                self._beat()
                extended_status = mavutil.mavlink.MAV_DATA_STREAM_EXTENDED_STATUS
                self.mav.mav.request_data_stream_send(self.vehicle, 1, extended_status, 2, 1)
            msg = self.mav.recv_match(blocking=True, timeout=0.2)
            if msg is None or msg.get_type() == "BAD_DATA":
                continue
            with self.lock:
                self._keep(msg)

    def _keep(self, msg: object) -> None:
        system = msg.get_srcSystem()  # type: ignore[attr-defined]
        if system != self.vehicle:
            self.seen.dropped[system] = self.seen.dropped.get(system, 0) + 1
        elif msg.get_type() == "MISSION_CURRENT":  # type: ignore[attr-defined]
            if not self.seen.current or self.seen.current[-1] != msg.seq:  # type: ignore[attr-defined]
                self.seen.current.append(msg.seq)  # type: ignore[attr-defined]
        elif msg.get_type() == "STATUSTEXT":  # type: ignore[attr-defined]
            self.seen.texts.append((msg.get_srcComponent(), msg.text))  # type: ignore[attr-defined]

    def texts(self) -> list[str]:
        with self.lock:
            return [t for component, t in self.seen.texts if component == 191]

    def stop(self) -> None:
        self._stop_event.set()
        self.join(5)
        self.mav.close()


def _fly(
    tmp_path: Path, serve_args: list[str], items: list | None, gain_presses: int = 0
) -> tuple[GroundStation, Proc]:
    vehicle_port, gcs_port, service_port = free_udp_port(), free_udp_port(), free_udp_port()
    routes = ["--listen", str(vehicle_port), "--listen", str(gcs_port), "--out", str(service_port)]
    router = subprocess.Popen([*CLI, "router", *routes])
    sitl_args = ["sitl", "--mavlink", f"udpout:127.0.0.1:{vehicle_port}", "--out", str(tmp_path), *ROV]
    sitl = start([*sitl_args, "--home", str(HOME[0]), str(HOME[1]), "--speedup", "5"], tmp_path / "sitl.log")
    qgc = GroundStation(gcs_port)
    service = None
    try:
        qgc.find_vehicle()
        if items is not None:
            qgc.upload(items)
        qgc.press_gain_dec(gain_presses)  # before the service starts: it never hears the texts
        qgc.start()
        serve = ["serve", "--mavlink", f"udpin:127.0.0.1:{service_port}", "--arm", "--engage", "on-arm"]
        argv = [*serve, "--no-telemetry", *ROV, *serve_args, "--out", str(tmp_path)]
        service = start(argv, tmp_path / "s.log")
        assert service.wait(300) == 0, service.text()[-3000:]
        time.sleep(1.0)  # the last STATUSTEXT through the router
    finally:
        for p in (service, sitl):
            if p is not None:
                p.stop()
        qgc.stop()
        router.terminate()
        router.wait(10)
    return qgc, service


def test_qgc_follows_the_flown_item_shows_the_services_messages_and_the_gain_its_pilot_set_is_flown(
    tmp_path: Path,
) -> None:
    qgc, service = _fly(tmp_path, ["--mission", "vehicle"], SQUARE, gain_presses=2)
    assert (1, "#Gain is 50%") in qgc.seen.texts  # the pilot's presses, before the service started
    followed = [ln for ln in service.text().splitlines() if " pilot_gain: " in ln]
    assert len(followed) == 1 and "now 50 %" in followed[0], followed  # from the gain ArduSub streams
    assert '"gain": 0.5' in followed[0] and '"most_surge_n": 37.' in followed[0]  # the chain at 50 %
    texts = qgc.texts()
    assert qgc.seen.current[-3:] == [2, 3, 4], qgc.seen.current  # each waypoint in turn, as it is flown
    legs = [t for t in texts if t.startswith("auv-npc: leg")]
    assert legs == [f"auv-npc: leg {k}/3 to item {k + 1}" for k in (1, 2, 3)], texts
    assert texts[0].startswith("auv-npc: guidance engaged"), texts
    assert texts[-1] == "auv-npc: mission complete", texts
    assert qgc.seen.dropped.get(255, 0) > 0  # the service's own system-255 traffic: what QGC would drop
    assert "set_mission_current" not in service.text()  # no command refused by the vehicle


def test_qgc_shows_the_legs_of_a_plan_the_vehicle_does_not_hold(tmp_path: Path) -> None:
    qgc, _ = _fly(tmp_path, ["--mission", str(PLAN), "--duration", "150"], None)
    texts = qgc.texts()
    assert texts[0].startswith("auv-npc: guidance engaged"), texts
    legs = [t for t in texts if t.startswith("auv-npc: leg")]
    assert len(legs) >= 2 and legs[0].startswith("auv-npc: leg 1/"), texts
    assert texts[-1] == "auv-npc: mission complete", texts
    assert set(qgc.seen.current) <= {0}  # the vehicle holds no mission: its current item is not ours to set
