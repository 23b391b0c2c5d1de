"""Reading and checking a vehicle profile file: every key known, typed and in range, or one clear error."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

# key -> required; `controller` names the preset that flies the vehicle unless told (the service checks it)
_TEXT_KEYS = {"name": True, "source": True, "description": False, "frame": False, "controller": False}

_RULES = {
    "positive": (lambda v: v > 0, "> 0"),
    "nonnegative": (lambda v: v >= 0, ">= 0"),
    "nonpositive": (lambda v: v <= 0, "<= 0 (Fossen's sign: a resisting derivative is negative)"),
    "any": (lambda v: True, ""),
    "pilot_gain": (lambda v: 0.1 <= v <= 1.0, "in [0.1, 1] (ArduSub constrains its pilot gain so)"),
    "deadband_us": (lambda v: 0 <= v < 400, "in [0, 400) us (ArduSub's outputs span 1500 +- 400 us)"),
}


@dataclass(frozen=True)
class ProfileFields:
    name: str
    source: str
    description: str
    sections: dict[str, dict[str, float]]
    frame: str = ""  # ArduSub's frame name (FRAME_CONFIG), "" if the profile names none
    controller: str = ""  # the controller preset this vehicle flies unless told, "" if it names none


def read_profile_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ValueError(f"cannot read vehicle profile {path}: {exc.strerror or exc}") from None


def parse_profile_file(
    text: str, where: str, sections: dict[str, type], optional: frozenset[str] = frozenset()
) -> ProfileFields:
    """Check `text` against `sections` (table name -> dataclass whose fields carry a `rule` metadata);
    a table in `optional` may be absent (and is then missing from the result's sections)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{where}: not valid TOML: {exc}") from None
    unknown = sorted(set(data) - set(_TEXT_KEYS) - set(sections))
    if unknown:
        raise ValueError(
            f"{where}: unknown key(s) {', '.join(unknown)}; expected tables {', '.join(sections)}"
        )
    texts = {key: _text(data, key, required, where) for key, required in _TEXT_KEYS.items()}
    parsed = {
        name: _section(data, name, cls, where)
        for name, cls in sections.items()
        if name in data or name not in optional
    }
    return ProfileFields(
        name=texts["name"],
        source=texts["source"],
        description=texts["description"],
        sections=parsed,
        frame=_frame(texts["frame"], where),
        controller=texts["controller"],
    )


# ArduSub's FRAME_CONFIG values (ardupilot.org/sub/docs/sub-frames.html, "Sub Frame Configurations"):
# BlueROV2 is "vectored" (6 thrusters), BlueROV2 Heavy "vectored_6dof" (8 thrusters).
FRAME_CONFIGS = {
    "bluerov1": 0,
    "vectored": 1,
    "vectored_6dof": 2,
    "vectored_6dof_90": 3,
    "simplerov_3": 4,
    "simplerov_4": 5,
    "simplerov_5": 6,
}


def _frame(value: str, where: str) -> str:
    if value and value not in FRAME_CONFIGS:
        known = ", ".join(FRAME_CONFIGS)
        raise ValueError(f"{where}: frame {value!r} is not an ArduSub frame; known: {known}")
    return value


def _text(data: dict, key: str, required: bool, where: str) -> str:
    if key not in data:
        if required:
            raise ValueError(f"{where}: missing key {key}")
        return ""
    value = data[key]
    if not isinstance(value, str) or not value.strip():
        raise ValueError(f"{where}: {key} must be a non-empty string, got {value!r}")
    return value


def _section(data: dict, name: str, cls: type, where: str) -> dict[str, float]:
    table = data.get(name)
    if not isinstance(table, dict):
        raise ValueError(f"{where}: missing table [{name}]")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise ValueError(f"{where}: [{name}] unknown key(s) {', '.join(unknown)}; known: {', '.join(fields)}")
    out: dict[str, float] = {}
    for key, field in fields.items():
        if key not in table:
            raise ValueError(f"{where}: [{name}] missing key {key} ({field.metadata['unit']})")
        out[key] = _number(table[key], f"{where}: [{name}] {key}", field.metadata["rule"])
    return out


def _number(value: object, label: str, rule: str) -> float:
    # bool is an int in Python: refuse it explicitly, a profile value is never true/false.
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{label} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{label} must be finite, got {value!r}")
    check, wording = _RULES[rule]
    if not check(number):
        raise ValueError(f"{label} must be {wording}, got {value!r}")
    return number
