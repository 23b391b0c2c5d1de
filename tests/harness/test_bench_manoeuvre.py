import dataclasses
import math

from auv_npc.harness.bench_manoeuvre import PROFILE, WATER, _row, lawnmower, markdown, steps, transient_errors
from auv_npc.harness.commands import offline_config
from auv_npc.harness.offline import PlantOptions, simulate
from auv_npc.service.control.config import ControllerConfig
from auv_npc.sitl.navigation import NavigationSensors


def test_the_lawnmower_is_scored_after_its_first_leg_in_turns_and_straights() -> None:
    scenario, reference = lawnmower()
    assert len(reference.legs) == 7 and scenario.metrics_from == reference.legs[0].end
    row = _row("default", "ArduSub chain", 0.5)
    assert row["diverged_at_s"] is None
    assert row["rms_position_m"] < 0.01 and row["rms_in_turns_m"] is not None  # measured 0.0026 m
    assert 0.0 < row["turning_share"] < 1.0
    table = markdown([row])
    assert "| lawnmower | ArduSub chain | 0.5 | default |" in table


def test_the_steps_mission_steps_its_speed_and_yaw_rate_and_sways_with_the_bow_held() -> None:
    scenario, reference = steps()
    t = [0.5 * k for k in range(int(reference.end_time / 0.5))]
    samples = [reference.sample(x) for x in t]
    speeds = [math.hypot(*s.eta_dot[:2]) for s in samples]
    assert max(speeds) > 0.44 and min(v for v in speeds[200:] if v > 0.05) < 0.21  # 0.45 and 0.2 m/s legs
    assert max(abs(s.eta_dot[2]) for s in samples) > 0.29  # the profile's 0.3 rad/s in the corners
    leg = reference.legs[3]  # the sideways leg, then a pivot on its last waypoint to the next leg's heading
    sway = [s for s, x in zip(samples, t, strict=True) if leg.start < x < leg.end and s.eta_dot[1] > 0.01]
    assert sway and all(abs(s.eta[2]) < 1e-9 for s in sway)  # moving east, the bow north
    assert max(s.eta_dot[1] for s in sway) > 0.24
    row = _row("default", "ArduSub chain", 2.0, "steps")
    assert row["diverged_at_s"] is None and row["rms_position_m"] < 0.01  # 0.0020 m measured
    assert row["rms_in_speed_changes_m"] is not None and scenario.metrics_from == reference.legs[0].end


def test_the_tether_is_felt_offline_and_flown_through() -> None:
    free, held = (_row("default", plant, 2.0) for plant in ("ArduSub chain", "chain + tether"))
    assert held["diverged_at_s"] is None and held["rms_position_m"] < 0.02  # 0.016 m measured
    assert held["rms_position_m"] > 2 * free["rms_position_m"]  # 0.0027 m without it


def test_the_current_model_pays_on_a_tethered_vehicle_in_moving_water() -> None:
    """The Heavy on its tether in the turning, gusting current, d = 2 s: the current carried across the
    horizon (default-current) against d_hat held in the body frame (default)."""
    current, body_fixed = (_row(p, "chain + tether + water", 2.0) for p in ("default-current", "default"))
    assert current["diverged_at_s"] is None and body_fixed["diverged_at_s"] is None
    assert current["rms_position_m"] < 0.6 * body_fixed["rms_position_m"]  # measured 0.132 and 0.365 m


def _current_model(**physics: object) -> ControllerConfig:
    config = offline_config("default-current", 0.5, profile=PROFILE)
    return config.replace(physics=dataclasses.replace(config.physics, **physics))  # type: ignore[arg-type]


def test_learning_past_the_observer_keeps_the_gusts_out_of_the_input_gains() -> None:
    """The Heavy's lawnmower on dvl-usbl, the ArduSub chain and the turning, gusting current, d = 0.5 s (seed
    0), each gust read whole as an acceleration (no share taken as the water): the loop answers it with the
    command, so learning y itself reads a weak thruster, drives the surge gain to its bound and diverges;
    learning y - d_hat flies it."""
    plant = PlantOptions(
        profile=PROFILE, actuators="ardusub", water=WATER, navigation=NavigationSensors(kind="dvl-usbl")
    )
    scenario, reference = lawnmower()
    scenario = dataclasses.replace(scenario, delay=0.5)
    past = simulate("default-current", _current_model(current_share=0.0), scenario, plant=plant)
    itself = _current_model(current_share=0.0, learn_past_observer=False)
    assert past.diverged_at is None and transient_errors(past, reference)["rms_position_m"] < 0.2  # 0.128 m
    assert simulate("default-current", itself, scenario, plant=plant).diverged_at is not None


def test_taking_a_share_of_each_innovation_as_the_water_tracks_the_gusts_better() -> None:
    """The Heavy's lawnmower through the chain in the turning, gusting current, d = 0.5 s (seed 0): a share
    of each velocity innovation taken as a step of V_c, against all of it read by d_hat as an acceleration
    held across the horizon."""
    plant = PlantOptions(profile=PROFILE, actuators="ardusub", water=WATER)
    scenario, reference = lawnmower()
    scenario = dataclasses.replace(scenario, delay=0.5)

    def error(share: float) -> float:
        flown = simulate("default-current", _current_model(current_share=share), scenario, plant=plant)
        return transient_errors(flown, reference)["rms_position_m"]

    assert error(0.3) < 0.7 * error(0.0)  # measured 0.037 against 0.062 m
