"""From the controller's wrench to MANUAL_CONTROL, and what that message will really deliver. Pure.

Two channels. `LinearChannel`: each axis over its full scale (the profile's `[manual_control]`), what the
service always did. `ChainChannel`: the sticks that ask the profile's ArduSub chain and T200 thrusters for
the wrench (vehicles/thrust_chain.py), and the wrench those sticks give by the same model: per-thruster
saturation, deadband and the weaker reverse included. The controller's delay line, identifier and
predictor take `delivered`, so they learn and predict on what the thrusters give, not on what was asked.
"""

from __future__ import annotations

import dataclasses

from auv_npc.protocol.command import as_sent, wrench_to_manual_control
from auv_npc.protocol.messages import ManualControl
from auv_npc.service.control.config import ControllerConfig
from auv_npc.vehicles.profile import VehicleProfile
from auv_npc.vehicles.thrust_chain import ThrustChain

Wrench = tuple[float, float, float]


class LinearChannel:
    pilot_gain = None  # linear in force: the sticks are not computed for any gain

    def __init__(self, full_scale: Wrench, heave_scale: float, target: int) -> None:
        self.full_scale, self.heave_scale, self.target = full_scale, heave_scale, target

    def delivered(self, wrench: Wrench) -> Wrench:
        return as_sent(wrench, self.full_scale)

    def encode(self, wrench: Wrench, heave: float = 0.0) -> ManualControl:
        return wrench_to_manual_control(wrench, self.full_scale, self.target, heave, self.heave_scale)


class ChainChannel:
    """The planar sticks are found with no heave asked: exact on `vectored_6dof`, whose vertical thrusters
    mix apart; on `vectored` the forward-vertical coupling limit is left to the learnt gains.

    `encode` is handed what `delivered` answered (the controller's output is the delivered wrench): it
    sends the sticks found for that answer, never the inverse of the answer, which at saturation differs.
    """

    def __init__(self, chain: ThrustChain, target: int) -> None:
        self.chain, self.target = chain, target
        self._asked: Wrench | None = None
        self._answer: tuple[Wrench, tuple[int, int, int]] | None = None

    def delivered(self, wrench: Wrench) -> Wrench:
        if self._asked == wrench and self._answer is not None:
            return self._answer[0]
        x, y, r = self.chain.planar_sticks(wrench)
        got = self.chain.wrench((x, y, 500, r))
        self._asked, self._answer = wrench, ((got[0], got[1], got[2]), (x, y, r))
        return self._answer[0]

    @property
    def pilot_gain(self) -> float:
        """The gain the sticks are computed for: the profile's, or the one the vehicle said."""
        return self.chain.pilot_gain

    def follow_gain(self, gain: float) -> None:
        """ArduSub's pilot gain is now `gain` (its joystick's buttons): the sticks, and what they deliver,
        from here on are those of the chain at that gain."""
        self.chain = dataclasses.replace(self.chain, pilot_gain=gain)
        self._asked = self._answer = None

    def encode(self, wrench: Wrench, heave: float = 0.0) -> ManualControl:
        if self._answer is not None and self._answer[0] == wrench:
            x, y, r = self._answer[1]
        else:
            x, y, r = self.chain.planar_sticks(wrench)
        return ManualControl(self.target, x, y, self.chain.throttle_stick(heave), r)


CommandChannel = LinearChannel | ChainChannel


def command_channel(
    config: ControllerConfig, profile: VehicleProfile, target: int, full_scale: Wrench | None = None
) -> CommandChannel:
    """The channel the configuration asks for on this vehicle; an explicit full scale means linear."""
    chain = profile.thrust_chain()
    if config.actuators == "thrust_chain" and chain is not None and full_scale is None:
        return ChainChannel(chain, target)
    return LinearChannel(full_scale or profile.full_scale, profile.manual_control.z, target)


def pilot_gain_expected(
    config: ControllerConfig, profile: VehicleProfile, full_scale: Wrench | None = None
) -> float | None:
    """The JS_GAIN_DEFAULT the sticks are computed for (the preflight checks it), None on a linear channel."""
    channel = command_channel(config, profile, 1, full_scale)
    return channel.chain.pilot_gain if isinstance(channel, ChainChannel) else None
