"""`auv-npc bench loop`: lockstep speed (telemetry off, and on with a recorder keeping every message, each
beside the SITL with a bare-echo peer: the floor the machine allows at the time), the state-in -> command-out
latency in realtime against the bare-echo peer measured beside it (the service as it comes, and with the
opt-in --warm-spin), the service's RSS, and the time `auv-npc --help` takes. Runs are alternated and
repeated; medians are the figures."""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

from auv_npc.harness.bench_report import measure_table, write_report
from auv_npc.harness.launch import (
    CLI,
    fly,
    free_tcp_port,
    free_udp_port,
    read_json,
    start,
    start_recorder,
    stop_recorder,
)
from auv_npc.shore.mcapio import read as read_mcap

TARGET_SPEED_ON, TARGET_SPEED_OFF = 200.0, 250.0
TARGET_P99_RATIO, TARGET_P50_EXTRA_US = 1.3, 100.0
MISSION = "400"
LOCKSTEP_RATE = "20"  # Hz: the service's default, given to the service and to the echo alike
ECHO_LOCKSTEP_TIMEOUT_S = 120.0
WARM_SPIN = "0.002"  # s: the rehearsal comes 1 ms before the state is due, and states jitter
ECHO = [sys.executable, "-m", "auv_npc.harness.echo_peer"]


def _lockstep(out: Path, telemetry: bool) -> dict[str, object]:
    sitl_args = ["--clock", "lockstep", "--duration", MISSION]
    serve = ["--arm", "--duration", MISSION, "--rate", LOCKSTEP_RATE]
    if not telemetry:
        _, sitl = fly(out, sitl_args, [*serve, "--no-telemetry"])
        return {"speed_x": sitl["speed_x"], "missed": sitl["missed_deadlines"]}
    endpoint = f"tcp/127.0.0.1:{free_tcp_port()}"
    rec = start_recorder(out / "run.mcap", "--zenoh-listen", endpoint)
    try:
        metrics, sitl = fly(out, sitl_args, [*serve, "--zenoh-connect", endpoint])
    finally:
        stop_recorder(rec)
    recorded = len(read_mcap(out / "run.mcap").messages)
    return {
        "speed_x": sitl["speed_x"],
        "missed": sitl["missed_deadlines"],
        "recorded": recorded,
        "published": metrics["telemetry_published"],
    }


def _service_latency(out: Path, rate: float, seconds: float, *extra: str) -> dict[str, float]:
    metrics, _ = fly(
        out,
        ["--clock", "realtime"],
        ["--arm", "--rate", f"{rate:g}", "--duration", f"{seconds:g}", "--no-telemetry", *extra],
    )
    return {
        "p50": float(metrics["latency_us_p50"]),
        "p99": float(metrics["latency_us_p99"]),  # type: ignore[arg-type]
        "rss_mb": float(metrics["peak_rss_mb"]),
    }  # type: ignore[arg-type]


def _interpreted_rss(out: Path) -> float:
    """The service's peak RSS with its kernels interpreted (NUMBA_DISABLE_JIT=1: no compiler loaded for them;
    its steps are then milliseconds, so only the memory figure means anything)."""
    metrics, _ = fly(
        out,
        ["--clock", "lockstep", "--duration", "20"],
        ["--arm", "--duration", "20", "--no-telemetry"],
        service_env={"NUMBA_DISABLE_JIT": "1"},
    )
    return float(metrics["peak_rss_mb"])  # type: ignore[arg-type]


def _run_echo(
    out: Path, sitl_args: list[str], echo_args: list[str], seconds: float, sitl_ends: bool = False
) -> dict[str, object]:
    """The SITL with the bare-echo peer in the service's place for up to `seconds`: the echo's report
    (`sitl_ends`: the SITL's mission ends on its own; wait for it to write sitl.json)."""
    out.mkdir(parents=True, exist_ok=True)
    port = free_udp_port()
    sitl = start(
        ["sitl", "--mavlink", f"udpout:127.0.0.1:{port}", "--out", str(out), *sitl_args], out / "sitl.log"
    )
    try:
        cmd = [*ECHO, "--mavlink", f"udpin:127.0.0.1:{port}", "--out", str(out / "echo.json"), *echo_args]
        subprocess.run(cmd, check=True, timeout=seconds + 120)
        if sitl_ends:
            sitl.wait(60)
    finally:
        sitl.stop()
    return read_json(out / "echo.json")


