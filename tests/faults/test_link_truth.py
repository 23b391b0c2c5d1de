"""The link tells the truth (issue 23): signing refusals named, ACKs addressed as the spec says, no stale
answers.

Each test runs real processes over real loopback UDP: the SITL, the service, and where a vehicle must
misbehave in a way the SITL does not, the relay of tests/faults/relay.py between them.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import numpy as np
import pytest

from auv_npc.harness.launch import Proc, fly, free_udp_port, read_json, run_cli, start, start_pair
from tests.faults.conftest import wait_engaged

pytestmark = pytest.mark.integration

NAMED_WITHIN_S = 5.0  # issue 23: a wrong key is named within 5 s of its first frame


def _key(tmp: Path, name: str, text: str, mode: int = 0o600) -> str:
    key = tmp / name
    key.write_text(text + "\n")
    key.chmod(mode)
    return str(key)


def _serve(tmp: Path, port: int, *args: str) -> Proc:
    argv = ["serve", "--mavlink", f"udpin:127.0.0.1:{port}", "--arm", "--no-telemetry", *args]
    return start(argv, tmp / "serve.log")


def _sitl(tmp: Path, port: int, *args: str) -> Proc:
    return start(
        ["sitl", "--mavlink", f"udpout:127.0.0.1:{port}", "--out", str(tmp), *args], tmp / "sitl.log"
    )


def _seconds_until(proc: Proc, needle: str, timeout: float) -> float:
    t0 = time.monotonic()
    proc.wait_for(needle, timeout)
    return time.monotonic() - t0


def _lines(proc: Proc, name: str) -> list[str]:
    return [line for line in proc.text().splitlines() if f" {name}:" in line]


def test_a_vehicle_signing_with_another_key_is_named_within_5_s_and_in_the_exit_message(
    tmp_path: Path,
) -> None:
    port = free_udp_port()
    service = _serve(
        tmp_path, port, "--heartbeat-timeout", "14", "--signing-key-file", _key(tmp_path, "a", "ours")
    )
    sitl = _sitl(tmp_path, port, "--signing-key-file", _key(tmp_path, "b", "the vehicle's"))
    try:
        sitl.wait_for("SITL realtime", 60)  # its socket is open: the HEARTBEATs start now
        # the notice comes with the first refused frame; 5 s is the bound, not the expected latency
        assert _seconds_until(service, "signature_mismatch", NAMED_WITHIN_S) < NAMED_WITHIN_S
        assert service.wait(40) == 1
    finally:
        sitl.stop()
        service.stop()
    notices = _lines(service, "signature_mismatch")
    assert 1 <= len(notices) <= 2, notices  # at the first frame, then once more 10 s on: not one per frame
    assert (
        "frames from 127.0.0.1:" in notices[0] and "check the signing key (--signing-key-file)" in notices[0]
    )
    (last,) = _lines(service, "no_vehicle")
    assert (
        "no autopilot HEARTBEAT within 14 s; " in last
        and "frames had a bad signature: the keys differ" in last
    )
    assert "ours" not in service.text()  # the secret never reaches a log


def test_an_unsigned_vehicle_on_a_signed_link_is_named(tmp_path: Path) -> None:
    port = free_udp_port()
    service = _serve(
        tmp_path, port, "--heartbeat-timeout", "6", "--signing-key-file", _key(tmp_path, "a", "ours")
    )
    sitl = _sitl(tmp_path, port)
    try:
        sitl.wait_for("SITL realtime", 60)
        assert _seconds_until(service, "unsigned_rejected", NAMED_WITHIN_S) < NAMED_WITHIN_S
        assert service.wait(30) == 1
    finally:
        sitl.stop()
        service.stop()
    assert "is the vehicle signing?" in _lines(service, "unsigned_rejected")[0]
    (last,) = _lines(service, "no_vehicle")
    assert "unsigned frames rejected: is the vehicle signing?" in last
    assert read_json(tmp_path / "sitl.json")["armed"] is False


def test_a_key_file_others_can_read_is_refused_by_service_and_sitl_before_the_link(tmp_path: Path) -> None:
    key = _key(tmp_path, "open.key", "a passphrase", mode=0o644)
    port = free_udp_port()
    sitl = _sitl(tmp_path, port)
    sitl.wait_for("SITL realtime", 60)
    try:
        served = run_cli(
            [
                "serve",
                "--mavlink",
                f"udpin:127.0.0.1:{port}",
                "--arm",
                "--no-telemetry",
                "--signing-key-file",
                key,
            ],
            timeout=60,
        )
    finally:
        sitl.stop()
    simulated = run_cli(
        ["sitl", "--mavlink", f"udpout:127.0.0.1:{free_udp_port()}", "--signing-key-file", key]
    )
    for done in (served, simulated):
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1, done.stderr
        assert f"the signing key file {key} has mode 644" in lines[0] and f"(chmod 600 {key})" in lines[0]
    report = read_json(tmp_path / "sitl.json")
    assert report["armed"] is False and not report["received"]  # not one frame of the service's reached it


def test_acks_addressed_to_all_our_components_are_ours_arming_in_manual_succeeds(
    tmp_path: Path, relay
) -> None:
    r = relay("--ack-to-component-0")
    metrics, sitl = fly(
        tmp_path,
        ["--clock", "lockstep", "--duration", "30"],  # on after the service: it answers the disarm
        ["--arm", "--duration", "20", "--no-telemetry"],
        timeout=120,
        middle=r,
    )
    r.stop()
    assert read_json(r.report)["acks_rewritten"] >= 4  # mode, arm, the two streams, and the disarm
    assert metrics["engaged"] == 1 and metrics["stop_reason"].startswith("--duration 20 s")
    log = (tmp_path / "serve.log").read_text()
    assert "disarm of the vehicle this service armed: ACCEPTED" in log and "NO_ANSWER" not in log
    assert sitl["armed"] is False and not sitl["failsafes"]  # disarmed by the service, not by a failsafe


def test_a_mode_refused_after_the_arm_ends_with_the_vehicle_disarmed_by_the_service(
    tmp_path: Path, relay
) -> None:
    r = relay("--refuse-mode")
    sitl, service = start_pair(tmp_path, [], ["--arm", "--no-telemetry"], middle=r)
    try:
        assert service.wait(60) == 1
        sitl.wait_for("vehicle: Disarmed", 10)
    finally:
        sitl.stop()
        service.stop()
        r.stop()
    log = service.text()
    assert "vehicle did not accept mode (DENIED)" in log
    assert "disarm of the vehicle this service armed: ACCEPTED" in log
    vehicle = sitl.text()
    assert vehicle.index("vehicle: Armed") < vehicle.index("vehicle: Disarmed")  # it had armed, then not
    report = read_json(tmp_path / "sitl.json")
    assert report["armed"] is False and not report["failsafes"]


STALE_S, PERIOD_S = 0.5, 0.05  # the service's defaults: --stale-timeout, 1 / --rate
PAUSE_S = 1.0
MARGIN_S = 0.05  # a state this close to SIGSTOP or SIGCONT may have been read before the stop or after


def test_after_a_pause_no_state_that_waited_it_out_is_answered(tmp_path: Path, relay) -> None:
    """SIGSTOP the service for 1 s while it flies a realtime SITL, then SIGCONT.

    Which state a MANUAL_CONTROL answers is not on the wire (it carries no timestamp), so the service's own
    trace says it: a row for each controller command sent, with its state's mission time, which is the
    vehicle time less the mission's start (no reboot here). The relay says when each state reached the
    service. No row may be for a state that reached it while it was stopped: those all waited the pause
    out, and those that came before SIGCONT - STALE_S were older than the stale timeout by the time the
    service could run again. The relay's count of what came after SIGCONT shows no burst either.
    """
    r = relay("--timeline")
    sitl, service = start_pair(tmp_path, [], ["--arm", "--no-telemetry", "--out", str(tmp_path)], middle=r)
    try:
        wait_engaged(tmp_path)
        time.sleep(3.0)  # flying, past the controller's start
        os.kill(service.popen.pid, signal.SIGSTOP)
        stopped = time.monotonic()
        time.sleep(PAUSE_S)
        os.kill(service.popen.pid, signal.SIGCONT)
        resumed = time.monotonic()
        time.sleep(2.0)
        service.signal(signal.SIGTERM)
        assert service.wait(30) == 0
    finally:
        sitl.stop()
        service.stop()
        r.stop()
    metrics, timeline = read_json(tmp_path / "latest" / "metrics.json"), read_json(r.report)
    waited = {ms for f, ms in timeline["states"] if stopped + MARGIN_S < f < resumed - MARGIN_S}
    assert len(waited) >= 15  # ~20 at 20 Hz: the pause really held states back
    start = metrics["mission_start_vehicle_s"]
    flown_ms = {round((start + t) * 1000) for t in np.load(tmp_path / "latest" / "trace.npz")["t"]}
    assert not waited & flown_ms, sorted(waited & flown_ms)
    assert len(flown_ms) > 50  # the trace does cover the run: the check above is not vacuous
    after = [(t, neutral) for t, neutral in timeline["manual_controls"] if resumed <= t < resumed + 0.2]
    arrived = sum(resumed <= f < resumed + 0.2 for f, _ in timeline["states"])
    # the newest waiting state (neutral: its 1 s gap is unconfirmed), the states since, and held neutrals
    assert len(after) <= 1 + arrived + 0.2 / PERIOD_S + 1, after
    assert metrics["states_skipped"] + metrics["states_expired"] >= len(waited) - 1
    assert metrics["events"]["loop_paused"] == 1 and metrics["commands_late"] <= 3
    log = (tmp_path / "serve.log").read_text()
    assert "loop_paused" in log and "Traceback" not in log
