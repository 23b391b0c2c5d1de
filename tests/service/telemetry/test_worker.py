"""The telemetry worker with real Zenoh sessions: after the service closes the pipe, the counts so far are
reported while the backlog is published (so a close cut off by its deadline still knows what went out), and a
service that is gone does not stop the backlog from being published."""

from __future__ import annotations

import os
import subprocess
import threading
import time
from pathlib import Path

import pytest
import zenoh

from auv_npc.harness.launch import free_tcp_port
from auv_npc.protocol.telemetry import EventRecord, encode
from auv_npc.protocol.zenoh_session import ZenohSettings, zenoh_config
from auv_npc.service.telemetry import worker
from auv_npc.service.telemetry.handoff import EVENT, pack_json
from auv_npc.service.telemetry.publisher import WORKER
from auv_npc.service.telemetry.worker import PROGRESS_EVERY_S, Publishers, WorkerInit, pump, write_init

pytestmark = pytest.mark.integration

EVENTS = 2000  # each an event and its Foxglove log line
RECORD = EventRecord(1.0, 2.0, "info", "waypoint_reached", "waypoint 1 reached", {"index": 1})


def test_progress_is_reported_from_the_close_until_the_backlog_is_out(tmp_path: Path) -> None:
    backlog = tmp_path / "handoff"
    backlog.write_bytes(pack_json(EVENT, encode(RECORD)) * EVENTS)  # read to its end: the service's close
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


def test_a_worker_whose_service_is_gone_still_publishes_its_backlog() -> None:
    endpoint = f"tcp/127.0.0.1:{free_tcp_port()}"
    shore = zenoh.open(zenoh_config(ZenohSettings(listen=(endpoint,))))
    try:
        got = shore.declare_subscriber("auv/1/**", zenoh.handlers.FifoChannel(1 << 16))
        worker = subprocess.Popen(WORKER, stdin=subprocess.PIPE, stdout=subprocess.PIPE)
        assert worker.stdin is not None and worker.stdout is not None
        write_init(worker.stdin, WorkerInit(ZenohSettings(connect=(endpoint,)), "1"))
        assert b'"ready"' in worker.stdout.readline()
        worker.stdout.close()  # the service is gone: nobody reads the worker's progress or last word
        worker.stdin.write(pack_json(EVENT, encode(RECORD)) * EVENTS)
        worker.stdin.close()
        assert worker.wait(30) == 0
        received, deadline = 0, time.monotonic() + 10.0
        while received < 2 * EVENTS and time.monotonic() < deadline:
            if got.try_recv() is None:
                time.sleep(0.01)
            else:
                received += 1
        assert received == 2 * EVENTS  # every event and its log line
    finally:
        shore.close()


def test_no_progress_before_the_close_and_then_at_most_one_a_period() -> None:
    # before the close nobody reads the worker's lines: one there would fill its stdout in a long flight
    read_end, write_end = os.pipe()
    settings = ZenohSettings(listen=(f"tcp/127.0.0.1:{free_tcp_port()}",))
    session = zenoh.open(zenoh_config(settings))
    pubs = Publishers(session, "1")
    reports: list[float] = []
    closed_at: list[float] = []

    def service() -> None:
        frame = pack_json(EVENT, encode(RECORD))
        for _ in range(10):  # ten batches over ~0.5 s, the pipe held open between them
            os.write(write_end, frame * 50)
            time.sleep(0.05)
        os.write(write_end, frame * 20_000)  # and a backlog the worker is still publishing at the close
        closed_at.append(time.monotonic())
        os.close(write_end)

    writer = threading.Thread(target=service)
    writer.start()
    try:
        pump(read_end, pubs, lambda: reports.append(time.monotonic()))
        ended = time.monotonic()
    finally:
        os.close(read_end)  # first: a writer stuck on a full pipe after a failure gets EPIPE, not a hang
        writer.join(30)
        pubs.close()
        session.close()
    assert pubs.unheard == 2 * 20_500
    assert reports and reports[0] >= closed_at[0]
    assert len(reports) <= 1 + (ended - closed_at[0]) / PROGRESS_EVERY_S


def test_the_close_is_seen_behind_a_full_read_ahead(monkeypatch: pytest.MonkeyPatch) -> None:
    # a read-ahead far smaller than what waits in the pipe: the worker must see the close (POLLHUP) while most
    # of it is still unread, not only once it has read to the end
    monkeypatch.setattr(worker, "MAX_BACKLOG", 8 << 10)
    monkeypatch.setattr(worker, "READ_SIZE", 4 << 10)
    frame = pack_json(EVENT, encode(RECORD))
    count = (60 << 10) // len(frame)  # within the 64 KiB a pipe holds: written whole before the pump reads
    read_end, write_end = os.pipe()
    os.write(write_end, frame * count)
    os.close(write_end)
    session = zenoh.open(zenoh_config(ZenohSettings(listen=(f"tcp/127.0.0.1:{free_tcp_port()}",))))
    pubs = Publishers(session, "1")
    reports: list[int] = []
    try:
        pump(read_end, pubs, lambda: reports.append(pubs.unheard))
    finally:
        os.close(read_end)
        pubs.close()
        session.close()
    assert pubs.unheard == 2 * count
    unread_at_eof = count - ((8 << 10) + (4 << 10)) // len(frame)  # published by the time EOF is read
    assert reports and reports[0] < 2 * unread_at_eof
