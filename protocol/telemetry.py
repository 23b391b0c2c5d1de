"""One record type per topic of the Zenoh key space (`telemetry_keys.py`), each with a JSON Schema.

Payloads are JSON so that Foxglove and any Zenoh client can read them. Beside our own records the service
publishes the vehicle pose, its frame transform and its log in Foxglove's well-known schemas
(`protocol/foxglove.py`), so an MCAP file opens in Foxglove's 3D, plot and log panels with no set-up.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import json.encoder
import types
import typing
from dataclasses import dataclass, field
from typing import Any

from auv_npc.protocol.foxglove import FOXGLOVE_SCHEMAS, FOXGLOVE_TOPICS


def _vec(n: int, what: str) -> Any:
    return field(metadata={"length": n, "description": what})


def _doc(what: str) -> Any:
    return field(metadata={"description": what})


@dataclass(frozen=True, slots=True)
class StateRecord:
    """The vehicle state the controller acted on (NED, heading continuous)."""

    vehicle_time: float = _doc("vehicle clock of the state, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    mission_time: float | None = _doc("s since guidance engaged; null while not engaged")
    eta: tuple[float, float, float] = _vec(3, "x north m, y east m, psi rad (continuous)")
    nu: tuple[float, float, float] = _vec(3, "u m/s, v m/s, r rad/s (body)")


@dataclass(frozen=True, slots=True)
class ReferenceRecord:
    """Where the vehicle should be: eta is the path at the time the tracking error is scored against."""

    vehicle_time: float = _doc("vehicle clock, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    mission_time: float = _doc("s since guidance engaged")
    eta: tuple[float, float, float] = _vec(3, "path at mission_time - lag (the error's reference)")
    target_time: float = _doc("t_ref: the path time the controller aims at")
    eta_target: tuple[float, float, float] = _vec(3, "path at target_time")
    error: tuple[float, float, float] = _vec(3, "state eta - reference eta, heading wrapped")


@dataclass(frozen=True, slots=True)
class PredictionRecord:
    """xi_p: the predictor's estimate of xi = (eta, R(psi) nu) when the command acts."""

    vehicle_time: float = _doc("vehicle clock, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    mission_time: float = _doc("s since guidance engaged")
    horizon_s: float = _doc("how far ahead xi_p looks: d plus the state's age")
    xi_p: tuple[float, float, float, float, float, float] = _vec(6, "x, y, psi, x_dot, y_dot, psi_dot")


@dataclass(frozen=True, slots=True)
class CommandRecord:
    """The wrench sent and the MANUAL_CONTROL that carried it."""

    vehicle_time: float = _doc("vehicle clock of the state this answers, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    engaged: bool = _doc("the controller ran (false: neutral)")
    wrench: tuple[float, float, float] = _vec(3, "X N, Y N, N N m as the vehicle gets it")
    wrench_unsaturated: tuple[float, float, float] | None = _vec(3, "the law's wrench before saturation")
    saturated: bool = _doc("saturation clipped at least one axis")
    manual_control: tuple[int, int, int, int] = _vec(4, "MANUAL_CONTROL x, y, z, r")


@dataclass(frozen=True, slots=True)
class IdentifierRecord:
    """The online NN identifier: how big its weights are and how well it tracks the vehicle."""

    vehicle_time: float = _doc("vehicle clock, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    weight_norm: float = _doc("||W||_F")
    estimation_error: tuple[float, float, float] = _vec(3, "y_tilde = y - y_hat")
    filtered_error: tuple[float, float, float] = _vec(3, "r of eq. (24)")


@dataclass(frozen=True, slots=True)
class EstimateRecord:
    """What the physics presets believe about the vehicle: the state estimate the controller acted on, the
    Kalman filter's innovation, and the learnt disturbance, input gain, timing and current."""

    vehicle_time: float = _doc("vehicle clock, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    estimate: tuple[float, float, float, float, float, float] = _vec(
        6, "x m, y m, psi rad, u m/s, v m/s, r rad/s: the filter's estimate (the raw state without it)"
    )
    estimate_std: tuple[float, float, float, float, float, float] | None = _vec(
        6, "sqrt(diag P); null without the filter"
    )
    innovation: tuple[float, float, float, float, float, float] | None = _vec(
        6, "measurement - prediction (heading wrapped); null on the first state"
    )
    innovation_std: tuple[float, float, float, float, float, float] | None = _vec(
        6, "sqrt(diag S), S = P_prior + R; null without the filter"
    )
    disturbance: tuple[float, float, float] = _vec(3, "d_hat, body frame: m/s^2, m/s^2, rad/s^2")
    input_gain: tuple[float, float, float] = _vec(3, "g: the nominal inertia over the learnt one, per axis")
    timing: tuple[float, float] = _vec(2, "the timing bank's choice: extra delay s, thruster lag s")
    current: tuple[float, float] = _vec(
        2, "V_c, the water's velocity: north m/s, east m/s (0: no current model)"
    )


@dataclass(frozen=True, slots=True)
class LinkRecord:
    """The MAVLink link and the telemetry's own health."""

    vehicle_time: float | None = _doc("vehicle clock of the latest state, s")
    wall_time: float = _doc("service wall clock, s since the epoch")
    latency_s: float | None = _doc("TIMESYNC round trip / 2")
    clock_offset_s: float | None = _doc("vehicle clock minus the service's monotonic clock")
    states_received: int = _doc("states assembled from MAVLink")
    commands_sent: int = _doc("MANUAL_CONTROL sent")
    dropped_states: int = _doc("duplicate, out-of-order or invalid states dropped")
    bad_frames: int = _doc("corrupt MAVLink frames")
    telemetry_published: int = _doc("telemetry messages put while a subscriber or router matched them")
    telemetry_dropped: int = _doc("telemetry messages dropped rather than wait (a full queue, a failure)")
    telemetry_unheard: int = _doc("telemetry messages put while nothing matched them (nobody listening)")
    states_skipped: int = field(
        default=0, metadata={"description": "states that waited out a pause, superseded"}
    )
    states_expired: int = field(
        default=0, metadata={"description": "states older than the stale timeout when their turn came"}
    )
    commands_late: int = field(
        default=0,
        metadata={"description": "MANUAL_CONTROL sent more than a control period after its state came"},
    )


@dataclass(frozen=True, slots=True)
class EventRecord:
    """Failsafes, mode and arming changes, errors."""

    vehicle_time: float | None = _doc("vehicle clock, s, where known")
    wall_time: float = _doc("service wall clock, s since the epoch")
    level: str = field(metadata={"enum": ["debug", "info", "warn", "error"], "description": "severity"})
    name: str = _doc("what happened, a stable identifier")
    message: str = _doc("for people")
    fields: dict[str, Any] = field(metadata={"description": "details"})


@dataclass(frozen=True, slots=True)
class ConfigRecord:
    """The service's configuration, published at start (the recorder keeps it as MCAP metadata)."""

    wall_time: float = _doc("service wall clock, s since the epoch")
    settings: dict[str, Any] = field(metadata={"description": "every setting of the run"})


@dataclass(frozen=True, slots=True)
class StatusRecord:
    """The service's situation, every STATUS_EVERY_S whatever the link does: a monitor tells a lost link
    (these come, heartbeat_age_s grows) from a dead service (these stop), and two services under one
    vehicle id by their run ids."""

    wall_time: float = _doc("service wall clock, s since the epoch")
    run_id: str = _doc("this service process: two of them under one vehicle id are two services")
    phase: str = _doc("the supervisor's phase: wait_vehicle, check_sysid, mission, arming, standby ... done")
    engaged: bool = _doc("the controller has the vehicle (engaged or held)")
    why: str = _doc("what the service is doing or waiting for, for people")
    armed: bool | None = _doc("as the vehicle's HEARTBEAT says; null before the first")
    mode: str | None = _doc("ArduSub's mode by name; null before the first HEARTBEAT")
    heartbeat_age_s: float | None = _doc("since the vehicle's last HEARTBEAT, s")
    state_age_s: float | None = _doc("since the last state was received, s")
    state_rate_hz: float | None = _doc("states a second, from the median interval of the last ten")
    depth_m: float | None = _doc("the latest state's depth, m")
    target_depth_m: float | None = _doc("where the depth hold aims; null while not flying")
    position: tuple[float, float] | None = _vec(2, "x north m, y east m of the latest state")
    heading_deg: float | None = _doc("the latest state's heading, deg in [0, 360)")
    leg: int | None = _doc("the mission's leg flown, from 1; null for a mission of one leg")
    legs: int | None = _doc("the mission's legs")
    time_to_go_s: float | None = _doc("mission time left; null for an open-ended mission")
    signing: bool = _doc("the link is MAVLink 2 signed")
    rejected_frames: int = _doc("frames refused: corrupt, unsigned, badly signed, replayed or foreign")
    pilot_gain: float | None = _doc(
        "ArduSub's pilot gain the sticks are computed for (its joystick's buttons, followed); null where the "
        "commands are linear in force"
    )


@dataclass(frozen=True, slots=True)
class PathRecord:
    """The mission's path as laid out, sampled: what a map draws. Said again every few seconds while flown,
    for a viewer that joins late (a viewer keeps it until it changes)."""

    wall_time: float = _doc("service wall clock, s since the epoch")
    points: list[tuple[float, float]] = field(metadata={"description": "x north m, y east m, start to end"})
    duration_s: float = _doc("mission time the path takes")


RECORDS: dict[str, type] = {
    "state": StateRecord,
    "reference": ReferenceRecord,
    "prediction": PredictionRecord,
    "command": CommandRecord,
    "identifier": IdentifierRecord,
    "estimate": EstimateRecord,
    "link": LinkRecord,
    "event": EventRecord,
    "config": ConfigRecord,
    "status": StatusRecord,
    "path": PathRecord,
}


# ---- JSON Schemas ------------------------------------------------------------------------------------
def _type_schema(tp: Any, meta: typing.Mapping[str, Any]) -> dict[str, Any]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        inner = _type_schema(args[0], meta)
        return {"anyOf": [inner, {"type": "null"}]}
    if tp is float:
        return {"type": "number"}
    if tp is int:
        return {"type": "integer"}
    if tp is bool:
        return {"type": "boolean"}
    if tp is str:
        return {"type": "string", **({"enum": meta["enum"]} if "enum" in meta else {})}
    if origin is tuple:
        args = typing.get_args(tp)
        n = meta.get("length", len(args))
        return {"type": "array", "items": _type_schema(args[0], {}), "minItems": n, "maxItems": n}
    if origin is list:
        return {"type": "array", "items": _type_schema(typing.get_args(tp)[0], {})}
    if origin is dict or tp is dict:
        return {"type": "object"}
    raise TypeError(f"no JSON Schema for {tp!r}")


def record_schema(cls: type) -> dict[str, Any]:
    hints = typing.get_type_hints(cls)
    props = {}
    for f in dataclasses.fields(cls):
        prop = _type_schema(hints[f.name], f.metadata)
        if "description" in f.metadata:
            prop["description"] = f.metadata["description"]
        props[f.name] = prop
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": f"auv_npc.{cls.__name__}",
        "description": (cls.__doc__ or "").strip(),
        "type": "object",
        "properties": props,
        "required": [f.name for f in dataclasses.fields(cls)],
        "additionalProperties": False,
    }


def schema_for_topic(topic: str) -> tuple[str, dict[str, Any]] | None:
    """(schema name, JSON Schema) of a topic, None if it is not ours."""
    if topic in RECORDS:
        cls = RECORDS[topic]
        return f"auv_npc.{cls.__name__}", record_schema(cls)
    if topic in FOXGLOVE_TOPICS:
        name = FOXGLOVE_TOPICS[topic]
        return name, FOXGLOVE_SCHEMAS[name]
    return None


# ---- payloads ----------------------------------------------------------------------------------------
# One encoder for every payload. JSONEncoder.encode builds a new C encoder on every call, which costs as much
# as encoding one of these small records: build it once (the same C encoder json.dumps uses, so the bytes are
# the same), or fall back to the pure-Python encoder where the interpreter has none.
_JSON = json.JSONEncoder(separators=(",", ":"), allow_nan=False)
_C_ENCODER = (
    json.encoder.c_make_encoder(
        None, _JSON.default, json.encoder.encode_basestring_ascii, None, ":", ",", False, False, False
    )
    if json.encoder.c_make_encoder is not None
    else None
)


@functools.cache
def _field_names(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in dataclasses.fields(cls))


def encode(record: Any) -> bytes:
    """JSON of a record (or of a plain dict); refuses NaN and infinity, which JSON cannot carry."""
    if dataclasses.is_dataclass(record):
        record = {name: getattr(record, name) for name in _field_names(type(record))}
    if _C_ENCODER is None:
        return _JSON.encode(record).encode()
    return "".join(_C_ENCODER(record, 0)).encode()
