"""A MAVLink router for the tests, as a vehicle's companion computer runs one (BlueOS's, or mavlink-router):
every datagram from one endpoint goes to every other endpoint.

    python tests/faults/router.py --listen PORT [--listen PORT ...] [--out PORT ...] [--report FILE]

`--listen` ports are bound by the router: a peer that sends to one (the SITL's udpout, MAVProxy's
`--master udpout:`) is that endpoint, learnt from its first datagram. `--out` ports are peers that listen
(the service's udpin): the router sends to them from a socket of its own. A real router sends a message
with a target only to the endpoints where that system was seen; here every service and ground station is
system 255, so they would all be sent what is meant for one of them, as this router does for everything.
"""

from __future__ import annotations

import argparse
import json
import select
import signal
import socket
from pathlib import Path

STOP = {"now": False}


class Endpoint:
    def __init__(self, sock: socket.socket, peer: tuple[str, int] | None) -> None:
        self.sock, self.peer = sock, peer
        self.datagrams_in = 0


def _socket(port: int = 0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", port))
    s.setblocking(False)
    return s


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--listen", type=int, action="append", default=[])
    p.add_argument("--out", type=int, action="append", default=[])
    p.add_argument("--report", type=Path, default=None)
    a = p.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: STOP.update(now=True))
    endpoints = [Endpoint(_socket(port), None) for port in a.listen]
    endpoints += [Endpoint(_socket(), ("127.0.0.1", port)) for port in a.out]
    by_socket = {e.sock: e for e in endpoints}
    while not STOP["now"]:
        ready, _, _ = select.select(list(by_socket), [], [], 0.05)
        for sock in ready:
            source = by_socket[sock]
            while True:
                try:
                    data, peer = sock.recvfrom(65535)
                except BlockingIOError:
                    break
                source.peer = source.peer or peer
                source.datagrams_in += 1
                for e in endpoints:
                    if e is not source and e.peer is not None:
                        e.sock.sendto(data, e.peer)
    if a.report is not None:
        a.report.write_text(json.dumps([e.datagrams_in for e in endpoints]))


if __name__ == "__main__":
    main()
