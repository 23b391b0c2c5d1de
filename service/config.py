"""The service's settings: defaults, a TOML config file, and the command line over both."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from protocol.command import DEFAULT_FULL_SCALE
from protocol.mavlink import GCS_SYSID, SERVICE_COMPID, VEHICLE_SYSID


@dataclass(frozen=True)
class ZenohSettings:
    mode: str = "peer"  # peer | client | router
    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    multicast_scouting: bool = False
    enabled: bool = True


@dataclass(frozen=True)
class ServiceConfig:
    mavlink: str = "udpin:0.0.0.0:14550"
    preset: str = "default"
    delay: float | None = None  # None: the scenario's
    scenario: str = "paper-circle"
    arm: bool = False  # never arm or change mode unless told to
    duration: float | None = None  # s of vehicle time; None: run until stopped
    out: Path | None = None
    sysid: int = GCS_SYSID
    compid: int = SERVICE_COMPID
    vehicle_sysid: int = VEHICLE_SYSID
    rate_hz: float = 20.0  # state stream rate requested = control rate
    stale_timeout: float = 0.5  # s of vehicle or wall time without a fresh state -> neutral
    full_scale: tuple[float, float, float] = DEFAULT_FULL_SCALE
    compensate_age: bool = False  # add the TIMESYNC-measured state age to the predictor's horizon
    heartbeat_timeout: float = 30.0  # s to wait for the vehicle at start
    vehicle_id: str = "1"  # telemetry key auv/<vehicle_id>/...
    zenoh: ZenohSettings = field(default_factory=ZenohSettings)

    def __post_init__(self) -> None:
        if not (self.rate_hz > 0 and math.isfinite(self.rate_hz)):
            raise ValueError(f"control rate must be positive, got {self.rate_hz}")
        if not self.stale_timeout > 0:
            raise ValueError(f"stale timeout must be positive, got {self.stale_timeout}")
        if not 1 <= self.sysid <= 255:
            raise ValueError(f"system id must be 1..255, got {self.sysid}")
        if any(not s > 0 for s in self.full_scale):
            raise ValueError(f"full scale must be positive, got {self.full_scale}")

    @property
    def control_period(self) -> float:
        return 1.0 / self.rate_hz


def load_config_file(path: Path) -> dict[str, object]:
    """Settings from a TOML file: the same names as the command-line options, `[zenoh]` as a table."""
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"config file {path} does not exist") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"config file {path} is not valid TOML: {exc}") from None
    known = {f.name for f in dataclasses.fields(ServiceConfig)}
    unknown = set(data) - known
    if unknown:
        raise ValueError(f"config file {path}: unknown settings {', '.join(sorted(unknown))}")
    if "zenoh" in data:
        zknown = {f.name for f in dataclasses.fields(ZenohSettings)}
        z = data["zenoh"]
        if not isinstance(z, dict) or set(z) - zknown:
            raise ValueError(f"config file {path}: [zenoh] takes {', '.join(sorted(zknown))}")
        data["zenoh"] = ZenohSettings(**{k: tuple(v) if isinstance(v, list) else v for k, v in z.items()})
    for key in ("full_scale",):
        if key in data:
            data[key] = tuple(data[key])  # type: ignore[arg-type]
    if "out" in data:
        data["out"] = Path(str(data["out"]))
    return data
