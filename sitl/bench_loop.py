"""`auv-npc bench loop`: lockstep speed, state-in -> command-out latency at 50 Hz, and the service's RSS."""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from sitl.launch import fly

TARGET_SPEED_X = 200.0
LOCKSTEP_REPEATS = 3
TARGET_P99_US = 1000.0


def run_bench_loop(args: argparse.Namespace) -> int:
    out = Path(args.out)
    mission = "400"
    speeds: list[float] = []
    lock_metrics: dict[str, object] = {}
    lock_sitl: dict[str, object] = {}
    for i in range(LOCKSTEP_REPEATS):
        # the machine is shared: the median of a few runs is the figure, each run is reported too
        print(f"[{i + 1}/{LOCKSTEP_REPEATS + 1}] lockstep: Example 5, {mission} s, d = 2 s ...", flush=True)
        lock_metrics, lock_sitl = fly(
            out / f"lockstep-{i + 1}",
            ["--clock", "lockstep", "--duration", mission],
            ["--arm", "--duration", mission],
        )
        speeds.append(float(lock_sitl["speed_x"]))  # type: ignore[arg-type]
    seconds = f"{args.realtime_seconds:g}"
    print(
        f"[{LOCKSTEP_REPEATS + 1}/{LOCKSTEP_REPEATS + 1}] realtime: 50 Hz state and control, {seconds} s of "
        "wall time ...",
        flush=True,
    )
    rt_metrics, _ = fly(
        out / "realtime-50hz",
        ["--clock", "realtime", "--duration", seconds],
        ["--arm", "--rate", "50", "--duration", seconds],
    )
    result = {
        "lockstep_speed_x": statistics.median(speeds),
        "lockstep_speed_x_runs": speeds,
        "lockstep_sim_time_s": lock_sitl["sim_time_s"],
        "lockstep_wall_time_s": lock_sitl["stepping_wall_time_s"],
        "lockstep_missed_deadlines": lock_sitl["missed_deadlines"],
        "lockstep_rms_position_m": lock_metrics["rms_position_m"],
        "realtime_50hz_latency_us": {k: rt_metrics[f"latency_us_{k}"] for k in ("p50", "p99", "max")},
        "realtime_50hz_states": rt_metrics["states_received"],
        "realtime_50hz_controller_step_us_p99": rt_metrics["step_time_us_p99"],
        "service_peak_rss_mb": max(float(lock_metrics["peak_rss_mb"]), float(rt_metrics["peak_rss_mb"])),
    }
    lat = result["realtime_50hz_latency_us"]
    rows = [
        (
            "lockstep speed (400 s mission)",
            f"median {result['lockstep_speed_x']:.0f}x real time of "
            f"{', '.join(f'{s:.0f}' for s in speeds)}x; "
            f"{result['lockstep_missed_deadlines']} missed deadlines",
            f">= {TARGET_SPEED_X:.0f}x",
        ),
        (
            "state-in -> command-out, 50 Hz realtime",
            f"p50 {lat['p50']:.0f} us, p99 {lat['p99']:.0f} us, "
            f"max {lat['max']:.0f} us ({result['realtime_50hz_states']} states)",
            f"p99 <= {TARGET_P99_US:.0f} us",
        ),
        ("service peak RSS", f"{result['service_peak_rss_mb']:.0f} MB", "-"),
    ]
    text = "\n".join(
        ["| measure | result | target |", "|---|---|---|", *(f"| {a} | {b} | {c} |" for a, b, c in rows)]
    )
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench.json").write_text(json.dumps(result, indent=2) + "\n")
    (out / "bench.md").write_text(text + "\n")
    print()
    print(text)
    print(f"\nwrote {out / 'bench.json'} and {out / 'bench.md'}")
    return 0
