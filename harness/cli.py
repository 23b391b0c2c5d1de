"""The harness's subcommands: simulate (the offline loop), demo (the embedded set-up), bench."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from auv_npc.harness.cli_plant import (
    add_plant_options,
    add_simulate_sensing_options,
    non_negative,
    positive,
)
from auv_npc.harness.scenarios import SCENARIOS
from auv_npc.service.settings import PRESET_NAMES
from auv_npc.settings.output_paths import ready_folder


def _add_out(parser: Any, default: str) -> None:
    """Every command's output folder, said the same way."""
    parser.add_argument("--out", default=default, metavar="DIR", help="output folder (default: %(default)s)")


def _simulate(args: argparse.Namespace) -> int:
    from auv_npc.harness.commands import run_simulate

    return run_simulate(args)  # each run_* makes --out ready once its own options are checked


def _demo(args: argparse.Namespace) -> int:
    from auv_npc.harness.commands import run_demo

    return run_demo(args)


def _bench(args: argparse.Namespace) -> int:
    from auv_npc.harness.bench import run_bench

    ready_folder(Path(args.out))
    return run_bench(args)


def add_parsers(sub: Any) -> None:
    from auv_npc.harness import mavlink_router

    _add_simulate_parser(sub)
    _add_demo_parser(sub)
    mavlink_router.add_parser(sub)
    p = sub.add_parser(
        "bench", help="benchmarks that print figures: control, loop, telemetry, robustness, manoeuvre, soak"
    )
    bench = p.add_subparsers(dest="bench", required=True, metavar="WHAT")
    _add_bench_control_parser(bench)
    _add_bench_loop_parser(bench)
    _add_bench_telemetry_parser(bench)
    _add_bench_robustness_parser(bench)
    _add_bench_soak_parser(bench)
    b = bench.add_parser(
        "manoeuvre",
        help="a lawnmower and speed and yaw-rate steps on bluerov2-heavy, scored over their transients: "
        "default-linear against default and default-current, on ideal actuators, the ArduSub chain, moving "
        "water, a tether and dvl-usbl navigation",
        description="Flies the lawnmower and the steps mission (harness/missions/steps.toml) offline for "
        "each plant x delay x preset and writes the RMS and max position error after the first leg, in the "
        "turns, on the straights and in the speed changes: bench.json, bench.md and manoeuvre.png.",
    )
    _add_out(b, "runs/bench-manoeuvre")
    b.set_defaults(handler=_bench)


def _add_bench_soak_parser(bench: Any) -> None:
    b = bench.add_parser(
        "soak",
        help="SITL + service in realtime for an hour: the service's RSS over time and its slope",
        description="Flies the SITL in realtime at --rate for --minutes, samples the service's resident "
        "memory every --every seconds; prints the slope (MB/h), writes bench.json and bench.md.",
    )
    _add_out(b, "runs/bench-soak")
    b.add_argument("--minutes", type=positive, default=60.0, help="length of the soak (default: %(default)s)")
    b.add_argument(
        "--rate", type=positive, default=20.0, metavar="HZ", help="control rate (default: %(default)s)"
    )
    b.add_argument("--every", type=positive, default=30.0, metavar="SECONDS", help="RSS sample interval")
    b.set_defaults(handler=_bench)


def _add_simulate_parser(sub: Any) -> None:
    p = sub.add_parser(
        "simulate",
        help="offline closed loop: controller + vehicle model + delay line, no network",
        description="Fly a scenario offline at full speed and write metrics.json and the paper's "
        "three figures (errors.png, wrench.png, path.png) to --out.",
    )
    p.add_argument(
        "--preset",
        choices=sorted(PRESET_NAMES),
        default=None,
        help="controller preset (docs/controller.md; default: the --profile's controller, else default); "
        "none/oracle are anchored with that predictor",
    )
    p.add_argument("--scenario", choices=sorted(SCENARIOS), default="paper-circle")
    p.add_argument(
        "--delay",
        type=non_negative,
        default=None,
        metavar="SECONDS",
        help="input delay d (default: the scenario's, 2 s); a multiple of the 0.05 s control period",
    )
    p.add_argument(
        "--duration",
        type=positive,
        default=None,
        metavar="SECONDS",
        help="simulated time (default: the scenario's, 400 s)",
    )
    _add_out(p, "runs/simulate")
    add_plant_options(p)
    add_simulate_sensing_options(p)
    p.set_defaults(handler=_simulate)


