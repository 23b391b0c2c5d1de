"""The loop's hand-off to the telemetry worker: every value of every record survives it bit for bit."""

from __future__ import annotations

import subprocess
import sys

import pytest

from auv_npc.harness.scenarios import scenario
from auv_npc.protocol.command import DEFAULT_FULL_SCALE
from auv_npc.protocol.foxglove import foxglove_pose, foxglove_transform
from auv_npc.protocol.state import VehicleState
from auv_npc.protocol.telemetry import (
    CommandRecord,
    EstimateRecord,
    EventRecord,
    IdentifierRecord,
    LinkRecord,
    PredictionRecord,
    ReferenceRecord,
    StateRecord,
    encode,
)
from auv_npc.service.control.geometry import wrap_angle
from auv_npc.service.flight.intake import Intake, Verdict
from auv_npc.service.flight.pilot import Flight, Pilot, controller_config
from auv_npc.service.mission.catalogue import MissionSpec
from auv_npc.service.telemetry.handoff import (
    CONFIG,
    EVENT,
    MAX_JSON_BYTES,
    STATUS,
    STEP,
    frames,
    json_payload,
    pack_json,
    unpack_step,
)
from auv_npc.service.telemetry.publisher import step_frame
from auv_npc.service.telemetry.records import Counts, step_records
from auv_npc.vehicles.profile import load_profile

LAG = 2.0
LINK = {
    "rtt_s": 0.00041,
    "clock_offset_s": -1.25,
    "states_received": 12,
    "commands_sent": 11,
    "dropped_states": 1,
    "bad_frames": 3,
    "states_skipped": 19,
    "states_expired": 0,
    "commands_late": 2,
}


def _flights(
    engage: bool, preset_name: str = "default"
) -> list[tuple[VehicleState, tuple[float, float, float], Flight]]:
    profile = load_profile("infante")  # with its damping, where the physics presets start learning
    config = controller_config(preset_name, profile, LAG)
    pilot = Pilot(config, MissionSpec("paper-circle"), profile, 1, DEFAULT_FULL_SCALE)
    out = []
    for k in range(40):
        t = 0.05 * k
        state = VehicleState(t, 0.1 * k + 1e-9, 20.0 - 0.01 * k, 3.1, 0.2, -0.01, 0.013, "test", z=5.5)
        eta = (state.x, state.y, state.psi + 6.283185307179586)  # continuous heading: one turn on
        intake = Intake(Verdict.OK, t, eta, (state.u, state.v, state.r))
        out.append((state, eta, pilot.fly(t, intake, state.z, 0.0) if engage else pilot.neutral(None)))
    return out


def _expected(vehicle, wall, state, eta, flight, link, counts):  # type: ignore[no-untyped-def]
    """The records as the loop built them before the hand-off existed: straight from the Flight."""
    t, o = state.t, flight.output
    mc = flight.manual_control
    out = [
        ("state", StateRecord(t, wall, flight.mission_time, eta, (state.u, state.v, state.r))),
        (
            "command",
            CommandRecord(
                t,
                wall,
                o is not None,
                flight.wrench,
                o.wrench_unsaturated if o is not None else None,
                o.saturated if o is not None else False,
                (mc.x, mc.y, mc.z, mc.r),
            ),
        ),
    ]
    if o is not None and flight.mission_time is not None:
        ref = scenario("paper-circle").path.sample(flight.mission_time - LAG).eta
        error = (eta[0] - ref[0], eta[1] - ref[1], wrap_angle(eta[2] - ref[2]))
        out += [
            (
                "reference",
                ReferenceRecord(t, wall, flight.mission_time, ref, o.t_ref, o.reference.eta, error),
            ),
            ("prediction", PredictionRecord(t, wall, flight.mission_time, o.horizon_s, o.xi_p)),
            ("identifier", IdentifierRecord(t, wall, o.weight_norm, o.identifier_error, o.filtered_error)),
        ]
        if o.estimate is not None:
            out.append(
                (
                    "estimate",
                    EstimateRecord(
                        t,
                        wall,
                        o.estimate,
                        o.estimate_std,
                        o.innovation,
                        o.innovation_std,
                        o.disturbance,
                        o.input_gain,
                        o.timing,
                        o.current,
                    ),
                )
            )
    out += [
        (
            "link",
            LinkRecord(t, wall, link["rtt_s"] / 2.0, link["clock_offset_s"], 12, 11, 1, 3, *counts, 19, 0, 2),
        ),
        ("pose", foxglove_pose(wall, state.x, state.y, state.z, state.psi)),
        ("tf", foxglove_transform(wall, vehicle, state.x, state.y, state.z, state.psi)),
    ]
    return out


