"""`auv-npc serve` from the command line."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from service.app import ServiceApp
from service.config import ServiceConfig, load_config_file
from service.events import EventLog

# command-line option -> ServiceConfig field
OPTION_FIELDS = {
    "mavlink": "mavlink",
    "preset": "preset",
    "delay": "delay",
    "scenario": "scenario",
    "arm": "arm",
    "duration": "duration",
    "out": "out",
    "sysid": "sysid",
    "rate": "rate_hz",
    "stale_timeout": "stale_timeout",
    "compensate_age": "compensate_age",
}


def config_from_args(args: argparse.Namespace) -> ServiceConfig:
    values: dict[str, object] = {}
    if args.config:
        values.update(load_config_file(Path(args.config)))
    for option, name in OPTION_FIELDS.items():
        value = getattr(args, option, None)
        if value is not None:
            values[name] = Path(value) if name == "out" else value
    known = {f.name for f in dataclasses.fields(ServiceConfig)}
    return ServiceConfig(**{k: v for k, v in values.items() if k in known})  # type: ignore[arg-type]


def run_serve(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    return ServiceApp(config, EventLog()).run()
