"""Missions flown by the real SITL and service over MAVLink: vehicle profiles, surveys, QGroundControl plans,
the vehicle's own stored mission (uploaded with MAVProxy), depth, and the pilot's takeover."""

from __future__ import annotations

import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from auv_npc.harness.launch import fly, free_udp_port, read_json, start

pytestmark = pytest.mark.integration
PLAN = Path(__file__).resolve().parents[1] / "service" / "mission" / "fixtures" / "harbour_survey.plan"
PLAN_HOME = ["--home", "56.1509", "10.2252"]
ROV = ["--profile", "bluerov2-heavy", "--delay", "0.5"]
# QGC WPL 110 as MAVProxy reads it: seq, current, frame, command, param1..4, lat, lon, alt, autocontinue.
# Home, then a 10 m square at 2 m depth (relative frame 3: altitude -2 m) at 0.3 m/s (DO_CHANGE_SPEED).
SQUARE = """QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t56.1509000\t10.2252000\t0\t1
1\t0\t3\t178\t1\t0.3\t-1\t0\t0\t0\t0\t1
2\t0\t3\t16\t0\t0\t0\t0\t56.1509000\t10.2253617\t-2\t1
3\t0\t3\t16\t0\t0\t0\t0\t56.1509898\t10.2253617\t-2\t1
4\t0\t3\t16\t0\t0\t0\t0\t56.1509898\t10.2252000\t-2\t1
"""
MAVPROXY = shutil.which("mavproxy.py", path=str(Path(sys.executable).parent)) or shutil.which("mavproxy.py")


def _lockstep(out: Path, sitl: list[str], serve: list[str]) -> tuple[dict, dict]:
    return fly(
        out,
        ["--clock", "lockstep", "--duration", "1500", *sitl],
        ["--arm", "--no-telemetry", *serve],
        timeout=400,
    )


def test_bluerov2_lawnmower_at_half_a_second_of_delay_holds_track_and_depth(tmp_path: Path) -> None:
    """On the 6-DOF hull (rolling and pitching, in still water), started at the survey's depth."""
    hull = ["--body", "6dof", "--depth", "2"]
    metrics, sitl = _lockstep(
        tmp_path, [*ROV, "--start", "0", "0", "0", *hull], [*ROV, "--mission", "lawnmower"]
    )
    assert metrics["stop_reason"].startswith("mission flown to its end") and sitl["missed_deadlines"] == 0
    assert metrics["preset"] == "default-current"  # no --preset: the profile's controller
    assert metrics["rms_cross_track_m"] <= 0.10  # after the first leg
    assert metrics["rms_depth_error_m"] <= 0.10  # the buoyancy offset on: doing nothing, it would sink
    assert metrics["truth_max_tilt_deg"] <= 2.0  # 0.13 deg measured (0.68 deg with `default`)
    assert metrics["events"]["mission_leg"] == 7
    assert (tmp_path / "latest" / "mission.png").stat().st_size > 10_000


# the profile's default-current: cross-track measured 0.075 m (d = 0.5 s) and 0.110 m (d = 2 s); `default`
# 0.089 m and 0.159 m, over the target at d = 2 s
@pytest.mark.parametrize("delay", ["0.5", "2"])
def test_bluerov2_lawnmower_on_the_full_fidelity_plant_holds_track_on_the_truth(
    tmp_path: Path, delay: str
) -> None:
    """Issue 22: ArduSub's thrust chain, a 0.15 m/s current turning with gusts, and navigation on a DVL, a
    biased compass and late USBL fixes with outliers. Scored where the vehicle really was, after the first
    leg, turns included."""
    world = ["--water", "0.15", "0", "0.225", "0.05", "10", "--navigation", "dvl-usbl"]
    rov = ["--profile", "bluerov2-heavy", "--delay", delay]
    serve = [*rov, "--mission", "lawnmower"]
    metrics, sitl = _lockstep(tmp_path, [*rov, "--start", "0", "0", "0", *world], serve)
    assert metrics["stop_reason"].startswith("mission flown to its end") and sitl["missed_deadlines"] == 0
    assert metrics["events"]["usbl_fixes"] == 1  # the service fused the raw fixes
    assert metrics["truth_rms_cross_track_m"] <= 0.15
    assert metrics["truth_rms_depth_error_m"] <= 0.10


def test_infante_lawnmower_at_two_seconds_of_delay(tmp_path: Path) -> None:
    metrics, _ = _lockstep(tmp_path, ["--start", "0", "0", "0"], ["--mission", "lawnmower"])
    assert metrics["rms_cross_track_m"] <= 0.10 and metrics["events"]["mission_leg"] == 7


def test_a_qgroundcontrol_plan_flies_about_the_vehicles_origin(tmp_path: Path) -> None:
    metrics, _ = _lockstep(
        tmp_path, [*ROV, *PLAN_HOME, "--start", "0", "0", "0"], [*ROV, "--mission", str(PLAN)]
    )
    assert metrics["stop_reason"].startswith("mission flown to its end")
    assert "mission_origin" not in metrics["events"]  # the vehicle's GPS_GLOBAL_ORIGIN came
    assert metrics["rms_cross_track_m"] <= 0.10 and metrics["rms_depth_error_m"] <= 0.10


