"""CPU time of child processes, for the figures of what a run cost."""

from __future__ import annotations

import resource


def children_cpu_s() -> float:
    """CPU seconds (user + system) of this process's children that have ended and been waited for, with
    theirs in turn: a difference around one child's wait is that child's cost."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime
