"""The pilot gain ArduSub runs, followed from what the vehicle says of it (protocol/pilot_gain.py). Pure:
no I/O and no clock (`GainReports` keeps what was said, to say it once).

The vehicle says it twice: a "#Gain is N%" text when its buttons change it, and the gain it streams (its
PilotGain, ~2 Hz), which is heard by a service that lost the text or started after the press. A report is
believed only as a gain this vehicle's joystick parameters let its buttons leave (the
preflight read them): the nearest such gain within the text's whole percent, which is then used, not the
text's rounding. A text that names none is refused, and so is any while the parameters are unknown: a
garbled or forged text must not scale the sticks. After a restart ArduSub runs the gain it boots with.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from auv_npc.protocol.pilot_gain import GAIN_TOLERANCE
from auv_npc.service.actions import Emit
from auv_npc.service.flight.command_channel import ChainChannel, CommandChannel
from auv_npc.vehicles.ardusub_mixer import JOYSTICK_DEFAULTS, boot_gain, button_gain
from auv_npc.vehicles.profile import VehicleProfile

EVENT = "pilot_gain"
# Two gains this close are one: the buttons' gains reached by different paths (a text's rounding, the
# stream's float32) differ by ~1e-9, and a change of that size moves no stick by more than 1 us of PWM.
SAME_GAIN = 1e-6


def follow(
    channel: CommandChannel, profile: VehicleProfile, said: float, joystick: Mapping[str, float]
) -> Emit | None:
    """The sticks from here on for the gain the vehicle said; the event saying so (None: no change)."""
    shown = f"{said * 100:.0f} %"
    if not isinstance(channel, ChainChannel):
        text = (
            f"ArduSub's pilot gain is now {shown} (its joystick's gain buttons); the commands are linear in "
            "force (--full-scale or default-linear) and do not follow it"
        )
        return Emit("warn", EVENT, text, fields={"gain": said})
    if not _known(joystick):
        text = f"ArduSub says its pilot gain is {shown}; not followed: its joystick parameters are not known"
        return Emit("warn", EVENT, text, fields={"gain": said})
    gain = button_gain(said, joystick)
    if gain is None:
        text = (
            f"ArduSub says its pilot gain is {shown}, which its gain buttons cannot give (JS_GAIN_MIN "
            f"{joystick['JS_GAIN_MIN']:g}, JS_GAIN_MAX {joystick['JS_GAIN_MAX']:g}, JS_GAIN_STEPS "
            f"{joystick['JS_GAIN_STEPS']:g}): ignored"
        )
        return Emit("warn", EVENT, text, fields={"gain": said})
    if abs(gain - channel.chain.pilot_gain) <= SAME_GAIN:
        return None
    channel.follow_gain(gain)
    surge = channel.chain.wrench((1000, 0, 500, 0))[0]  # full stick ahead: the most surge there is now
    climb, dive = -channel.chain.wrench((0, 0, 1000, 0))[3], channel.chain.wrench((0, 0, 0, 0))[3]
    fields = {"gain": gain, "most_surge_n": surge, "most_climb_n": climb, "most_dive_n": dive}
    chain = profile.thrust_chain()
    assert chain is not None  # a chain channel is the profile's chain
    if abs(gain - chain.pilot_gain) <= GAIN_TOLERANCE:
        return Emit("info", EVENT, f"ArduSub's pilot gain is back to the profile's {shown}", fields=fields)
    text = (
        f"ArduSub's pilot gain is now {shown} (its joystick's gain buttons; the profile's is "
        f"{chain.pilot_gain * 100:.0f} %): the sticks follow it; the most surge is {surge:.0f} N"
    )
    return Emit("warn", EVENT, text + depth_reach(profile, climb, dive), fields=fields)


def depth_reach(profile: VehicleProfile, climb: float, dive: float) -> str:
    """What the throttle the gain leaves cannot do: the plan's depth changes at the profile's depth rate,
    held against the heave model's damping and net weight ("" when it can). The depth hold still flies,
    slower than planned: docs/controller.md measures the lag."""
    rate = profile.planning.max_depth_rate
    model = profile.heave_model()
    need_up, need_down = -model.steady_force(-rate), model.steady_force(rate)
    if climb >= need_up and dive >= need_down:
        return ""
    return (
        f"; its vertical thrusters climb with {climb:.1f} N and dive with {dive:.1f} N, and the profile's "
        f"{rate:g} m/s depth rate needs {need_up:.1f} N up and {need_down:.1f} N down: depth changes will "
        "lag the plan"
    )


def after_reboot(
    channel: CommandChannel, profile: VehicleProfile, joystick: Mapping[str, float]
) -> Emit | None:
    """The vehicle restarted: the sticks for the gain it boots with (from its parameters, else the profile's,
    which the preflight checked it is). None: they were for that gain already."""
    chain = profile.thrust_chain()
    if chain is None or not isinstance(channel, ChainChannel):
        return None
    gain = boot_gain(joystick) if _known(joystick) else chain.pilot_gain
    if abs(channel.chain.pilot_gain - gain) <= SAME_GAIN:
        return None
    channel.follow_gain(gain)
    text = f"the vehicle restarted: ArduSub's pilot gain is the one it boots with, {gain * 100:.0f} %"
    return Emit("info", EVENT, text, fields={"gain": gain})


@dataclass
class GainReports:
    """What the vehicle says of its gain, a text or its stream, kept to say each thing once.

    Every streamed report is followed: nothing happens when the sticks are for that gain already, and a
    text the stream contradicts (a press whose text came late, or was lost, or was forged) is undone by the
    stream's next report. A refusal is said once for its value and parameters, so parameters that come or
    change are a new decision. Before the joystick's parameters come, the stream waits for them, quietly."""

    said: float | None = None  # the gain last reported, by text or stream
    refused: tuple[float, tuple[tuple[str, float], ...]] | None = None  # the last refusal's value, parameters

    def told(
        self, channel: CommandChannel, profile: VehicleProfile, said: float, joystick: Mapping[str, float]
    ) -> Emit | None:
        """A "#Gain" text: followed at once; the stream's report of the same gain is then no news, and one
        it refused before is decided again (the text may have moved the sticks off it)."""
        self.said, self.refused = said, None
        return follow(channel, profile, said, joystick)

    def heard(
        self, channel: CommandChannel, profile: VehicleProfile, said: float, joystick: Mapping[str, float]
    ) -> Emit | None:
        """The gain the vehicle streams (~2 Hz)."""
        previous, self.said = self.said, said
        if not isinstance(channel, ChainChannel):
            # linear commands follow no gain: a change is said, the first report is not one
            changed = previous is not None and abs(previous - said) > GAIN_TOLERANCE
            return follow(channel, profile, said, joystick) if changed else None
        if not _known(joystick):
            return None
        before = channel.chain.pilot_gain
        decided = follow(channel, profile, said, joystick)
        if decided is None or channel.chain.pilot_gain != before:
            self.refused = None
            return decided
        key = (said, tuple(sorted(joystick.items())))
        if key == self.refused:
            return None
        self.refused = key
        return decided

    def forget(self) -> None:
        """The vehicle restarted: its first report is not a change."""
        self.said = self.refused = None


def _known(joystick: Mapping[str, float]) -> bool:
    """Every joystick parameter came, as a number (a NaN is the preflight's failure, not a gain)."""
    return all(math.isfinite(joystick.get(name, math.nan)) for name in JOYSTICK_DEFAULTS)
