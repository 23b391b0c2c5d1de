"""Preflight, over time: what the vehicle has said so far (its checks in preflight_checks.py), when to tell
the operator (the `preflight` and `no_position` events) and what to ask the vehicle for. Pure: observations
in, with the caller's monotonic clock; actions out."""

from __future__ import annotations

from collections import deque
from dataclasses import replace

from auv_npc.protocol.ids import (
    MAV_CMD_REQUEST_MESSAGE,
    MSG_ID_EKF_STATUS_REPORT,
)
from auv_npc.protocol.mission_ids import MSG_ID_GPS_GLOBAL_ORIGIN
from auv_npc.protocol.vehicle_commands import message_interval
from auv_npc.service.actions import Action, Emit, RequestParams, SendCommand
from auv_npc.service.supervisor.preflight_checks import (
    FRAME_PARAM,
    GAIN_PARAMS,
    HINT,
    Check,
    CheckStatus,
    Expectations,
    Observations,
    evaluate,
    summary,
)

NO_POSITION_S = 4.5  # a vehicle without LOCAL_POSITION_NED is named this long after asking (within 5 s)
NO_POSITION_REPEAT_S = 10.0
SETTLE_S = 1.5  # the first `preflight` event once the streams have had this long to flow
EKF_INTERVAL_S = 1.0  # ArduSub's EXTRA3 group, which carries EKF_STATUS_REPORT, defaults to a few Hz
ASK_EVERY_S = 2.0
LOOK_EVERY_S = 0.1
MAX_ASKS = 5


