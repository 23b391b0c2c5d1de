"""The offline closed loop: controller + vehicle model + a pure delay line, one process, full speed.

Each control period runs in the service's order: state -> `controller.command` -> send (into the delay
line) -> `controller.learn` -> the plant moves on. The vehicle reports its state with optional white noise
(`SensorNoise`); the run is scored on the simulated truth, never on the noisy report.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path as FsPath

import numpy as np

from auv_npc.harness.offline_vehicle import PlantOptions, Vehicle
from auv_npc.harness.scenarios import Scenario
from auv_npc.service.control.config import ControllerConfig
from auv_npc.service.control.controller import Controller
from auv_npc.service.control.output import ControllerDiverged, ControlOutput
from auv_npc.service.flight.command_channel import command_channel
from auv_npc.service.report.metrics import is_diverged, metrics_window, summarise
from auv_npc.service.report.trace import Trace
from auv_npc.service.report.trace_file import write_trace
from auv_npc.sitl.dynamics import (
    EarthFrameModel,
    Environment,
    InfanteParams,
)

SIM_STEP_S = 0.01  # plant RK4 step (docs/controller.md: 0.01 s is ample)


@dataclass
class SimResult:
    label: str
    config: ControllerConfig
    scenario: Scenario
    duration: float
    trace: Trace  # the simulated truth (what is scored), the command, the step time
    diverged_at: float | None
    divergence_reason: str | None
    wall_time_s: float
    plant: PlantOptions = field(default_factory=PlantOptions)
    measured_eta: list[tuple[float, float, float]] = field(default_factory=list)
    estimated_eta: list[tuple[float, float, float]] = field(default_factory=list)
    command_time_us: list[float] = field(default_factory=list)

    def record(
        self,
        t: float,
        truth: tuple[float, float, float],
        reported: tuple[float, float, float],
        out: ControlOutput,
        step_us: float,
        command_us: float,
    ) -> None:
        self.trace.append(t, truth, out.wrench, step_us)
        self.command_time_us.append(command_us)
        self.measured_eta.append(reported)
        if out.estimate is not None:
            self.estimated_eta.append(out.estimate[:3])

    def metrics(self) -> dict[str, object]:
        window = metrics_window(self.scenario.metrics_from, self.duration)
        out: dict[str, object] = {
            "preset": self.label,
            "scenario": self.scenario.name,
            "delay_s": self.config.delay,
            "duration_s": self.duration,
        }
        out.update(summarise(self.trace, self.scenario.path, self.config.error_lag, window, self.diverged_at))
        out["scored_on"] = "truth"  # the simulated pose, not the (noisy) report the controller saw
        out["command_time_us_median"] = _percentile(self.command_time_us, 50)
        out["command_time_us_p99"] = _percentile(self.command_time_us, 99)
        out["divergence_reason"] = self.divergence_reason
        out["wall_time_s"] = self.wall_time_s
        out["estimator"] = self.config.estimator is not None
        out["plant"] = self.plant.summary()
        out["config"] = dataclasses.asdict(self.config)
        return out


def _percentile(values: list[float], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def physics_steps(plant_delay: float, h: float) -> int:
    """The plant delay in physics steps; a delay between two steps is refused, not rounded."""
    steps = plant_delay / h
    if not (plant_delay >= 0 and math.isfinite(plant_delay)) or abs(steps - round(steps)) > 1e-9 * max(
        1.0, steps
    ):
        raise ValueError(
            f"plant delay {plant_delay} s is not a non-negative multiple of the {h:g} s physics step"
        )
    return round(steps)


def simulate(
    label: str,
    config: ControllerConfig,
    scenario: Scenario,
    duration: float | None = None,
    params: InfanteParams | None = None,
    env: Environment | None = None,
    progress: Callable[[float], None] | None = None,
    plant: PlantOptions | None = None,
    fuse_fixes: bool | None = None,
) -> SimResult:
    """Fly the scenario; stop early at a detected divergence (non-finite, > 10 km, or controller blow-up).

    `fuse_fixes`: the service's fusion of the USBL's raw fixes; None: as the service, where the vehicle
    reports fixes (navigation dvl-usbl)."""
    plant = plant or PlantOptions()
    if env is not None:
        plant = dataclasses.replace(plant, env=env)
    true_params = params if params is not None else plant.params
    if fuse_fixes is None:
        fuse_fixes = plant.navigation.kind == "dvl-usbl"
    duration = scenario.duration if duration is None else duration
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration must be positive, got {duration}")
    ts = config.ts
    substeps = max(1, round(ts / SIM_STEP_S))
    h = ts / substeps
    lag_steps = physics_steps(config.delay if plant.plant_delay is None else plant.plant_delay, h)
    oracle = EarthFrameModel(true_params) if config.predictor == "oracle" else None
    # the service's own channel from wrench to sticks, where the vehicle takes sticks
    channel = command_channel(config, plant.vehicle, 1) if plant.actuators == "ardusub" else None
    actuator = channel.delivered if channel is not None else None
    controller = Controller(config, scenario.path, oracle=oracle, actuator=actuator)
    result = SimResult(label, config, scenario, duration, Trace(), None, None, 0.0, plant)
    vehicle = Vehicle(plant, true_params, scenario.start, ts, channel)
    steps = round(duration / ts)
    wall0 = time.perf_counter()
    for k in range(steps + 1):
        t = k * ts
        if is_diverged(vehicle.state[:3]):
            result.diverged_at, result.divergence_reason = t, "vehicle state non-finite or beyond 10 km"
            break
        truth, eta, nu = vehicle.report(t)
        if fuse_fixes:
            eta = vehicle.fused(t, eta, nu)
        t0 = time.perf_counter_ns()
        try:
            out = controller.command(t, eta, nu)
            t1 = time.perf_counter_ns()
            controller.learn()  # the service does this after the send; nothing here depends on the order
        except ControllerDiverged as exc:
            result.diverged_at, result.divergence_reason = t, f"controller: {exc}"
            break
        result.record(t, truth, eta, out, (time.perf_counter_ns() - t0) / 1000.0, (t1 - t0) / 1000.0)
        if k == steps:
            break
        try:
            vehicle.advance(out.wrench, substeps, h, lag_steps)
        except (OverflowError, ValueError):
            # cos(inf) and friends: the state left the floats within the step.
            result.diverged_at, result.divergence_reason = t + ts, "vehicle state overflowed"
            break
        if progress is not None and k % 400 == 0:
            progress(t / duration)
    result.wall_time_s = time.perf_counter() - wall0
    return result


def write_outputs(result: SimResult, out_dir: FsPath) -> dict[str, object]:
    """metrics.json, the three paper figures, and what the controller saw (measured.npz) in out_dir."""
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = result.metrics()
    (out_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    if len(result.trace) > 1:
        title = f"{result.label}, d = {result.config.delay:g} s"
        if result.diverged_at is not None:
            title += f" (diverged at {result.diverged_at:.1f} s)"
        trace_file = write_trace(
            out_dir,
            result.trace,
            result.scenario.path,
            result.config.error_lag,
            result.config.saturation,
            title,
        )
        np.savez_compressed(
            out_dir / "measured.npz",
            t=np.asarray(result.trace.t),
            measured_eta=np.asarray(result.measured_eta).reshape(-1, 3),
            estimated_eta=np.asarray(result.estimated_eta).reshape(-1, 3),
        )
        from auv_npc.shore.figures import figures_from_trace  # matplotlib only where figures are drawn

        figures_from_trace(trace_file)
    return metrics
