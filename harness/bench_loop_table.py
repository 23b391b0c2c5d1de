"""`auv-npc bench loop`'s figures: the medians of its alternated runs, and the table it prints with the
issue's targets beside them."""

from __future__ import annotations

import statistics

TARGET_SPEED_ON, TARGET_SPEED_OFF = 200.0, 250.0
TARGET_P99_RATIO, TARGET_P50_EXTRA_US = 1.3, 100.0
WARM_SPIN = "0.002"  # s: the rehearsal comes 1 ms before the state is due, and states jitter
SERVICE_VARIANTS = {  # the service's realtime variants beside the one as it comes, as the table names them
    "spin": f"with --warm-spin {WARM_SPIN} (opt-in)",
    "aot": "kernels built ahead of time",
}


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(float(r[key]) for r in runs)


def _cpu(runs: list[dict], key: str) -> float | None:
    """The median CPU time of the runs that have one (a run whose telemetry did not start has none)."""
    known = [float(r[key]) for r in runs if r[key] is not None]
    return statistics.median(known) if known else None


def _seconds(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def summarise(lock: dict, latency: dict, help_s: float) -> dict[str, object]:
    result: dict[str, object] = {"lockstep": lock, "realtime": latency, "help_s": help_s}
    for mode in ("off", "on", "aot", "echo"):
        result[f"lockstep_speed_x_{mode}"] = _median(lock[mode], "speed_x")
    result["lockstep_recorded_all"] = all(r["recorded"] == r["published"] for r in lock["on"])
    result["lockstep_worker_cpu_s"] = _cpu(lock["on"], "worker_cpu_s")
    result["lockstep_recorder_cpu_s"] = _cpu(lock["on"], "recorder_cpu_s")
    for rate, runs in latency.items():
        s50, e50 = _median(runs["service"], "p50"), _median(runs["echo"], "p50")
        s99, e99 = _median(runs["service"], "p99"), _median(runs["echo"], "p99")
        figures = {
            "service_p50": s50,
            "echo_p50": e50,
            "service_p99": s99,
            "echo_p99": e99,
            "p99_ratio": s99 / e99,
            "p50_extra_us": s50 - e50,
        }
        for variant in SERVICE_VARIANTS:
            v50, v99 = _median(runs[variant], "p50"), _median(runs[variant], "p99")
            figures[f"{variant}_p50"], figures[f"{variant}_p99"] = v50, v99
            figures[f"{variant}_p99_ratio"], figures[f"{variant}_p50_extra_us"] = v99 / e99, v50 - e50
        result[f"rt{rate}"] = figures
    for variant, key in (("service", "service_peak_rss_mb"), ("aot", "service_peak_rss_mb_aot")):
        result[key] = max(float(r["rss_mb"]) for runs in latency.values() for r in runs[variant])
    result["aot_numba_loaded"] = any(r["numba_loaded"] for runs in latency.values() for r in runs["aot"])
    return result


def _runs(runs: list[dict]) -> str:
    missed = sum(int(x["missed"]) for x in runs)
    return ", ".join(f"{x['speed_x']:.0f}" for x in runs) + f"; {missed} missed deadlines"


def rows(r: dict) -> list[tuple[str, str, str]]:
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
            "  CPU time of the telemetry worker, of the recorder",
            f"medians {_seconds(r['lockstep_worker_cpu_s'])} s, "
            f"{_seconds(r['lockstep_recorder_cpu_s'])} s (runs "
            + ", ".join(f"{_seconds(x['worker_cpu_s'])}/{_seconds(x['recorder_cpu_s'])}" for x in lock["on"])
            + ")",
            "-",
        ),
        (
            "  telemetry off, kernels built ahead of time",
            f"median {r['lockstep_speed_x_aot']:.0f}x (runs {_runs(lock['aot'])})",
            f">= {TARGET_SPEED_OFF:.0f}x",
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
        for variant, label in SERVICE_VARIANTS.items():
            rows.append(
                (
                    f"  {label}, {rate} Hz",
                    f"p50 {x[f'{variant}_p50']:.0f} us, p99 {x[f'{variant}_p99']:.0f} us: "
                    f"p99 x{x[f'{variant}_p99_ratio']:.2f}, p50 +{x[f'{variant}_p50_extra_us']:.0f} us",
                    f"<= x{TARGET_P99_RATIO}, <= +{TARGET_P50_EXTRA_US:.0f} us",
                )
            )
    jit = f"{r['service_peak_rss_mb']:.0f} MB"
    rows.append(("service peak RSS (realtime runs, numba's JIT)", jit, "< 150 MB"))
    built = (
        f"{r['service_peak_rss_mb_aot']:.0f} MB (numba loaded: {r['aot_numba_loaded']})"
        if not r["kernels_not_built"]
        else f"not built ({r['kernels_not_built']}): these runs had numba's JIT"
    )
    rows.append(("  kernels built ahead of time (auv-npc kernels build)", built, "< 150 MB"))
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
