"""A lockstep SITL with nobody answering says so, and a clock it cannot honour is refused at the start."""

from __future__ import annotations

import re
import socket
from datetime import datetime
from pathlib import Path

import pytest

from auv_npc.harness.launch import free_udp_port, run_cli, start

pytestmark = pytest.mark.integration

STAMP = re.compile(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) ", re.M)


def _logged_at(text: str, needle: str) -> datetime:
    """The SITL's own timestamp of the first line holding `needle` (its logger's, not this test's clock)."""
    line = next(line for line in text.splitlines() if needle in line)
    match = STAMP.match(line)
    assert match is not None, line
    return datetime.strptime(match.group(1), "%Y-%m-%d %H:%M:%S,%f")


def test_a_lockstep_sitl_with_no_service_says_what_it_waits_for_within_5_s(tmp_path: Path) -> None:
    port = free_udp_port()
    sitl = start(
        ["sitl", "--clock", "lockstep", "--mavlink", f"udpout:127.0.0.1:{port}"], tmp_path / "sitl.log"
    )
    try:
        # 3 s after the banner by design; 20 s here only bounds a slow interpreter start on a loaded machine
        text = sitl.wait_for("waiting for the service", 20)
    finally:
        sitl.stop()
    said = _logged_at(text, "waiting for the service") - _logged_at(text, "SITL lockstep")
    assert said.total_seconds() < 5.0, text
    line = next(line for line in text.splitlines() if "waiting for the service" in line)
    assert "nothing has come from a ground station" in line and "sim time held at 0.00 s" in line
    assert f"udpin:127.0.0.1:{port}" in line


def test_lockstep_with_a_speedup_is_one_line_exit_2_and_nothing_sent() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as listener:
        listener.bind(("127.0.0.1", 0))
        port = listener.getsockname()[1]
        done = run_cli(
            ["sitl", "--clock", "lockstep", "--speedup", "4", "--mavlink", f"udpout:127.0.0.1:{port}"]
        )
        listener.settimeout(0.5)
        with pytest.raises(TimeoutError):
            listener.recv(2048)  # the SITL sends a HEARTBEAT at once when it runs: it did not
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1, done.stderr
    assert "--clock lockstep" in lines[0] and "--speedup 4" in lines[0] and "Traceback" not in done.stderr
