"""Is the vehicle following its mission? Pure: its distance from where the mission says it should be, in;
a verdict out.

A vehicle that does not answer its commands (a pilot's input hold the service never heard of, so that ArduSub
adds half a stick ahead to every command; a thruster lost; a current beyond its thrust; a vehicle weaker
than its profile) is otherwise flown on, further and further off, to "mission flown to its end": the Heavy's
lawnmower under a hidden hold of x = 600 ended 8.9 m RMS and 33 m off its path, exit 0.

The distance is the one the metrics score, from the mission's reference at this mission time (the rejoin left
out), so it is large wherever the vehicle has to catch up: after a start off the path, a takeover the mission
time ran on through, a link outage. So a verdict needs the distance beyond OFF_PATH_M and not closing: over
each FOR_S beyond it, the vehicle must have come at least CLOSING_M nearer (a catch-up at the Heavy's 0.43 m/s
to spare comes 4.3 m nearer; takeovers of 150 and 300 s on its lawnmower are flown to the end). Each
engagement's first GRACE_S are not watched: at a long delay on a mismatched plant the rejoin goes away before
it comes back (Example 5's everything at once at d = 4 s is 5.8 m off its reference 15 s in, and settles at 33
s). Settled, the MAVLink tests fly within 1 m.
"""

from __future__ import annotations

OFF_PATH_M = 5.0  # m: five times the noisiest settled run's largest error
FOR_S = 10.0  # s of vehicle time beyond it ...
CLOSING_M = 1.0  # ... in which the vehicle comes at least this much nearer, or it is not following
GRACE_S = 60.0  # s of vehicle time from each engagement not watched: the rejoin's (33 s at worst, above)


class TrackWatch:
    def __init__(self) -> None:
        self._first: float | None = None  # vehicle time of this engagement's first command
        self._window: tuple[float, float] | None = None  # (t, distance) where the distance went beyond

    def restart(self) -> None:
        """A new engagement: nothing seen yet."""
        self._first = self._window = None

    def observe(self, t: float, distance_m: float) -> str | None:
        """The distance at vehicle time t; a reason to stop flying when it stays beyond, not closing."""
        if self._first is None or t < self._first:  # the first, or a vehicle clock that went back
            self._first = t
        if t - self._first < GRACE_S or not distance_m > OFF_PATH_M:  # NaN too: the controller refuses it
            self._window = None
            return None
        if self._window is None or t < self._window[0]:
            self._window = (t, distance_m)
        since, then = self._window
        if t - since < FOR_S:
            return None
        if distance_m <= then - CLOSING_M:  # catching up: a new window from here
            self._window = (t, distance_m)
            return None
        return (
            f"the vehicle is {distance_m:.1f} m off its path and not closing ({then:.1f} m {t - since:.0f} s "
            "before): it does not answer its commands (the pilot's input hold? a thruster? a current beyond "
            "its thrust?)"
        )
