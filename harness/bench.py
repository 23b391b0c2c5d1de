"""`auv-npc bench control`: the presets side by side on Example 5, a delay sweep, and the step time."""

from __future__ import annotations

import argparse
from pathlib import Path

from auv_npc.harness.bench_report import write_report
from auv_npc.harness.commands import run_offline

PRESET_ORDER = ("paper", "anchored", "default", "none", "oracle")
SWEEP_PRESETS = ("default", "anchored", "none", "oracle")
SWEEP_DELAYS = (0.0, 0.5, 1.0, 2.0, 3.0, 4.0)
# oracle only where it answers a question: is the d = 4 s failure the model's or the control law's?
ORACLE_SWEEP_DELAYS = (4.0,)
COLUMNS = (
    ("preset", "preset", "{}"),
    ("delay_s", "d [s]", "{:g}"),
    ("diverged", "diverged", "{}"),
    ("diverged_at_s", "diverged at [s]", "{:.1f}"),
    ("rms_position_m", "rms pos [m]", "{:.4f}"),
    ("rms_heading_deg", "rms heading [deg]", "{:.3f}"),
    ("max_position_error_m", "max pos [m]", "{:.4f}"),
    ("settle_time_s", "settle [s]", "{:.1f}"),
    ("peak_wrench", "peak |X|, |Y|, |N|", "{}"),
    ("step_time_us_median", "step p50 [us]", "{:.0f}"),
    ("step_time_us_p99", "step p99 [us]", "{:.0f}"),
    ("command_time_us_median", "command p50 [us]", "{:.0f}"),
)


def _cell(row: dict[str, object], key: str, fmt: str) -> str:
    value = row.get(key)
    if value is None:
        return "-"
    if key == "peak_wrench":
        return ", ".join(f"{v:.3g}" for v in value)  # type: ignore[union-attr]
    return fmt.format(value)


def markdown_table(rows: list[dict[str, object]]) -> str:
    head = "| " + " | ".join(title for _, title, _ in COLUMNS) + " |"
    rule = "|" + "|".join("---" for _ in COLUMNS) + "|"
    body = ["| " + " | ".join(_cell(r, k, f) for k, _, f in COLUMNS) + " |" for r in rows]
    return "\n".join([head, rule, *body])


def run_bench(args: argparse.Namespace) -> int:
    if args.bench == "telemetry":
        from auv_npc.harness.bench_telemetry import run_bench_telemetry

        return run_bench_telemetry(args)
    if args.bench == "robustness":
        from auv_npc.harness.bench_robustness import run_bench_robustness

        return run_bench_robustness(args)
    if args.bench == "soak":
        from auv_npc.harness.bench_soak import run_bench_soak

        return run_bench_soak(args)
    if args.bench == "manoeuvre":
        from auv_npc.harness.bench_manoeuvre import run_bench_manoeuvre

        return run_bench_manoeuvre(args)
    if args.bench == "loop":
        from auv_npc.harness.bench_loop import run_bench_loop

        return run_bench_loop(args)
    if args.bench != "control":
        raise ValueError(f"unknown benchmark {args.bench!r}")
    runs: list[tuple[str, float]] = [(p, 2.0) for p in PRESET_ORDER]
    runs += [(p, d) for p in SWEEP_PRESETS[:3] for d in SWEEP_DELAYS if d != 2.0]
    runs += [("oracle", d) for d in ORACLE_SWEEP_DELAYS]
    rows: list[dict[str, object]] = []
    for i, (label, delay) in enumerate(runs, 1):
        print(f"[{i}/{len(runs)}] {label} d = {delay:g} s ...", flush=True)
        metrics = run_offline(label, delay, args.duration, "paper-circle", show_progress=False).metrics()
        metrics.pop("config")
        rows.append(metrics)
    presets = rows[: len(PRESET_ORDER)]
    sweep = sorted(
        (r for r in rows if r["preset"] in SWEEP_PRESETS[:3] or r["delay_s"] in ORACLE_SWEEP_DELAYS),
        key=lambda r: (SWEEP_PRESETS.index(str(r["preset"])), float(r["delay_s"])),  # type: ignore[arg-type]
    )
    default = next(r for r in presets if r["preset"] == "default")
    default_d4 = next(r for r in sweep if r["preset"] == "default" and r["delay_s"] == 4.0)
    text = "\n".join(
        [
            "## Presets on Example 5, d = 2 s",
            "",
            markdown_table(presets),
            "",
            "## Delay sweep",
            "",
            markdown_table(sweep),
            "",
            "Controller step time (default, ts = 0.05 s; command + learn, of which command is the critical "
            f"path): d = 2 s median {default['step_time_us_median']:.0f} us, "
            f"p99 {default['step_time_us_p99']:.0f} us, command median "
            f"{default['command_time_us_median']:.0f} us (target: median < 200 us); d = 4 s median "
            f"{default_d4['step_time_us_median']:.0f} us, p99 {default_d4['step_time_us_p99']:.0f} us.",
            "The paper preset, taken literally, "
            + (
                f"diverges (at {presets[0]['diverged_at_s']:.1f} s)."
                if presets[0]["diverged"]
                else "does not diverge."
            ),
        ]
    )
    write_report(Path(args.out), {"presets": presets, "sweep": sweep}, text)
    return 0
