"""What a SITL run leaves behind: sitl.json, the vehicle's own account of the run."""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

from auv_npc.protocol.ids import mode_name

if TYPE_CHECKING:
    from auv_npc.sitl.server import SitlServer


def sitl_report(s: SitlServer, wall_time: float) -> dict[str, object]:
    lc = s.downlink.counters
    stepping = time.monotonic() - s.clock_started if s.clock_started is not None else 0.0
    mc = s.gcs.last_manual_control
    return {
        "clock": s.config.clock,
        "sim_time_s": s.t,
        "wall_time_s": wall_time,
        "stepping_wall_time_s": stepping,  # since simulated time began to move
        "speed_x": s.t / stepping if stepping > 0 else None,
        "missed_deadlines": s.missed_deadlines,
        "commands_applied": s.sub.applied,
        "commands_ignored": dict(s.sub.ignored),
        "commands_lost_on_uplink": s.uplink.counters.commands_lost,
        "manual_control_by_mode": {mode_name(m): n for m, n in s.manual_control_by_mode.items()},
        "failsafes": s.sub.failsafes,
        "armed": s.sub.armed,
        "mode": mode_name(s.sub.mode),
        "last_manual_control": None if mc is None else [mc.x, mc.y, mc.z, mc.r],
        "downlink": {
            "sent": lc.sent,
            "lost": lc.lost,
            "duplicated": lc.duplicated,
            "reordered": lc.reordered,
        },
        "received": dict(s.received),
        "link": {**vars(s.codec.counters), **vars(s.transport.counters)},
        "final_state": {"x": s.state[0], "y": s.state[1], "psi": s.state[2]},
        "navigation": s.navigation.counts,  # the autopilot's fixes used and refused, DVL samples dropped
        "params": dict(s.sub.params),
    }
