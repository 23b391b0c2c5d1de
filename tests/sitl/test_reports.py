"""What the SITL tells a ground station: ATTITUDE carries the hull's roll and pitch where it has them."""

from __future__ import annotations

import math

import pytest

from auv_npc.protocol.messages import Attitude, LocalPositionNed, NamedValueFloat
from auv_npc.sitl.ardusub import SubState
from auv_npc.sitl.dynamics import Environment, initial_state
from auv_npc.sitl.reports import stream_message
from auv_npc.sitl.rigid_body import quaternion
from auv_npc.sitl.settings import SitlConfig
from auv_npc.sitl.streams import ATTITUDE, LOCAL_POSITION_NED, NAMED_VALUE_FLOAT


def _attitude(**kw: object) -> Attitude:
    state = initial_state(1.0, 2.0, 0.5, 0.3, 0.0, 0.1)
    (msg,) = stream_message(
        ATTITUDE, 3.0, state, (2.0, 0.0, 0.0), Environment(), SitlConfig(), SubState(), **kw
    )
    assert isinstance(msg, Attitude)
    return msg


def test_a_level_hull_reports_no_roll_or_pitch_and_a_tilted_one_its_own() -> None:
    level = _attitude()
    assert (level.roll, level.pitch, level.rollspeed, level.pitchspeed, level.yaw) == (
        0.0,
        0.0,
        0.0,
        0.0,
        0.5,
    )
    tilted = _attitude(tilt=(0.05, -0.1, 0.2, -0.3))
    assert (tilted.roll, tilted.pitch, tilted.rollspeed, tilted.pitchspeed) == (0.05, -0.1, 0.2, -0.3)
    assert (tilted.yaw, tilted.yawspeed) == (level.yaw, level.yawspeed)


def test_a_pitched_hull_reports_its_velocity_turned_by_the_whole_attitude() -> None:
    state = initial_state(1.0, 2.0, 0.5, 0.3, 0.0, 0.0)  # heading 0.5 rad, 0.3 m/s ahead in the body
    theta = math.radians(10.0)  # nose up
    tilt = (0.0, theta, 0.0, 0.0, *quaternion(0.0, theta, 0.5))
    env, config, sub = Environment(), SitlConfig(), SubState()
    (level,) = stream_message(LOCAL_POSITION_NED, 3.0, state, (2.0, 0.0, 0.0), env, config, sub)
    (pitched,) = stream_message(LOCAL_POSITION_NED, 3.0, state, (2.0, 0.0, 0.0), env, config, sub, tilt=tilt)
    assert isinstance(level, LocalPositionNed) and isinstance(pitched, LocalPositionNed)
    assert (level.vx, level.vy, level.vz) == (0.3 * math.cos(0.5), 0.3 * math.sin(0.5), 0.0)
    horizontal = 0.3 * math.cos(theta)  # the rest of the surge climbs
    assert (pitched.vx, pitched.vy) == (
        pytest.approx(horizontal * math.cos(0.5), abs=1e-12),
        pytest.approx(horizontal * math.sin(0.5), abs=1e-12),
    )
    assert pitched.vz == pytest.approx(-0.3 * math.sin(theta), abs=1e-12)
    # a tilt given before the first 6-DOF step (no quaternion yet) is the same attitude
    heave = (2.0, 0.0, 0.0)
    (given,) = stream_message(LOCAL_POSITION_NED, 3.0, state, heave, env, config, sub, tilt=tilt[:4])
    assert isinstance(given, LocalPositionNed) and given.vz == pytest.approx(pitched.vz, abs=1e-15)


def test_rolled_in_a_current_the_sway_is_turned_and_the_water_added() -> None:
    state = initial_state(0.0, 0.0, 0.0, 0.0, 0.2, 0.0)  # heading north, 0.2 m/s to starboard in the body
    phi = math.radians(20.0)  # starboard down: part of the sway goes down
    tilt = (phi, 0.0, 0.0, 0.0, *quaternion(phi, 0.0, 0.0))
    env, config, sub = Environment(), SitlConfig(), SubState()
    (msg,) = stream_message(
        LOCAL_POSITION_NED, 1.0, state, (2.0, 0.0, 0.0), env, config, sub, current=(0.1, 0.0), tilt=tilt
    )
    assert isinstance(msg, LocalPositionNed)
    turned = (0.1, 0.2 * math.cos(phi), 0.2 * math.sin(phi))
    assert (msg.vx, msg.vy, msg.vz) == pytest.approx(turned, abs=1e-12)


def test_the_pilot_gain_is_reported_as_arduSub_streams_it_the_one_its_buttons_set() -> None:
    sub, state = SubState(), initial_state(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    report = (NAMED_VALUE_FLOAT, 2.5, state, (2.0, 0.0, 0.0), Environment(), SitlConfig(), sub)
    (boot,) = stream_message(*report)
    assert isinstance(boot, NamedValueFloat) and (boot.name, boot.value, boot.time_boot_ms) == (
        "PilotGain",
        sub.gain,
        2500,
    )
    sub.step_gain(-1)
    (lower,) = stream_message(*report)
    assert isinstance(lower, NamedValueFloat) and lower.value == sub.gain < boot.value
