"""`auv-npc serve`: put the service together from its settings, fly, stop safely, write the run report.

Every setting is checked and every part built before the link opens: a bad value stops here, with the
vehicle untouched.
"""

from __future__ import annotations

import json
import math
import os
import resource
import signal
import socket
import sys
import tempfile
import time
from pathlib import Path
from typing import BinaryIO

import numpy as np

from auv_npc.service.control.compiled import in_use as kernels_in_use
from auv_npc.service.control.reference import PathSample
from auv_npc.service.estimation.fix_fusion import FixFusionConfig
from auv_npc.service.events import EventLog
from auv_npc.service.flight.command_channel import pilot_gain_expected
from auv_npc.service.flight.intake import Limits, StateIntake
from auv_npc.service.flight.pilot import Pilot
from auv_npc.service.flight.pilot import controller_config as controller_config_for
from auv_npc.service.link.mission_traffic import mission_extent
from auv_npc.service.link.vehicle_link import VehicleLink
from auv_npc.service.loop import ServiceLoop
from auv_npc.service.report.mission_metrics import mission_errors, scoring_window, summarise_mission
from auv_npc.service.report.trace import Trace
from auv_npc.service.settings import ServiceConfig, mission_spec, settings_of
from auv_npc.service.supervisor.preflight_checks import Expectations
from auv_npc.service.supervisor.response_check import ResponseCheck
from auv_npc.service.supervisor.supervisor import Supervisor, SupervisorConfig
from auv_npc.vehicles.profile import VehicleProfile, load_profile


def build(config: ServiceConfig, events: EventLog) -> ServiceLoop:
    profile = load_profile(config.profile)
    spec = mission_spec(config)
    controller_config = controller_config_for(
        config.flown_preset, profile, config.delay, config.control_period
    )
    link = VehicleLink(config)
    supervisor = Supervisor(
        SupervisorConfig(
            sysid=config.sysid,
            arm=config.arm,
            control_period=config.control_period,
            stale_timeout=config.stale_timeout,
            heartbeat_timeout=config.heartbeat_timeout,
            duration=config.duration,
            resume=config.after_takeover == "resume",
            fetch_mission=spec.needs_origin,
            engage_on_arm=config.engage == "on-arm",
            max_tilt=math.radians(config.max_tilt_deg),
            preflight=Expectations(
                profile=profile.name,
                frame=profile.frame_config,
                needs_origin=spec.needs_origin,
                mission=config.mission,
                radius_m=config.operating_radius_m,
                period=config.control_period,
                signing=config.signing_key_file is not None,
                pilot_gain=pilot_gain_expected(controller_config, profile, config.full_scale),
            ),
        ),
        time.monotonic(),
        ResponseCheck(profile),
    )
    limits = Limits(
        radius_m=config.operating_radius_m,
        speed_mps=config.max_speed_mps,
        yaw_rate_rps=math.radians(config.max_yaw_rate_dps),
        gap_s=config.stale_timeout,
    )
    fixes = (
        FixFusionConfig(latency=config.usbl_latency, fix_std=config.usbl_std) if config.fix_fusion else None
    )
    pilot = Pilot(controller_config, spec, profile, config.vehicle_sysid, config.full_scale, fixes=fixes)
    if not spec.needs_origin:  # planned now; the others once the vehicle's origin (and mission) came
        supervisor.preflight.mission_extent(mission_extent(pilot))
    intake = StateIntake(limits)
    loop = ServiceLoop(
        link,
        supervisor,
        pilot,
        intake,
        events,
        None,
        compensate_age=config.compensate_age,
        warm_up=config.warm_up,
        run_id=f"{socket.gethostname()}:{os.getpid()}:{int(time.time())}",  # one service process
    )
    loop.mission.on_change = config.on_mission_change
    return loop


