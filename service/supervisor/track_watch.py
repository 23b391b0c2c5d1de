"""Is the vehicle following its mission? Pure: its distances from where the mission says it should be, in;
a verdict out.

A vehicle that does not answer its commands (a pilot's input hold the service never heard of, so that ArduSub
adds half a stick ahead to every command; a thruster lost; a current beyond its thrust; a vehicle weaker
than its profile) is otherwise flown on, further and further off, to "mission flown to its end": the Heavy's
lawnmower under a hidden hold of x = 600 ended 8.9 m RMS and 33 m off its path, exit 0.

Two distances are watched, each with its own limit (PATH, DEPTH). The planar one is the one the metrics
score, from the mission's reference at this mission time (the rejoin left out); the depth one is the depth
error the metrics score, from the depth plan at this mission time, where the plan holds a depth (a vehicle
at a low gain may lag a climb further than DEPTH allows and still follow it: `Pilot.off_depth`). Both are
large wherever the vehicle has to catch up: after a start off the path, a takeover the mission time ran on
through, a link outage. So a verdict needs a distance beyond its limit and not closing: over each FOR_S
beyond it, the vehicle must have come at least the limit's closing_m nearer (a catch-up at the Heavy's 0.43
m/s to spare comes 4.3 m nearer; takeovers of 150 and 300 s on its lawnmower are flown to the end). Each
engagement's first GRACE_S are not watched: at a long delay on a mismatched plant the rejoin goes away
before it comes back (Example 5's everything at once at d = 4 s is 5.8 m off its reference 15 s in, and
settles at 33 s). Settled, the MAVLink tests fly within 1 m of their path and 0.1 m of their depth.
"""

from __future__ import annotations

from dataclasses import dataclass

FOR_S = 10.0  # s of vehicle time beyond a limit in which the vehicle must come its closing_m nearer
GRACE_S = 60.0  # s of vehicle time from each engagement not watched: the rejoin's (33 s at worst, above)


@dataclass(frozen=True, slots=True)
class Limit:
    """How far off one distance may be, and how much nearer it must come in FOR_S when it is beyond."""

    what: str  # what it is off: the verdict's words
    off_m: float
    closing_m: float
    causes: str  # what a vehicle off this way may have: the verdict's words


# 5 m: five times the noisiest settled run's largest error
PATH = Limit("path", 5.0, 1.0, "the pilot's input hold? a thruster? a current beyond its thrust?")
# The depth plan's limit is tighter: a vehicle planned 2 m deep that a held z or a lost vertical thruster
# takes to the surface is at most 2 m off. A catch-up at the profile's depth rate (0.2 m/s for the Heavy)
# comes 2 m nearer in FOR_S; at a 25 % gain, 1.4 m (its 0.14 m/s climb).
DEPTH = Limit("depth plan", 1.0, 0.5, "the pilot's input hold? a vertical thruster? its buoyancy?")


@dataclass(frozen=True, slots=True)
class OffTrack:
    """A verdict: the vehicle not following its mission."""

    t: float  # vehicle time
    what: str  # what it is off (Limit.what)
    reason: str


class _Beyond:
    """One distance: since when it is beyond its limit, and how far it was then."""

    def __init__(self, limit: Limit) -> None:
        self.limit = limit
        self._window: tuple[float, float] | None = None  # (t, distance) where the distance went beyond

    def restart(self) -> None:
        self._window = None

    def observe(self, t: float, distance_m: float) -> OffTrack | None:
        if not distance_m > self.limit.off_m:  # NaN too: the controller refuses it
            self._window = None
            return None
        if self._window is None or t < self._window[0]:
            self._window = (t, distance_m)
        since, then = self._window
        if t - since < FOR_S:
            return None
        if distance_m <= then - self.limit.closing_m:  # catching up: a new window from here
            self._window = (t, distance_m)
            return None
        reason = (
            f"the vehicle is {distance_m:.1f} m off its {self.limit.what} and not closing ({then:.1f} m "
            f"{t - since:.0f} s before): it does not answer its commands ({self.limit.causes})"
        )
        return OffTrack(t, self.limit.what, reason)


class TrackWatch:
    def __init__(self) -> None:
        self._first: float | None = None  # vehicle time of this engagement's first command
        self._path, self._depth = _Beyond(PATH), _Beyond(DEPTH)

    def restart(self) -> None:
        """A new engagement: nothing seen yet."""
        self._first = None
        self._path.restart()
        self._depth.restart()

    def observe(self, t: float, off_path_m: float, off_depth_m: float = 0.0) -> OffTrack | None:
        """The distances at vehicle time t (m off the path in the plane, m off the depth plan); a reason to
        stop flying when one stays beyond its limit, not closing."""
        if self._first is None or t < self._first:  # the first, or a vehicle clock that went back
            self._first = t
        if t - self._first < GRACE_S:
            self._path.restart()
            self._depth.restart()
            return None
        path, depth = self._path.observe(t, off_path_m), self._depth.observe(t, abs(off_depth_m))
        return path if path is not None else depth