def _echo_latency(out: Path, rate: float, seconds: float) -> dict[str, float]:
    e = _run_echo(out, [], ["--rate", f"{rate:g}", "--duration", f"{seconds:g}"], seconds)
    return {"p50": float(e["latency_us_p50"]), "p99": float(e["latency_us_p99"])}  # type: ignore[arg-type]


def _echo_lockstep(out: Path) -> dict[str, object]:
    """The lockstep floor: the same mission with a peer that answers each state at once and computes
    nothing, so the speed is what the SITL and the wire allow on this machine now."""
    states = round(float(MISSION) * float(LOCKSTEP_RATE)) + 1
    limit = ECHO_LOCKSTEP_TIMEOUT_S
    echo_args = ["--rate", LOCKSTEP_RATE, "--states", str(states), "--duration", f"{limit:g}"]
    _run_echo(out, ["--clock", "lockstep", "--duration", MISSION], echo_args, limit, sitl_ends=True)
    sitl = read_json(out / "sitl.json")
    return {"speed_x": sitl["speed_x"], "missed": sitl["missed_deadlines"]}


def _help_time() -> float:
    runs = []
    for _ in range(5):
        t0 = time.perf_counter()
        subprocess.run([*CLI, "--help"], check=True, capture_output=True)
        runs.append(time.perf_counter() - t0)
    return statistics.median(runs)


def run_bench_loop(args: argparse.Namespace) -> int:
    out, repeats, seconds = Path(args.out), args.repeats, args.realtime_seconds
    steps = 3 * repeats + 2 * 3 * repeats + 2
    n = 0

    def step(what: str) -> None:
        nonlocal n
        n += 1
        print(f"[{n}/{steps}] {what} ...", flush=True)

    lock: dict[str, list[dict[str, object]]] = {"off": [], "on": [], "echo": []}
    for i in range(repeats):
        for mode in ("off", "on"):
            step(f"lockstep Example 5, {MISSION} s, telemetry {'on, a recorder' if mode == 'on' else 'off'}")
            lock[mode].append(_lockstep(out / f"lockstep-{mode}-{i + 1}", mode == "on"))
        step(f"lockstep Example 5, {MISSION} s: the bare-echo peer")
        lock["echo"].append(_echo_lockstep(out / f"lockstep-echo-{i + 1}"))
    latency: dict[str, dict[str, list[dict[str, float]]]] = {}
    for rate in (50.0, 20.0):
        runs: dict[str, list[dict[str, float]]] = {"service": [], "spin": [], "echo": []}
        for i in range(repeats):
            step(f"realtime {rate:g} Hz, {seconds:g} s: the service")
            runs["service"].append(_service_latency(out / f"rt{rate:g}-service-{i + 1}", rate, seconds))
            step(f"realtime {rate:g} Hz, {seconds:g} s: the service with --warm-spin {WARM_SPIN}")
            spin_out = out / f"rt{rate:g}-spin-{i + 1}"
            runs["spin"].append(_service_latency(spin_out, rate, seconds, "--warm-spin", WARM_SPIN))
            step(f"realtime {rate:g} Hz, {seconds:g} s: the bare-echo peer")
            runs["echo"].append(_echo_latency(out / f"rt{rate:g}-echo-{i + 1}", rate, seconds))
        latency[f"{rate:g}"] = runs
    step("the service with its kernels interpreted, for its RSS")
    interpreted_rss = _interpreted_rss(out / "interpreted")
    step("auv-npc --help, 5 times")
    result = _summarise(lock, latency, _help_time())
    result["service_peak_rss_mb_interpreted"] = interpreted_rss
    write_report(out, result, measure_table(_rows(result)))
    return 0


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(float(r[key]) for r in runs)