class Preflight:
    """The observations as they come, when to say what, and what to ask the vehicle for (the feeding
    logic the supervisor would otherwise carry)."""

    def __init__(self, expect: Expectations) -> None:
        self.expect = expect
        self.obs = Observations()
        self._positions: deque[tuple[float, float]] = deque(maxlen=9)
        self._requested_at: float | None = None  # when the state streams were first asked for
        self._reported: tuple[tuple[str, CheckStatus], ...] | None = None
        self._next_no_position: float | None = None
        self._asks = {"frame": 0, "gain": 0, "ekf": 0, "origin": 0}
        self._next_ask = 0.0
        self._attitude_at: float | None = None  # plain attributes on the hot path (a flood of ATTITUDE)
        self._next_look = 0.0

    # ---- observations --------------------------------------------------------------------------------------
    def _set(self, **changes: object) -> None:
        self.obs = replace(self.obs, **changes)  # type: ignore[arg-type]

    def heartbeat(self, vehicle_type: int) -> None:
        if self.obs.vehicle_type != vehicle_type or not self.obs.frames_arrived:
            self._set(vehicle_type=vehicle_type, frames_arrived=True)

    def running_gain(self, gain: float | None) -> None:
        """The pilot gain the vehicle streams (its PilotGain): the one its joystick runs now. None: the
        vehicle restarted, and what it ran before is not what it runs."""
        if gain != self.obs.running_gain:
            self._set(running_gain=gain)

    def param(self, name: str, value: float) -> None:
        if name == FRAME_PARAM:
            self._set(frame=value)
        elif name in GAIN_PARAMS:
            seen = {**dict(self.obs.joystick), name: value}
            self._set(joystick=tuple(sorted(seen.items())))

    def ekf(self, flags: int) -> None:
        if flags != self.obs.ekf_flags:
            self._set(ekf_flags=flags)

    def origin(self, lat: float, lon: float) -> None:
        self._set(origin=(lat, lon))

    def mission_extent(self, metres: float | None) -> None:
        self._set(mission_extent_m=metres)

    def position(self, now: float, vehicle_time: float) -> None:
        self._positions.append((now, vehicle_time))

    def attitude(self, now: float) -> None:
        self._attitude_at = now

    # ---- results -------------------------------------------------------------------------------------------
    def checks(self, now: float) -> tuple[Check, ...]:
        self._set(positions=tuple(self._positions), attitude_at=self._attitude_at)
        return evaluate(self.expect, self.obs, now)

    def problems(self, now: float) -> tuple[str, ...]:
        """One line per failing check: engaging is refused while there is any."""
        return tuple(f"{c.name}: {c.line}" for c in self.checks(now) if c.status is CheckStatus.FAIL)

    def tick(self, now: float, streaming: bool) -> list[Action]:
        """What to say and ask for now; `streaming`: the state streams have been asked for."""
        if not streaming:
            return self._asks_due(now, frame_only=True)
        if self._requested_at is None:
            self._requested_at, self._next_ask = now, now
            self._next_no_position = now + NO_POSITION_S
        out = self._asks_due(now, frame_only=False)
        if now < self._next_look:  # the loop ticks on every datagram: look ten times a second
            return out
        self._next_look = now + LOOK_EVERY_S
        checks = self.checks(now)
        # flowing: a full window of positions (a lockstep run gets it in milliseconds), or a while of anything
        full = len(self._positions) == self._positions.maxlen
        flowing = self._attitude_at is not None or self._positions
        if full or now - self._requested_at >= (SETTLE_S if flowing else NO_POSITION_S):
            key = tuple((c.name, c.status) for c in checks)
            if key != self._reported:
                self._reported = key
                failing = sum(c.status is CheckStatus.FAIL for c in checks)
                level = "warn" if failing else "info"
                fields = {c.name: {"status": c.status.value, "line": c.line} for c in checks}
                out.append(Emit(level, "preflight", summary(checks), None, fields))
        out += self._no_position(now, checks[2])
        return out

    def _no_position(self, now: float, check: Check) -> list[Action]:
        recent = self._positions and now - self._positions[-1][0] <= NO_POSITION_S
        if recent or self._next_no_position is None or now < self._next_no_position:
            if recent:
                self._next_no_position = now + NO_POSITION_S  # a position lost later is named as late
            return []
        self._next_no_position = now + NO_POSITION_REPEAT_S
        seen = "ATTITUDE arrives" if self.obs.attitude_at is not None else "nor ATTITUDE"
        last = self._positions[-1][0] if self._positions else self._requested_at
        since = f"{now - (last if last is not None else now):.1f} s"
        text = f"no LOCAL_POSITION_NED from the vehicle in {since} ({seen}): it has no position estimate"
        text += f" — {HINT}"
        return [Emit("warn", "no_position", text, None, {"attitude": self.obs.attitude_at is not None})]

    def _asks_due(self, now: float, frame_only: bool) -> list[Action]:
        """FRAME_CONFIG (the start-up asks first, with the sysid parameters), EKF_STATUS_REPORT's stream and
        GPS_GLOBAL_ORIGIN: asked again every few seconds until they come, a few times."""
        if now < self._next_ask or frame_only:
            return []
        self._next_ask = now + ASK_EVERY_S
        out: list[Action] = []
        if self.obs.frame is None and self.expect.frame is not None and self._ask("frame"):
            out.append(RequestParams((FRAME_PARAM,)))
        missing = tuple(n for n in GAIN_PARAMS if n not in dict(self.obs.joystick))
        if missing and self.expect.pilot_gain is not None and self._ask("gain"):
            out.append(RequestParams(missing))
        if self.obs.ekf_flags is None and self._ask("ekf"):
            out += [
                SendCommand("stream_ekf", *message_interval(MSG_ID_EKF_STATUS_REPORT, EKF_INTERVAL_S)),
                SendCommand("ekf_status", MAV_CMD_REQUEST_MESSAGE, (float(MSG_ID_EKF_STATUS_REPORT),)),
            ]
        if self.obs.origin is None and self._ask("origin"):
            out.append(SendCommand("origin", MAV_CMD_REQUEST_MESSAGE, (float(MSG_ID_GPS_GLOBAL_ORIGIN),)))
        return out

    def _ask(self, what: str) -> bool:
        self._asks[what] += 1
        return self._asks[what] <= MAX_ASKS