def serve(config: ServiceConfig, events: EventLog) -> int:
    loop = build(config, events)
    if config.telemetry:
        loop.telemetry = _telemetry(config, loop, events)
    from auv_npc.service.control.warm_up import warm_up

    warm_up()  # the compiled predictor's first call is slow: take it before there is a vehicle to answer
    loop.link.open()
    signal.signal(signal.SIGINT, lambda *_: loop.stop("SIGINT"))
    signal.signal(signal.SIGTERM, lambda *_: loop.stop("SIGTERM"))
    cfg = loop.pilot.config
    events.emit(
        "info",
        "service_start",
        f"listening on {config.mavlink} as system {config.sysid}, flying {config.flown_preset} "
        f"({_chosen_by(config, loop.pilot.profile)})",
        preset=config.flown_preset,
        delay_s=cfg.delay,
        rate_hz=config.rate_hz,
        kernels=kernels_in_use(),
    )
    spill = _trace_spill(events)
    loop.stats.trace = Trace(spill)
    try:
        code = loop.run()
    finally:
        cpu_end_s = time.process_time()
        loop.shutdown()
        if loop.telemetry is not None:
            loop.telemetry.close()
        if config.out is not None:
            write_report(config, loop, config.out, cpu_end_s)
        loop.link.close()
        if spill is not None:
            spill.close()
    return code


def _trace_spill(events: EventLog) -> BinaryIO | None:
    """An anonymous temporary file the run's trace spills to (flat memory over hours); in memory if none."""
    try:
        return tempfile.TemporaryFile(prefix="auv-npc-trace-")
    except OSError as exc:  # a read-only companion computer: fly on, the trace grows 6 MB an hour
        events.emit(
            "warn", "trace_in_memory", f"no temporary file for the run's trace ({exc}); keeping it in memory"
        )
        return None


class _MissionPath:
    """The path the telemetry scores against: the pilot's reference, once laid out."""

    def __init__(self, pilot: Pilot) -> None:
        self.pilot = pilot

    def sample(self, t: float) -> PathSample:
        ref = self.pilot.reference
        return ref.sample(t) if ref is not None else PathSample((0.0,) * 3, (0.0,) * 3, (0.0,) * 3)


def _telemetry(config: ServiceConfig, loop: ServiceLoop, events: EventLog) -> object | None:
    from auv_npc.service.telemetry.publisher import ZenohTelemetry

    try:
        lag = loop.pilot.config.error_lag
        telemetry = ZenohTelemetry(config.zenoh, config.vehicle_id, _MissionPath(loop.pilot), lag, events)
    except Exception as exc:  # zenoh raises its own ZError for any session failure: fly on without it
        message = f"Zenoh session did not open ({exc}); flying without telemetry"
        events.emit("error", "telemetry_unavailable", message)
        return None
    events.add_sink(telemetry.publish_event)
    telemetry.publish_config(settings_of(config))
    return telemetry


def _chosen_by(config: ServiceConfig, profile: VehicleProfile) -> str:
    if config.preset is not None:
        return "its --preset"
    return f"profile {profile.name}'s controller" if profile.controller else "the default preset"


