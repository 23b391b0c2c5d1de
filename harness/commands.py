"""`auv-npc simulate` and `auv-npc demo`: the offline closed loop from the command line."""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from auv_npc.harness.launch import fly, start_recorder, stop_recorder
from auv_npc.harness.offline import PlantOptions, SimResult, simulate, write_outputs
from auv_npc.harness.scenarios import scenario
from auv_npc.service.control.config import ControllerConfig
from auv_npc.service.flight.pilot import controller_config
from auv_npc.service.settings import flown_preset
from auv_npc.settings.output_paths import LATEST, ready_folder
from auv_npc.shore.plot import plot_recording
from auv_npc.sitl.dynamics import Environment, InfanteParams
from auv_npc.sitl.navigation import NavigationSensors
from auv_npc.sitl.sensor_noise import SensorNoise
from auv_npc.sitl.settings import water
from auv_npc.sitl.tether import tether_from
from auv_npc.vehicles.profile import load_profile


def _progress(label: str) -> object:
    def report(fraction: float) -> None:
        print(f"\r  {label}: {100 * fraction:5.1f} %", end="", file=sys.stderr, flush=True)

    return report


def _seconds(value: object) -> str:
    return "never" if value is None else f"{float(value):.1f} s"  # type: ignore[arg-type]


def summary_line(metrics: dict[str, object]) -> str:
    if metrics["diverged"]:
        return (
            f"{metrics['preset']}: DIVERGED at {metrics['diverged_at_s']:.1f} s "
            f"({metrics['divergence_reason']})"
        )
    return (
        # three significant figures: on the nominal plant the errors are ~1e-5 m, which .4f shows as 0
        f"{metrics['preset']}: rms position {metrics['rms_position_m']:.3g} m, "
        f"rms heading {metrics['rms_heading_deg']:.3g} deg, max {metrics['max_position_error_m']:.3g} m, "
        f"settled at {_seconds(metrics['settle_time_s'])}, "
        f"step median {metrics['step_time_us_median']:.0f} us"
    )


def offline_config(
    label: str, delay: float, estimator: bool = True, profile: str = "infante"
) -> ControllerConfig:
    """The preset flown offline; `estimator=False` hands the controller the raw report instead."""
    config = controller_config(label, load_profile(profile), delay)
    return config if estimator else config.replace(estimator=None)


def run_offline(
    label: str,
    delay: float | None,
    duration: float | None,
    scenario_name: str,
    env: Environment | None = None,
    params: InfanteParams | None = None,
    show_progress: bool = True,
    plant: PlantOptions | None = None,
    estimator: bool = True,
    fuse_fixes: bool | None = None,
) -> SimResult:
    sc = scenario(scenario_name)
    vehicle = plant.profile if plant is not None else "infante"
    config = offline_config(label, sc.delay if delay is None else delay, estimator, vehicle)
    return simulate(
        label,
        config,
        sc,
        duration,
        params=params,
        env=env,
        progress=_progress(label) if show_progress else None,  # type: ignore[arg-type]
        plant=plant,
        fuse_fixes=fuse_fixes,
    )


def plant_from_args(args: argparse.Namespace) -> PlantOptions:
    """The simulated plant of `auv-npc simulate`'s options; bad values raise ValueError (exit 2)."""
    env = Environment(
        current_north=args.current[0],
        current_east=args.current[1],
        saturation=tuple(args.thruster_limit) if args.thruster_limit else None,
        thruster_lag=args.thruster_lag,
    )
    noise = SensorNoise.from_values(args.noise) if args.noise is not None else SensorNoise()
    return PlantOptions(
        param_scale=args.param_scale,
        env=env,
        plant_delay=args.plant_delay,
        noise=noise,
        seed=args.seed,
        profile=args.profile,
        actuators=args.actuators,
        thrust_scale=args.thrust_scale,
        water=water(args.water, args.seed),
        tether=tether_from(args.tether),
        navigation=NavigationSensors(kind=args.navigation, seed=args.seed),
    )


def run_simulate(args: argparse.Namespace) -> int:
    plant = plant_from_args(args)
    out = ready_folder(Path(args.out))
    result = run_offline(
        flown_preset(args.preset, plant.profile),
        args.delay,
        args.duration,
        args.scenario,
        plant=plant,
        estimator=not args.no_estimator,
        fuse_fixes=False if args.no_fix_fusion else None,
    )
    metrics = write_outputs(result, out)
    print(file=sys.stderr)
    print(summary_line(metrics))
    print(f"wrote {out / 'metrics.json'}, {out / 'errors.png'}, {out / 'wrench.png'}, {out / 'path.png'}")
    return 0


def _beside(run: Path, out: Path) -> None:
    """The service's results, kept in its run's own folder, copied to where the demo shows them: the
    demo's folder keeps its layout (README) however many times it runs, and every run stays whole."""
    for name in ("metrics.json", "errors.png", "wrench.png", "path.png"):
        if (run / name).is_file():
            shutil.copyfile(run / name, out / name)


def run_demo(args: argparse.Namespace) -> int:
    """The embedded set-up: SITL (lockstep) + service + recorder as processes on loopback, Example 5."""
    out = ready_folder(Path(args.out))
    duration = "400"
    mcap = out / "run.mcap"
    print("auv-npc demo: SITL (lockstep, d = 2 s) + guidance service over MAVLink/UDP + MCAP recorder over")
    print(
        f"              Zenoh, all on loopback: Example 5 (20 m circle, {duration} s), default preset "
        f"-> {out}/"
    )
    recorder = start_recorder(mcap)
    try:
        metrics, report = fly(
            out, ["--clock", "lockstep", "--duration", duration], ["--arm", "--duration", duration]
        )
    finally:
        stop_recorder(recorder)
    _beside(out / LATEST, out)
    print(summary_line(metrics))
    print(
        f"lockstep: {report['sim_time_s']:.0f} s simulated in {report['stepping_wall_time_s']:.2f} s "
        f"({report['speed_x']:.0f}x real time), {report['missed_deadlines']} missed deadlines, "
        f"{metrics['states_received']} states -> {metrics['commands_sent']} MANUAL_CONTROL"
    )
    print(
        f"telemetry: {metrics['telemetry_published']} messages published, "
        f"{metrics['telemetry_unheard']} unheard, {metrics['telemetry_dropped']} dropped, "
        f"{metrics['telemetry_unconfirmed']} unconfirmed; "
        f"{recorder.text().strip().splitlines()[-1]}"
    )
    figures = plot_recording(mcap, out / "from-mcap")
    print(
        f"wrote {out}/: metrics.json, sitl.json, errors.png, wrench.png, path.png, run.mcap (the service's "
        f"own run in {(out / LATEST).resolve().name}/, which {LATEST} points at), and from the "
        f"recording alone {', '.join(f.name for f in figures)} in {out / 'from-mcap'}/"
    )
    print(
        f"open {mcap} in Foxglove (File > Open local file): 3D panel shows auv1 in frame 'map', "
        "the Log panel "
        "the events"
    )
    return 0