@pytest.mark.parametrize(
    ("engage", "preset_name", "topics"),
    # estimate: physics presets only; default-current's water is nonzero from its second state on
    [(True, "default", 9), (True, "default-current", 9), (True, "anchored", 8), (False, "default", 5)],
)
def test_records_after_the_hand_off_are_the_records_of_the_flight_byte_for_byte(
    engage: bool, preset_name: str, topics: int
) -> None:
    path = scenario("paper-circle").path
    filtered = innovated = watered = 0
    for k, (state, eta, flight) in enumerate(_flights(engage, preset_name)):
        wall = 1.7e9 + k / 3.0
        frame, messages = step_frame(path, LAG, wall, state, eta, flight, LINK, loop_dropped=4)
        got = step_records("7", unpack_step(frame), Counts(published=100 + k, dropped=2, unheard=5))
        want = _expected("7", wall, state, eta, flight, LINK, (100 + k, 2 + 4, 5))
        assert [topic for topic, _ in got] == [topic for topic, _ in want]
        assert [encode(p) for _, p in got] == [encode(p) for _, p in want]
        assert messages == len(want) == topics
        estimate = dict(got).get("estimate")
        filtered += estimate is not None and estimate.estimate_std is not None
        innovated += estimate is not None and estimate.innovation is not None
        watered += estimate is not None and estimate.current not in (None, (0.0, 0.0))
    assert watered == (39 if preset_name == "default-current" else 0)
    if topics == 9:  # the default's Kalman filter: its covariance from the first state, innovations after it
        assert filtered == 40 and innovated == 39


def test_optional_link_values_stay_null() -> None:
    state, eta, flight = _flights(False)[0]
    link = {**LINK, "rtt_s": None, "clock_offset_s": None}
    frame, _ = step_frame(scenario("paper-circle").path, LAG, 1.0, state, eta, flight, link, 0)
    (record,) = [p for topic, p in step_records("1", unpack_step(frame), Counts()) if topic == "link"]
    assert record.latency_s is None and record.clock_offset_s is None
    s = unpack_step(frame)
    assert s.mission_time is None and s.wrench_unsaturated is None and not s.engaged


def test_frames_are_found_across_any_split_of_the_stream() -> None:
    path = scenario("paper-circle").path
    steps = [
        step_frame(path, LAG, 1.0 + k, s, e, f, LINK, 0)[0] for k, (s, e, f) in enumerate(_flights(True))
    ]
    event = encode(EventRecord(None, 1.0, "warn", "state_stale", "no fresh state", {"n": 1}))
    stream = b"".join(
        [
            steps[0],
            pack_json(EVENT, event),
            *steps[1:5],
            pack_json(CONFIG, b'{"a":1}'),
            steps[5],
            pack_json(STATUS, b'{"b":2}'),
        ]
    )
    for cut in range(1, len(stream), 97):  # what one read gives, then the rest
        buf = bytearray(stream[:cut])
        first = list(frames(buf))
        done = first[-1][2] if first else 0
        buf += stream[cut:]
        rest = list(frames(buf, done))
        kinds = [k for k, _, _ in first + rest]
        assert kinds == [STEP, EVENT, STEP, STEP, STEP, STEP, CONFIG, STEP, STATUS]
        _, start, end = next(f for f in first + rest if f[0] == EVENT)
        assert json_payload(buf, start, end) == event
    assert len(list(frames(stream, 0, limit=3))) == 3
    with pytest.raises(ValueError, match="corrupt"):
        list(frames(b"\x09" + stream))
    with pytest.raises(ValueError, match="corrupt"):  # a length no event or configuration has
        list(frames(pack_json(EVENT, b"{}")[:1] + (MAX_JSON_BYTES + 1).to_bytes(4, "little")))


@pytest.mark.integration
def test_the_worker_loads_neither_the_controller_nor_numba_and_the_loop_side_no_zenoh_nor_orjson() -> None:
    probe = (
        "import sys; import auv_npc.service.telemetry.{}; "
        "print(sorted(m for m in ('numba', 'numpy', 'zenoh', 'auv_npc.service.control') if m in sys.modules))"
    )
    worker = subprocess.run([sys.executable, "-c", probe.format("worker")], capture_output=True, text=True)
    assert worker.stdout.strip() == "[]", worker.stderr  # zenoh too is imported only once the session opens
    loop_side = subprocess.run(
        [sys.executable, "-c", probe.format("publisher").replace("'numba'", "'orjson'")],
        capture_output=True,
        text=True,
    )
    assert loop_side.returncode == 0, loop_side.stderr
    assert "zenoh" not in loop_side.stdout and "auv_npc.service.control" in loop_side.stdout
    assert "orjson" not in loop_side.stdout  # only the worker formats floats
