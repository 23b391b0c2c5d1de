"""`auv-npc serve`: its options come from the service's settings declarations."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(sub: Any) -> argparse.ArgumentParser:
    from auv_npc.service.settings import add_serve_options

    p = sub.add_parser(
        "serve",
        help="the guidance service: flies a vehicle over MAVLink",
        description="Connect to a vehicle (or the SITL), check it, and fly the mission with the NN "
        "predictive controller. Never arms unless told to (--arm, or arm = true in the config file); "
        "neutral on stale state and on exit; no MANUAL_CONTROL at all while not engaged. Settings come "
        "from --config FILE (TOML: the settings' names, as in deploy/serve.toml, which some options spell "
        "otherwise, e.g. rate_hz for --rate) with the command line on top.",
    )
    add_serve_options(p)
    p.set_defaults(handler=run)
    return p


def run(args: argparse.Namespace) -> int:
    import dataclasses

    from auv_npc.protocol.output_paths import new_run_folder
    from auv_npc.service.events import EventLog
    from auv_npc.service.run import serve
    from auv_npc.service.settings import config_from_args

    config = config_from_args(args)  # every value is checked before the link opens, and the folder made
    if config.out is not None:  # this run's own folder in it, `latest` pointing there: no run overwritten
        config = dataclasses.replace(config, out=new_run_folder(config.out))
    return serve(config, EventLog())