def _add_demo_parser(sub: Any) -> None:
    p = sub.add_parser(
        "demo",
        help="the README demo: Example 5 end to end, results in runs/demo",
        description="Runs the embedded default set-up on loopback and writes metrics and figures.",
    )
    _add_out(p, "runs/demo")
    p.set_defaults(handler=_demo)


def _add_bench_control_parser(bench: Any) -> None:
    b = bench.add_parser(
        "control",
        help="presets side by side on Example 5, a delay sweep, and the step time",
        description="paper/anchored/default/none/oracle at d = 2 s, default, anchored and none at d in "
        "{0, 0.5, 1, 2, 3, 4} s; prints a table, writes bench.json and bench.md.",
    )
    _add_out(b, "runs/bench-control")
    b.add_argument(
        "--duration",
        type=positive,
        default=None,
        metavar="SECONDS",
        help="simulated time per run (default: the scenario's, 400 s)",
    )
    b.set_defaults(handler=_bench)


def _add_bench_loop_parser(bench: Any) -> None:
    b = bench.add_parser(
        "loop",
        help="SITL + service over MAVLink: lockstep speed, latency against a bare echo, RSS, --help time",
        description="Builds the kernels ahead of time (into --out), flies Example 5 in lockstep with "
        "telemetry off, on (with a recorder), and off with the build, and with a bare-echo peer in the "
        "service's place (the floor), then the state-in -> command-out latency at 50 and 20 Hz in realtime, "
        "the service (as it comes, with no warm-up, with the build) and a bare-echo peer alternated, with "
        "the CPU a state of each and the warm-up's gain against the run without it; "
        "prints a table, writes bench.json and bench.md.",
    )
    _add_out(b, "runs/bench-loop")
    b.add_argument(
        "--realtime-seconds",
        type=positive,
        default=15.0,
        metavar="SECONDS",
        help="length of each realtime run (default: %(default)s)",
    )
    b.add_argument(
        "--repeats", type=int, default=3, metavar="N", help="runs of each kind (default: %(default)s)"
    )
    b.set_defaults(handler=_bench)


def _add_bench_telemetry_parser(bench: Any) -> None:
    b = bench.add_parser(
        "telemetry",
        help="recorder throughput, and loop latency with telemetry on vs off",
        description="Publishes --messages records into a recorder (no loss allowed), then flies "
        "Example 5 in lockstep with telemetry off and on, alternated; prints the p99 ratio.",
    )
    _add_out(b, "runs/bench-telemetry")
    b.add_argument("--messages", type=int, default=200_000, help="messages for the throughput test")
    b.set_defaults(handler=_bench)


def _add_bench_robustness_parser(bench: argparse._SubParsersAction) -> None:
    b = bench.add_parser(
        "robustness",
        help="a campaign over delay x plant scale, current, noise, fidelity: json, table, heat maps",
        description="Flies Example 5 offline over three grids (delay x parameter scale, current "
        "magnitude x direction, noise level x delay; several seeds where noise is on) and the BlueROV2 "
        "Heavy's lawnmower over a fourth (delay x navigation x actuators x water) for each preset, on every "
        "local core or a Dask cluster; writes robustness.json, robustness.md and heat maps.",
    )
    _add_out(b, "runs/bench-robustness")
    b.add_argument("--quick", action="store_true", help="a 3 x 3 sub-grid, 2 seeds, 200 s runs: minutes")
    b.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler, e.g. tcp://host:8786"
    )
    b.add_argument("--workers", type=int, default=None, help="local processes (default: every core)")
    b.add_argument(
        "--presets", nargs="*", default=None, metavar="NAME", help="default: default anchored none"
    )
    for flag, what in (
        ("--delays", "input delays d of the delay x scale map, s"),
        ("--scales", "plant parameter scales"),
        ("--currents", "current magnitudes, m/s"),
        ("--directions", "directions the current flows to, deg (0 north, 90 east)"),
        ("--noise-levels", "noise levels, times 0.05 m, 0.5 deg, 0.02 m/s, 0.2 deg/s"),
        ("--noise-delays", "input delays of the noise map, s"),
        ("--fidelity-delays", "input delays of the fidelity map (the Heavy's lawnmower), s"),
    ):
        b.add_argument(flag, type=float, nargs="*", default=None, metavar="X", help=what)
    b.add_argument(
        "--maps", nargs="*", default=None, metavar="MAP", help="delay_scale current noise fidelity"
    )
    b.add_argument("--seeds", type=int, default=None, help="seeds per noisy cell (default 3; --quick 2)")
    b.add_argument("--duration", type=positive, default=None, metavar="SECONDS", help="per run (default 400)")
    b.set_defaults(handler=_bench)
