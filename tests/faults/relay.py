"""A man in the middle for the fault tests: forwards MAVLink between the SITL and the service, and attacks.

    python tests/faults/relay.py --listen PORT --service PORT [--impostor HZ] [--foreign-ack] [--unsigned]
                                 [--replay] [--attitude-flood HZ] [--ack-to-component-0] [--refuse-mode]
                                 [--timeline] [--report FILE]

The SITL sends to 127.0.0.1:PORT (its udpout); the relay forwards to the service's udpin port from a socket of
its own, and back. To each side the relay is the peer: what it injects comes from the address they trust, so
only the component check, signing and replay protection stand between it and them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import select
import signal
import socket
import time
from pathlib import Path

from auv_npc.protocol.codec import Codec
from auv_npc.protocol.command import is_neutral
from auv_npc.protocol.messages import (
    Attitude,
    CommandAck,
    CommandLong,
    Heartbeat,
    LocalPositionNed,
    ManualControl,
)

STOP = {"now": False}


def _socket(port: int = 0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", port))
    s.setblocking(False)
    return s


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--listen", type=int, required=True)
    p.add_argument("--service", type=int, required=True)
    p.add_argument("--impostor", type=float, default=0.0, help="frames/s from system 1 component 190")
    p.add_argument("--foreign-ack", action="store_true", help="ACKs meant for another ground station")
    p.add_argument("--unsigned", action="store_true", help="unsigned commands to both ends")
    p.add_argument("--replay", action="store_true", help="replay each side's frames to it 1 s later")
    p.add_argument("--attitude-flood", type=float, default=0.0, help="copies of the last ATTITUDE per s")
    p.add_argument("--ack-to-component-0", action="store_true", help="the vehicle's ACKs to (system, 0)")
    p.add_argument(
        "--refuse-mode",
        action="store_true",
        help="the vehicle's ACK of a mode change DENIED, after its arm ACK",
    )
    p.add_argument(
        "--timeline",
        action="store_true",
        help="the report lists when each state went to the service and each MANUAL_CONTROL came from it",
    )
    p.add_argument("--report", type=Path, default=None)
    a = p.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: STOP.update(now=True))
    vehicle_side, service_side = _socket(a.listen), _socket()
    service = ("127.0.0.1", a.service)
    sitl: tuple[str, int] | None = None
    impostor, gcs, fake_vehicle = Codec(1, 190), Codec(255, 190), Codec(1, 1)
    counts = {"to_service": 0, "to_sitl": 0, "injected": 0, "replayed": 0, "acks_rewritten": 0}
    replay: list[tuple[float, socket.socket, tuple[str, int], bytes]] = []
    acks = AckRewriter(a.ack_to_component_0, a.refuse_mode, counts)
    states: list[tuple[float, int]] = []  # time.monotonic (the test's clock too) of each state forwarded
    commands: list[tuple[float, bool]] = []  # ... of each MANUAL_CONTROL, and whether it was neutral
    reader = Codec(1, 1)
    last_attitude: bytes | None = None
    next_inject = next_flood = time.monotonic() + 1.0
    while not STOP["now"]:
        ready, _, _ = select.select([vehicle_side, service_side], [], [], 0.001)
        now = time.monotonic()
        if vehicle_side in ready:
            while True:
                try:
                    data, sitl = vehicle_side.recvfrom(65535)
                except BlockingIOError:
                    break
                if acks.wanted and _is_msg(data, COMMAND_ACK_ID):
                    data = acks.rewrite(data, now)
                    if data is None:
                        continue  # held back (a mode ACK waiting for the arm's)
                service_side.sendto(data, service)
                counts["to_service"] += 1
                if a.timeline and _is_msg(data, LOCAL_POSITION_NED_ID):  # a state is complete with it
                    states.append((time.monotonic(), int.from_bytes(data[10:14], "little")))  # time_boot_ms
                if data[:1] == b"\xfd" and len(data) > 9 and data[7] == 30:
                    last_attitude = data  # msgid 30 in MAVLink 2's header
                if a.replay:
                    replay.append((now + 1.0, service_side, service, data))
        if service_side in ready:
            while True:
                try:
                    data, _ = service_side.recvfrom(65535)
                except BlockingIOError:
                    break
                if sitl is not None:
                    vehicle_side.sendto(data, sitl)
                    counts["to_sitl"] += 1
                    if a.timeline and _is_msg(data, MANUAL_CONTROL_ID):
                        commands.append((time.monotonic(), _is_neutral(reader, data)))
                    if a.replay:
                        replay.append((now + 1.0, vehicle_side, sitl, data))
        for data in acks.released(now):
            service_side.sendto(data, service)
            counts["to_service"] += 1
        while replay and replay[0][0] <= now:
            _, sock, to, data = replay.pop(0)
            sock.sendto(data, to)
            counts["replayed"] += 1
        if now >= next_inject and sitl is not None:
            next_inject = now + (1.0 / a.impostor if a.impostor else 0.05 if a.unsigned else 0.5)
            for sock, to, data in _attacks(
                a, impostor, gcs, fake_vehicle, service, sitl, service_side, vehicle_side
            ):
                sock.sendto(data, to)
                counts["injected"] += 1
        if a.attitude_flood and last_attitude is not None and now >= next_flood:
            burst = max(1, int(a.attitude_flood * (now - next_flood + 0.001)))
            for _ in range(burst):
                service_side.sendto(last_attitude, service)
            counts["injected"] += burst
            next_flood = now
    if a.report is not None:
        timeline = {"states": states, "manual_controls": commands} if a.timeline else {}
        a.report.write_text(json.dumps({**counts, **timeline}))


COMMAND_ACK_ID, LOCAL_POSITION_NED_ID, MANUAL_CONTROL_ID = 77, 32, 69
MAV_CMD_DO_SET_MODE, MAV_CMD_COMPONENT_ARM_DISARM, MAV_RESULT_DENIED = 176, 400, 2
HOLD_MODE_ACK_S = 1.0


def _is_msg(data: bytes, msg_id: int) -> bool:
    """A MAVLink 2 datagram whose (first) frame has this message id (three bytes, little-endian, at 7)."""
    return data[:1] == b"\xfd" and len(data) > 10 and int.from_bytes(data[7:10], "little") == msg_id


def _is_neutral(reader: Codec, data: bytes) -> bool:
    frames = reader.decode_datagram(data)
    return bool(frames) and isinstance(mc := frames[0].message, ManualControl) and is_neutral(mc)


class AckRewriter:
    """The vehicle's COMMAND_ACKs as a misbehaving vehicle would send them, re-encoded as the vehicle's.

    --ack-to-component-0: addressed to (our system, 0), all of its components, as MAVLink allows.
    --refuse-mode: the ACK of DO_SET_MODE held until the arm's ACK has gone by (or HOLD_MODE_ACK_S), then
    passed on as DENIED: a vehicle that accepts the arm and then refuses the mode.
    """

    def __init__(self, to_component_0: bool, refuse_mode: bool, counts: dict[str, int]) -> None:
        self.to_component_0, self.refuse_mode, self.counts = to_component_0, refuse_mode, counts
        self.wanted = to_component_0 or refuse_mode
        self._reader, self._vehicle = Codec(255, 190), Codec(1, 1)
        self._held: list[tuple[float, bytes]] = []
        self._arm_acked = False

    def rewrite(self, data: bytes, now: float) -> bytes | None:
        frames = self._reader.decode_datagram(data)
        if len(frames) != 1 or not isinstance(frames[0].message, CommandAck):
            return data
        ack = frames[0].message
        if self.to_component_0:
            ack = dataclasses.replace(ack, target_component=0)
        if self.refuse_mode and ack.command == MAV_CMD_DO_SET_MODE:
            ack = dataclasses.replace(ack, result=MAV_RESULT_DENIED)
            self._held.append((now + HOLD_MODE_ACK_S, self._vehicle.encode(ack)))
            self.counts["acks_rewritten"] += 1
            return None
        self._arm_acked |= ack.command == MAV_CMD_COMPONENT_ARM_DISARM
        self.counts["acks_rewritten"] += 1
        return self._vehicle.encode(ack)

    def released(self, now: float) -> list[bytes]:
        due = [d for t, d in self._held if self._arm_acked or t <= now]
        self._held = [(t, d) for t, d in self._held if not (self._arm_acked or t <= now)]
        return due


def _attacks(a, impostor, gcs, fake_vehicle, service, sitl, service_side, vehicle_side):  # type: ignore[no-untyped-def]
    out = []
    if a.impostor:
        t = int(time.monotonic() * 1000) % 1_000_000
        for msg in (
            Heartbeat(12, 3, 0, 0, 3),
            Attitude(t, 0, 0, 2.5, 0, 0, 3.0),
            LocalPositionNed(t, 500.0, -300.0, 0.0, 9.0, 9.0, 0.0),
        ):
            out.append((service_side, service, impostor.encode(msg)))
    if a.foreign_ack:
        out.append((service_side, service, fake_vehicle.encode(CommandAck(400, 2, 0, 0, 255, 190))))
    if a.unsigned:
        out.append((vehicle_side, sitl, gcs.encode(CommandLong(1, 1, 400, 0, 0.0))))  # disarm
        out.append((vehicle_side, sitl, gcs.encode(ManualControl(1, 1000, 1000, 500, 1000))))
        out.append((service_side, service, fake_vehicle.encode(Heartbeat(12, 3, 0, 0, 3))))
        out.append((service_side, service, fake_vehicle.encode(LocalPositionNed(1, 999.0, 0, 0, 0, 0, 0))))
    return out


if __name__ == "__main__":
    main()
