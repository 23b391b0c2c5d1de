"""Vehicle state from MAVLink: LOCAL_POSITION_NED + ATTITUDE, or ODOMETRY, to (t, x, y, psi, u, v, r)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

# ATTITUDE pairs with LOCAL_POSITION_NED when their vehicle timestamps are this close.
PAIR_WINDOW_S = 0.1


@dataclass(frozen=True, slots=True)
class VehicleState:
    """Horizontal-plane state. t is the vehicle's own clock (time_boot_ms / time_usec), psi wrapped."""

    t: float
    x: float  # north, m
    y: float  # east, m
    psi: float  # yaw, rad, as MAVLink sends it: (-pi, pi]
    u: float  # surge, m/s
    v: float  # sway, m/s
    r: float  # yaw rate, rad/s
    source: str  # "odometry" or "local_position+attitude"
    z: float = 0.0  # down (depth), m

    def is_finite(self) -> bool:
        return all(
            math.isfinite(value) for value in (self.t, self.x, self.y, self.psi, self.u, self.v, self.r)
        )


def ned_velocity_to_body(psi: float, vn: float, ve: float) -> tuple[float, float]:
    """Body velocities u, v from the NED velocity rotated by yaw."""
    c, s = math.cos(psi), math.sin(psi)
    return c * vn + s * ve, -s * vn + c * ve


def yaw_from_quaternion(q: Any) -> float:
    w, x, y, z = (float(v) for v in q)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


class StateAssembler:
    """Turns a stream of MAVLink messages into VehicleState records.

    ODOMETRY (where the vehicle sends it) is complete on its own. Otherwise each LOCAL_POSITION_NED is the
    trigger, paired with the latest ATTITUDE within PAIR_WINDOW_S of vehicle time; a position with no
    attitude that recent is not a state (counted in `unpaired`).
    """

    def __init__(self) -> None:
        self._attitude: Any | None = None
        self.unpaired = 0

    def feed(self, msg: Any) -> VehicleState | None:
        kind = msg.get_type()
        if kind == "ATTITUDE":
            self._attitude = msg
            return None
        if kind == "LOCAL_POSITION_NED":
            att = self._attitude
            if att is None or abs(att.time_boot_ms - msg.time_boot_ms) > PAIR_WINDOW_S * 1000:
                self.unpaired += 1
                return None
            u, v = ned_velocity_to_body(att.yaw, msg.vx, msg.vy)
            return VehicleState(
                t=msg.time_boot_ms / 1000.0,
                x=msg.x,
                y=msg.y,
                psi=att.yaw,
                u=u,
                v=v,
                r=att.yawspeed,
                source="local_position+attitude",
                z=msg.z,
            )
        if kind == "ODOMETRY":
            # ODOMETRY velocities are in the child (body) frame for MAV_FRAME_BODY_FRD; x, y in the local one.
            psi = yaw_from_quaternion(msg.q)
            return VehicleState(
                t=msg.time_usec / 1e6,
                x=msg.x,
                y=msg.y,
                psi=psi,
                u=msg.vx,
                v=msg.vy,
                r=msg.yawspeed,
                source="odometry",
                z=msg.z,
            )
        return None
