"""Is the vehicle where the controller is taking it? Pure: the controller's position error in, a verdict out.

A vehicle that does not answer its commands (a pilot's input hold the service never heard of, so that ArduSub
adds half a stick ahead to every command; a thruster lost; a current beyond its thrust; a vehicle weaker
than its profile) is otherwise flown on, further and further off, to "mission flown to its end": the Heavy's
lawnmower under a hidden hold of x = 600 ended 8.9 m RMS and 33 m off its path, exit 0. The error is the
controller's own, against its reference, which rejoins the path from wherever guidance engages; but the
rejoin is not flown closely at a long delay on a mismatched plant (Example 5's everything at once at d = 4 s
is 5.8 m off its reference 15 s in, and settles at 33 s), so each engagement's first minute is not watched.
After it the MAVLink tests fly within 1 m (everything at once: 0.32 m; the Heavy's lawnmower 0.003 m).
"""

from __future__ import annotations

OFF_PATH_M = 5.0  # m from the reference: five times the noisiest settled run's largest error
FOR_S = 10.0  # s of vehicle time beyond it, without once coming back: a turn's overshoot comes back sooner
GRACE_S = 60.0  # s of vehicle time from each engagement not watched: the rejoin's (33 s at worst, above)


class TrackWatch:
    def __init__(self) -> None:
        self._since: float | None = None  # vehicle time the error went beyond OFF_PATH_M
        self._first: float | None = None  # vehicle time of this engagement's first command

    def restart(self) -> None:
        """A new engagement: nothing seen yet."""
        self._since = self._first = None

    def observe(self, t: float, error_m: float) -> str | None:
        """The error at vehicle time t; a reason to stop flying when it has stayed beyond the limit."""
        if self._first is None or t < self._first:  # the first, or a vehicle clock that went back
            self._first = t
        if t - self._first < GRACE_S or not error_m > OFF_PATH_M:  # NaN too: the controller refuses it
            self._since = None
            return None
        if self._since is None or t < self._since:
            self._since = t
        if t - self._since < FOR_S:
            return None
        return (
            f"the vehicle is {error_m:.1f} m off its path, beyond {OFF_PATH_M:g} m for {FOR_S:g} s: it does "
            "not answer its commands (the pilot's input hold? a thruster? a current beyond its thrust?)"
        )