def test_after_a_takeover_the_mission_resumes_on_the_path_and_ends_where_it_would_have(
    tmp_path: Path,
) -> None:
    (tmp_path / "plain").mkdir()
    plain, _ = _lockstep(
        tmp_path / "plain", [*ROV, "--start", "0", "0", "0"], [*ROV, "--mission", "lawnmower"]
    )
    metrics, _ = _lockstep(
        tmp_path,
        [*ROV, "--start", "0", "0", "0", "--takeover", "200", "20"],
        [*ROV, "--mission", "lawnmower"],
    )
    first, second = metrics["engagements"]
    assert first["to_s"] <= 200.0 and second["from_s"] >= 220.0  # mission time ran on through the takeover
    trace, untouched = (
        np.load(tmp_path / "latest" / "trace.npz"),
        np.load(tmp_path / "plain" / "latest" / "trace.npz"),
    )

    def worst_after(run: np.lib.npyio.NpzFile, t0: float) -> float:
        return float(np.max(np.abs(run["cross_track"][run["t"] > t0])))

    # 20 s after the hand-back it is on the path as closely as the flight that was never interrupted
    assert worst_after(trace, 240.0) <= worst_after(untouched, 240.0) + 0.02
    assert metrics["duration_s"] == pytest.approx(plain["duration_s"], abs=0.1)  # ends when it would have
    end, plain_end = trace["eta"][-1], untouched["eta"][-1]
    assert np.hypot(*(end[:2] - plain_end[:2])) < 0.05  # and where it would have


def test_a_long_takeover_is_caught_up_on_not_taken_for_a_vehicle_off_its_path(tmp_path: Path) -> None:
    """150 s of takeover on the 0.3 m/s lawnmower: 45 m behind its mission when the pilot hands back, and
    closing at what the Heavy has to spare, which the track watch (service/supervisor/track_watch.py) tells
    from a vehicle that does not follow."""
    metrics, _ = _lockstep(
        tmp_path,
        [*ROV, "--start", "0", "0", "0", "--takeover", "200", "150"],
        [*ROV, "--mission", "lawnmower"],
    )
    assert metrics["stop_reason"].startswith("mission flown to its end") and metrics["exit_code"] == 0
    assert metrics["off_path_at_vehicle_s"] is metrics["off_path_kind"] is None
    assert len(metrics["engagements"]) == 2


def test_a_gain_the_pilot_pressed_down_in_a_takeover_is_followed_after_it(tmp_path: Path) -> None:
    """The pilot takes over and presses gain_dec twice (100 % to 50 %, as ArduSub's joystick steps it), then
    hands back: the service computes its sticks for the gain the vehicle says, not the profile's."""
    sitl = [*ROV, "--start", "0", "0", "0", "--takeover", "200", "20", "--takeover-gain", "-2"]
    metrics, _ = _lockstep(tmp_path, sitl, [*ROV, "--mission", "lawnmower"])
    assert metrics["events"]["pilot_gain"] == 2
    assert "pilot gain is now 50 %" in (tmp_path / "serve.log").read_text()
    trace = np.load(tmp_path / "latest" / "trace.npz")
    after = trace["cross_track"][trace["t"] > 300.0]  # once rejoined at half the thrust
    # 0.0022 m measured, as a flight never interrupted (0.0022 m); with the gain not followed 0.04-0.09 m
    assert float(np.sqrt(np.mean(after**2))) <= 0.005


@pytest.mark.skipif(MAVPROXY is None, reason="MAVProxy not installed")
def test_a_mission_loaded_with_mavproxy_is_downloaded_by_the_service_and_flown(tmp_path: Path) -> None:
    """MAVProxy's `wp load` into the SITL (a short square at 2 m depth), then `serve --mission vehicle`."""
    (tmp_path / "mission.txt").write_text(SQUARE)
    vehicle_port, service_port = free_udp_port(), free_udp_port()
    log = tmp_path / "mavproxy.log"
    mavproxy = subprocess.Popen(
        [
            MAVPROXY,
            f"--master=udpin:127.0.0.1:{vehicle_port}",
            f"--out=udp:127.0.0.1:{service_port}",
            "--default-modules=wp",
            "--state-basedir",
            str(tmp_path),
        ],
        stdin=subprocess.PIPE,
        stdout=log.open("w"),
        stderr=subprocess.STDOUT,
        text=True,
        cwd=tmp_path,
    )
    sitl = start(
        [
            "sitl",
            "--mavlink",
            f"udpout:127.0.0.1:{vehicle_port}",
            "--out",
            str(tmp_path),
            *ROV,
            *PLAN_HOME,
            "--speedup",
            "5",
        ],
        tmp_path / "sitl.log",
    )
    service = None
    try:
        _wait_for(log, "Detected vehicle", 60)
        assert mavproxy.stdin is not None
        mavproxy.stdin.write("wp load mission.txt\n")
        mavproxy.stdin.flush()
        _wait_for(log, "Sent all", 60)
        service = start(
            [
                "serve",
                "--mavlink",
                f"udpin:127.0.0.1:{service_port}",
                "--arm",
                "--engage",
                "on-arm",
                "--no-telemetry",
                *ROV,
                "--mission",
                "vehicle",
                "--out",
                str(tmp_path),
            ],
            tmp_path / "serve.log",
        )
        assert service.wait(300) == 0, service.text()[-3000:]
    finally:
        for p in (service, sitl):
            if p is not None:
                p.stop()
        mavproxy.kill()  # it has done its part; its own shutdown is slow and not under test
        mavproxy.wait(10)
    metrics = read_json(tmp_path / "latest" / "metrics.json")
    assert metrics["mission_items"] == len(SQUARE.splitlines()) - 1  # home and every item, as uploaded
    assert metrics["stop_reason"].startswith("mission flown to its end")
    assert metrics["rms_cross_track_m"] <= 0.10


def _wait_for(log: Path, needle: str, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if needle in log.read_text(errors="replace"):
            return
        time.sleep(0.2)
    raise AssertionError(f"{needle!r} not in {log.name} within {timeout} s:\n{log.read_text()[-2000:]}")