def _summarise(lock: dict, latency: dict, help_s: float) -> dict[str, object]:
    result: dict[str, object] = {"lockstep": lock, "realtime": latency, "help_s": help_s}
    for mode in ("off", "on", "echo"):
        result[f"lockstep_speed_x_{mode}"] = _median(lock[mode], "speed_x")
    result["lockstep_recorded_all"] = all(r["recorded"] == r["published"] for r in lock["on"])
    for rate, runs in latency.items():
        s50, e50 = _median(runs["service"], "p50"), _median(runs["echo"], "p50")
        s99, e99 = _median(runs["service"], "p99"), _median(runs["echo"], "p99")
        w50, w99 = _median(runs["spin"], "p50"), _median(runs["spin"], "p99")
        result[f"rt{rate}"] = {
            "service_p50": s50,
            "echo_p50": e50,
            "service_p99": s99,
            "echo_p99": e99,
            "p99_ratio": s99 / e99,
            "p50_extra_us": s50 - e50,
            "spin_p50": w50,
            "spin_p99": w99,
            "spin_p99_ratio": w99 / e99,
            "spin_p50_extra_us": w50 - e50,
        }
    result["service_peak_rss_mb"] = max(r["rss_mb"] for runs in latency.values() for r in runs["service"])
    return result


def _runs(runs: list[dict]) -> str:
    missed = sum(int(x["missed"]) for x in runs)
    return ", ".join(f"{x['speed_x']:.0f}" for x in runs) + f"; {missed} missed deadlines"


def _rows(r: dict) -> list[tuple[str, str, str]]:
    lock = r["lockstep"]
    rows = [
        (
            "lockstep speed, telemetry off",
            f"median {r['lockstep_speed_x_off']:.0f}x (runs {_runs(lock['off'])})",
            f">= {TARGET_SPEED_OFF:.0f}x",
        ),
        (
            "lockstep speed, telemetry on + recorder",
            f"median {r['lockstep_speed_x_on']:.0f}x (runs "
            f"{_runs(lock['on'])}); recorded = published: "
            f"{r['lockstep_recorded_all']}",
            f">= {TARGET_SPEED_ON:.0f}x, every message",
        ),
        (
            "  the floor: the SITL with the bare echo",
            f"median {r['lockstep_speed_x_echo']:.0f}x (runs {_runs(lock['echo'])}); the service at "
            f"{r['lockstep_speed_x_off'] / r['lockstep_speed_x_echo']:.2f} of it, "
            f"{r['lockstep_speed_x_on'] / r['lockstep_speed_x_echo']:.2f} with telemetry",
            "-",
        ),
    ]
    for rate in ("50", "20"):
        x = r[f"rt{rate}"]
        rows.append(
            (
                f"state-in -> command-out, {rate} Hz realtime",
                f"service p50 {x['service_p50']:.0f} us, p99 "
                f"{x['service_p99']:.0f} us; bare echo p50 {x['echo_p50']:.0f} us, "
                f"p99 {x['echo_p99']:.0f} us",
                "-",
            )
        )
        rows.append(
            (
                f"  ratio to the bare echo, {rate} Hz",
                f"p99 x{x['p99_ratio']:.2f}, p50 +{x['p50_extra_us']:.0f} us",
                f"<= x{TARGET_P99_RATIO}, <= +{TARGET_P50_EXTRA_US:.0f} us",
            )
        )
        rows.append(
            (
                f"  with --warm-spin {WARM_SPIN} (opt-in), {rate} Hz",
                f"p50 {x['spin_p50']:.0f} us, p99 {x['spin_p99']:.0f} us: p99 x{x['spin_p99_ratio']:.2f}, "
                f"p50 +{x['spin_p50_extra_us']:.0f} us",
                f"<= x{TARGET_P99_RATIO}, <= +{TARGET_P50_EXTRA_US:.0f} us",
            )
        )
    rows.append(("service peak RSS (realtime runs)", f"{r['service_peak_rss_mb']:.0f} MB", "< 150 MB"))
    rows.append(
        (
            "  the same, kernels interpreted (not flyable)",
            f"{r['service_peak_rss_mb_interpreted']:.0f} MB (the compiled kernels' share: "
            f"{r['service_peak_rss_mb'] - r['service_peak_rss_mb_interpreted']:.0f} MB)",
            "-",
        )
    )
    rows.append(("auv-npc --help", f"{r['help_s'] * 1000:.0f} ms (median of 5)", "< 250 ms"))
    return rows
