"""`auv-npc bench soak`: SITL + service in realtime for a long time (1 h by default, 20 Hz), the service's
resident memory sampled from /proc as it flies; the slope of RSS over time (least squares, after a warm-up)
says whether it leaks. Prints a line per sample interval and the table; writes bench.json and bench.md."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from auv_npc.harness.bench_report import measure_table, write_report
from auv_npc.harness.launch import SITL_GRACE_S, ProcessFailed, free_tcp_port, read_json, start_pair

WARM_UP_S = 120.0  # the first minutes hold the compiler's one-off allocations: not counted in the slope
TARGET_SLOPE_MB_PER_H = 1.0  # "flat": under a megabyte an hour


def rss_mb(pid: int) -> float | None:
    """VmRSS of a live process, MB (None once it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def slope_mb_per_h(t_s: np.ndarray, rss: np.ndarray) -> float:
    """Least-squares slope of RSS against time, MB per hour."""
    if len(t_s) < 2:
        raise ValueError("a slope needs at least two samples after the warm-up")
    return float(np.polyfit(t_s / 3600.0, rss, 1)[0])


def soak(out: Path, seconds: float, rate: float, every: float) -> dict[str, object]:
    out.mkdir(parents=True, exist_ok=True)
    serve = ["--arm", "--rate", f"{rate:g}", "--duration", f"{seconds:g}", "--out", str(out)]
    # telemetry on as deployed, on a Zenoh endpoint of its own: an hour on the loopback hub would feed every
    # recorder and test started beside it on this machine
    serve += ["--zenoh-listen", f"tcp/127.0.0.1:{free_tcp_port()}"]
    sitl, service = start_pair(out, ["--clock", "realtime"], serve)
    samples: list[tuple[float, float]] = []
    t0 = time.monotonic()
    try:
        while service.popen.poll() is None:
            value = rss_mb(service.popen.pid)
            if value is not None:
                elapsed = time.monotonic() - t0
                samples.append((elapsed, value))
                print(f"  {elapsed / 60:6.1f} min  service RSS {value:7.1f} MB", flush=True)
            time.sleep(every)
        if service.popen.returncode != 0:
            raise ProcessFailed(f"service exited with {service.popen.returncode}:\n{service.text()[-3000:]}")
        time.sleep(SITL_GRACE_S)
    finally:
        sitl.stop()
        service.stop()
    t = np.array([s[0] for s in samples])
    rss = np.array([s[1] for s in samples])
    warm = t >= min(WARM_UP_S, seconds / 4)
    metrics = read_json(out / "latest" / "metrics.json")  # the run's own folder
    return {
        "seconds": seconds,
        "rate_hz": rate,
        "samples": samples,
        "rss_start_mb": float(rss[warm][0]),
        "rss_end_mb": float(rss[-1]),
        "rss_max_mb": float(rss.max()),
        "slope_mb_per_h": slope_mb_per_h(t[warm], rss[warm]),
        "rms_position_m": metrics.get("rms_position_m"),
        "states": metrics.get("states_received"),
        "commands": metrics.get("commands_sent"),
    }


def run_bench_soak(args: argparse.Namespace) -> int:
    seconds = args.minutes * 60.0
    print(f"soak: {args.minutes:g} min realtime at {args.rate:g} Hz, RSS every {args.every:g} s", flush=True)
    r = soak(Path(args.out), seconds, args.rate, args.every)
    rss = f"{r['rss_start_mb']:.1f} / {r['rss_end_mb']:.1f} / {r['rss_max_mb']:.1f} MB"
    slope = f"{r['slope_mb_per_h']:+.2f} MB/h"
    rows = [
        ("service RSS after the warm-up / at the end / peak", rss, "< 150 MB"),
        ("RSS slope (least squares)", slope, f"abs(slope) < {TARGET_SLOPE_MB_PER_H:g} MB/h"),
        ("states / commands", f"{r['states']} / {r['commands']}", "-"),
    ]
    write_report(Path(args.out), r, measure_table(rows))
    return 0