def metrics(config: ServiceConfig, loop: ServiceLoop, cpu_end_s: float | None = None) -> dict[str, object]:
    """`cpu_end_s`: the process's CPU time when the loop ended, for the CPU a state flown."""
    trace, stats, pilot = loop.stats.trace, loop.stats, loop.pilot
    cc = pilot.config
    out: dict[str, object] = {
        "preset": config.flown_preset,
        "mission": config.mission,
        "profile": pilot.profile.name,
        "delay_s": cc.delay,
        "after_takeover": config.after_takeover,
        "on_mission_change": config.on_mission_change,
        "mission_items": len(pilot.mission_items),
        "mission_start_vehicle_s": loop.sup.mission_start_vehicle_time,
        "duration_s": trace.end,
    }
    if pilot.reference is not None:
        out.update(summarise_mission(trace, pilot.reference, cc.error_lag))
    sup = loop.sup
    out["controller_divergences"] = len(sup.divergences)
    out["diverged_at_vehicle_s"] = sup.divergences
    out["profile_mismatch"] = sup.mismatch
    off = sup.off_track  # track_watch.py: not following its mission (its path, or its depth plan)
    out["off_path_at_vehicle_s"] = off.t if off is not None else None
    out["off_path_kind"] = off.what if off is not None else None
    if sup.divergences:
        out["diverged"] = True  # the controller's own word, whatever the trace's errors say
    lat = stats.latency_us
    telemetry = loop.telemetry
    out.update(
        {
            **loop.link_summary(),
            "neutral_commands_sent": stats.neutral_sent,
            "intake": dict(loop.intake.counts),
            "engaged": loop.sup.engagements,
            "engage": config.engage,
            "exit_code": loop.sup.exit_code,
            "latency_us_p50": float(np.percentile(lat, 50)) if lat else None,
            "latency_us_p99": float(np.percentile(lat, 99)) if lat else None,
            "latency_us_max": float(max(lat)) if lat else None,
            "peak_rss_mb": peak_rss_mb(),
            "cpu_us_per_state": _cpu_per_state(stats.flying_since_cpu_s, cpu_end_s, len(lat)),
            "kernels": kernels_in_use(),
            "numba_loaded": "numba" in sys.modules,
            "events": dict(loop.events.counts),
            "telemetry_published": getattr(telemetry, "published", None),
            "telemetry_dropped": getattr(telemetry, "dropped", None),
            "telemetry_unheard": getattr(telemetry, "unheard", None),
            "telemetry_unconfirmed": getattr(telemetry, "unconfirmed", None),
            "telemetry_worker_cpu_s": getattr(telemetry, "worker_cpu_s", None),
            "rehearsals": getattr(loop.rehearsal, "rehearsals", 0),
            "rehearsal_failures": getattr(loop.rehearsal, "failures", 0),
            "rehearsal_overlaps": getattr(loop.rehearsal, "overlaps", 0),
            "rehearsal_lead_s": loop.rehearsal.clock.lead if loop.rehearsal is not None else None,
            "stop_reason": loop.sup.stop_reason,
        }
    )
    return out


def _cpu_per_state(since_s: float | None, end_s: float | None, flown: int) -> float | None:
    """The loop's CPU microseconds a state flown, from the first command flown to the loop's end: its
    steady cost (the rehearsals included), not the start-up's nor the wait for
    the vehicle before it."""
    if since_s is None or end_s is None or flown < 2:
        return None
    return (end_s - since_s) * 1e6 / (flown - 1)


def peak_rss_mb() -> float:
    """This process's peak resident set, MB. From /proc's VmHWM where there is one: getrusage's ru_maxrss
    carries over the peak of the process that started this one (Linux keeps the larger across fork and
    exec), so a service started by a 190 MB harness reported 190 MB whatever it used itself."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def write_report(
    config: ServiceConfig, loop: ServiceLoop, out_dir: Path, cpu_end_s: float | None = None
) -> None:
    """metrics.json and trace.npz (a shore tool draws the figures from it: no matplotlib on the vehicle),
    into `out_dir`: the run's own folder, made new at the start (`new_run_folder`, `serve`'s CLI), so that
    nothing of another run is overwritten; made again here only if it went away during the run."""
    from auv_npc.service.report.trace_file import write_trace

    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "metrics.json").write_text(json.dumps(metrics(config, loop, cpu_end_s), indent=2) + "\n")
    pilot = loop.pilot
    if len(loop.stats.trace) > 1 and pilot.reference is not None:
        cc = pilot.config
        flown = config.flown_preset
        title = f"{flown} via MAVLink, {pilot.profile.name}, {config.mission}, d = {cc.delay:g} s"
        trace, ref = loop.stats.trace, pilot.reference
        window = scoring_window(ref, trace.end)
        cross, _ = mission_errors(trace, ref)
        write_trace(out_dir, trace, ref, cc.error_lag, cc.saturation, title, window, cross)
