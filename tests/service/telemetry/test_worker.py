"""The telemetry worker's pump with a real Zenoh session: after the service closes the pipe, the counts so far
are reported while the backlog is published, so a close cut off by its deadline still knows what went out."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import zenoh

from auv_npc.harness.launch import free_tcp_port
from auv_npc.protocol.telemetry import EventRecord, encode
from auv_npc.protocol.zenoh_session import ZenohSettings, zenoh_config
from auv_npc.service.telemetry.handoff import EVENT, pack_json
from auv_npc.service.telemetry.worker import Publishers, pump

pytestmark = pytest.mark.integration

EVENTS = 2000  # each an event and its Foxglove log line


def test_progress_is_reported_from_the_close_until_the_backlog_is_out(tmp_path: Path) -> None:
    record = EventRecord(1.0, 2.0, "info", "waypoint_reached", "waypoint 1 reached", {"index": 1})
    backlog = tmp_path / "handoff"
    backlog.write_bytes(pack_json(EVENT, encode(record)) * EVENTS)  # read to its end: the service's close
    # our own listener that nobody connects to: every put is unheard, none is dropped
    settings = ZenohSettings(listen=(f"tcp/127.0.0.1:{free_tcp_port()}",))
    session = zenoh.open(zenoh_config(settings))
    pubs = Publishers(session, "1")
    reports: list[tuple[int, int, int]] = []
    fd = os.open(backlog, os.O_RDONLY)
    try:
        incomplete = pump(fd, pubs, lambda: reports.append((pubs.published, pubs.dropped, pubs.unheard)))
    finally:
        os.close(fd)
        pubs.close()
        session.close()
    assert incomplete == 0 and (pubs.published, pubs.dropped, pubs.unheard) == (0, 0, 2 * EVENTS)
    assert reports, "no progress while the backlog was published"
    assert reports == sorted(reports) and reports[0][2] < 2 * EVENTS  # rising, the first long before the end
