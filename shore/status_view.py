"""The service's status record (protocol/telemetry.py `StatusRecord`) as people read it, pure: whether the
service is there, whether its link to the vehicle is, and whether two services share a vehicle id. The
monitor shows it; any other view of the status (a page) would say the same words from here."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

NO_SERVICE_S = 2.0  # ten status records missed (one each 0.2 s): the service is gone, or Zenoh lost it
HEARTBEAT_LOST_S = 2.5  # ArduSub beats at 1 Hz: two missed
STATE_LOST_S = 1.0  # the states come at 20 Hz: twenty missed
SHARED_WITHIN_S = 5.0  # two run ids heard within this long of each other: two services at once
LISTENING = ("standby", "ready", "engaged", "held")  # phases in which the state streams are asked for


def service_verdict(status_age_s: float | None) -> str | None:
    """Why the service is not to be believed there (None: it is)."""
    if status_age_s is None:
        return "NO SERVICE: no status record heard (is `auv-npc serve` running, with telemetry on?)"
    if status_age_s > NO_SERVICE_S:
        return f"NO SERVICE: no status for {status_age_s:.1f} s (the service stopped, or Zenoh lost it)"
    return None


def link_verdict(status: Mapping[str, Any]) -> str:
    """The link to the vehicle as the service sees it: `ok`, or `LINK LOST` and what is missing."""
    heartbeat = status.get("heartbeat_age_s")
    if heartbeat is None:
        return "no vehicle yet (no HEARTBEAT)"
    if heartbeat > HEARTBEAT_LOST_S:
        return f"LINK LOST: no HEARTBEAT for {heartbeat:.1f} s"
    state = status.get("state_age_s")
    if status.get("phase") in LISTENING and state is not None and state > STATE_LOST_S:
        return f"LINK LOST: no state for {state:.1f} s"
    return "ok"


def heard(runs: Mapping[str, tuple[float, float]], run: str, now: float) -> dict[str, tuple[float, float]]:
    """The runs heard lately with `run` heard now: each its (first, last) heard; the long gone forgotten."""
    kept = {r: span for r, span in runs.items() if now - span[1] <= SHARED_WITHIN_S}
    kept[run] = (kept.get(run, (now, now))[0], now)
    return kept


def shared_ids(runs: Mapping[str, tuple[float, float]], now: float) -> list[str]:
    """The run ids heard lately that were heard at the same time as another (each run's (first, last) heard
    overlapping): more than one is two services under one id. A restart is not: the old run's last status
    comes before the new one's first."""
    recent = {run: span for run, span in runs.items() if now - span[1] <= SHARED_WITHIN_S}
    return sorted(
        run
        for run, (first, last) in recent.items()
        if any(o != run and first <= o_last and o_first <= last for o, (o_first, o_last) in recent.items())
    )


def status_lines(status: Mapping[str, Any]) -> list[str]:
    """The vehicle and the mission, two lines."""
    armed = status.get("armed")
    armed_text = "-" if armed is None else ("ARMED" if armed else "disarmed")
    engaged = "ENGAGED" if status.get("engaged") else "not engaged"
    first = f"  {engaged}: {status.get('why')}   vehicle {armed_text} in {status.get('mode') or '-'}"
    depth, target = status.get("depth_m"), status.get("target_depth_m")
    pos, heading = status.get("position"), status.get("heading_deg")
    where = f"N {pos[0]:+.1f} E {pos[1]:+.1f} m" if pos else "-"
    leg = f"{status['leg']}/{status['legs']}" if status.get("leg") is not None else "-"
    to_go = status.get("time_to_go_s")
    second = (
        f"  depth {_num(depth, '.2f')} m (target {_num(target, '.2f')})   position {where}   "
        f"heading {_num(heading, '.1f')} deg   leg {leg}   to go {_num(to_go, '.0f')} s"
    )
    return [first, second]


def link_line(status: Mapping[str, Any]) -> str:
    heartbeat, rate = _num(status.get("heartbeat_age_s"), ".1f"), _num(status.get("state_rate_hz"), ".1f")
    signing, gain = "on" if status.get("signing") else "off", status.get("pilot_gain")
    return (
        f"  vehicle link    {link_verdict(status)}   heartbeat {heartbeat} s ago   states {rate} Hz   "
        f"signing {signing}   rejected frames {status.get('rejected_frames')}   pilot gain {_percent(gain)}"
    )


def _percent(gain: float | None) -> str:
    return "-" if gain is None else f"{gain * 100:.0f} %"


def _num(value: float | None, fmt: str) -> str:
    return "-" if value is None else format(value, fmt)
