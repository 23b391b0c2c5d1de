"""The operator's page in a real browser (Debian's headless Chromium, driven by Playwright) against the SITL,
the service and `auv-npc router`, all real processes on loopback: the page shows the vehicle, engage and
stop reach the vehicle, a lost link and a dead service are told apart, bad requests are refused."""

from __future__ import annotations

import http.client
import itertools
import json
import math
import os
import re
import shutil
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import pytest

from auv_npc.harness.launch import Proc, free_tcp_port, start, start_pair
from auv_npc.harness.routed import NEUTRAL, Routed

pytestmark = pytest.mark.integration
CHROMIUM = os.environ.get("AUV_NPC_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
sync_api = pytest.importorskip("playwright.sync_api", reason="no playwright (the test extra installs it)")
if CHROMIUM is None:
    pytest.skip("no Chromium: `apt-get install chromium` (.ci/run installs it)", allow_module_level=True)
ROV = ["--profile", "bluerov2-heavy"]
PAGE = {"X-Auv-Npc": "page"}  # what the page's script sends with each action
SCREENSHOT = os.environ.get("AUV_NPC_SCREENSHOT")  # where to keep a picture of the page (the README's)


class Site:
    """The router, SITL, a service and the page's server; the service joins the page's Zenoh session."""

    def __init__(self, tmp: Path) -> None:
        self.net = Routed(tmp)
        self.tmp, self.zenoh, self.port = tmp, free_tcp_port(), free_tcp_port()
        gcs = f"udpout:127.0.0.1:{self.net.gcs_port}"
        args = ["web", "--port", str(self.port), "--zenoh-listen", f"tcp/127.0.0.1:{self.zenoh}"]
        self.web = start([*args, "--mavlink", gcs], tmp / "web.log")
        _wait_http(self.url, self.web)

    def serve(self, *args: str) -> Proc:
        connect = ["--zenoh-connect", f"tcp/127.0.0.1:{self.zenoh}", "--mission", "lawnmower", *ROV]
        return self.net.serve(0, *connect, *args, telemetry=True)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}/"

    def close(self) -> None:
        self.web.stop()
        self.net.close()


def _wait_http(url: str, web: Proc) -> None:
    """Until the page's server answers (its log, if it never does)."""
    deadline = time.monotonic() + 30
    while True:
        try:
            urllib.request.urlopen(url + "register_service", timeout=5).close()
            return
        except OSError:
            assert time.monotonic() < deadline, web.text()
            time.sleep(0.2)


@pytest.fixture
def browser() -> Iterator[object]:
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield b
        b.close()


def _text(page: object, element: str) -> str:
    return page.text_content(f"#{element}") or ""  # type: ignore[attr-defined]


def _until(page: object, element: str, wanted: str, timeout_s: float) -> float:
    """Seconds until #element's text contains `wanted` (fails after timeout_s)."""
    t0 = time.monotonic()
    page.wait_for_function(  # type: ignore[attr-defined]
        "([id, want]) => (document.getElementById(id).textContent || '').includes(want)",
        arg=[element, wanted],
        timeout=timeout_s * 1000,
    )
    return time.monotonic() - t0


def _position(page: object) -> tuple[float, float]:
    north, east = re.fullmatch(r"N (\S+) m, E (\S+) m", _text(page, "position")).groups()  # type: ignore[union-attr]
    return float(north), float(east)


def _click(page: object, action: str) -> str:
    page.click(f"#btn-{action}")  # type: ignore[attr-defined]
    page.wait_for_function(  # type: ignore[attr-defined]
        "() => !document.getElementById('answer').textContent.includes('asking')", timeout=15000
    )
    return _text(page, "answer")


def test_the_page_flies_the_vehicle_engage_and_stop_reach_it_and_a_lost_link_shows(
    tmp_path: Path, browser: object
) -> None:
    site = Site(tmp_path)
    try:
        service = site.serve("--arm")
        sitl = site.net.sitl(*ROV)
        service.wait_for("waiting_for_start", 60)
        page = browser.new_page(viewport={"width": 1280, "height": 900})  # type: ignore[attr-defined]
        t0 = time.monotonic()
        page.goto(site.url)
        _until(page, "position", "N ", 10)
        first_position_s = time.monotonic() - t0
        print(f"page load to the first vehicle position: {first_position_s:.2f} s")
        assert first_position_s <= 2.0
        assert _text(page, "armed") == "ARMED in MANUAL" and _text(page, "link") == "ok"
        assert _text(page, "engaged") == "not engaged" and site.net.manual_controls() == []
        assert _text(page, "gain") == "100 %"  # the Heavy's sticks are computed for ArduSub's gain

        asked = time.monotonic()
        answer = _click(page, "engage")
        assert "start: ACCEPTED" in answer, answer
        _until(page, "engaged", "ENGAGED", 10)
        other = browser.new_page()  # type: ignore[attr-defined]
        other.goto(site.url)  # a second browser sees the same, and takes nothing from the first
        _until(other, "engaged", "ENGAGED", 5)
        before, at, where = int(_text(page, "updates")), time.monotonic(), _position(page)
        time.sleep(6.0)
        rate = (int(_text(page, "updates")) - before) / (time.monotonic() - at)
        print(f"page updates with a newer state: {rate:.1f} a second")
        assert rate >= 5.0
        moved = math.dist(where, _position(page))
        print(f"the page's vehicle moved {moved:.2f} m in 6 s")
        assert " of " in _text(page, "leg") and moved > 0.5  # the vehicle is seen moving along the path
        flown = [axes for when, axes in site.net.manual_controls() if when > asked]
        assert len(flown) > 40 and any(axes != NEUTRAL for axes in flown)
        if SCREENSHOT:
            page.screenshot(path=SCREENSHOT, full_page=True)

        asked = time.monotonic()
        answer = _click(page, "stop")
        stopped = time.monotonic()  # the answer, and the service's reason after it, are in
        assert "stop: ACCEPTED" in answer, answer
        _until(page, "engaged", "not engaged", 5)
        _until(other, "engaged", "not engaged", 5)
        time.sleep(2.0)
        since = [(when, axes) for when, axes in site.net.manual_controls() if when > asked]
        assert since and since[-1][1] == NEUTRAL  # the last the vehicle got: neutral (the burst)
        tail = [(when, axes) for when, axes in since if when > stopped]
        assert all(axes == NEUTRAL for _, axes in tail)  # then nothing but the burst's end
        assert all(when < stopped + 1.0 for when, _ in tail)
        log = _text(page, "log")
        assert "page_engage" in log and "page_stop" in log and "guidance_released" in log
        answer = _click(other, "resume")  # from the other browser: the mission goes on where it was
        assert "resume: ACCEPTED" in answer, answer
        _until(page, "engaged", "ENGAGED", 10)
        assert "page_resume" in _text(page, "log")

        sitl.stop()  # the link drops: the page says so, and that the service is still there
        lost = time.monotonic()
        _until(page, "link", "LINK LOST", 5)
        lost_after_s = time.monotonic() - lost
        print(f"lost link shown after {lost_after_s:.2f} s")
        assert lost_after_s <= 2.0 and _text(page, "service") == "ok"
    finally:
        site.close()


def test_refused_actions_say_why_and_send_nothing_and_a_restarted_service_is_seen(
    tmp_path: Path, browser: object
) -> None:
    site = Site(tmp_path)
    try:
        service = site.serve()  # never arms: the vehicle stays disarmed
        site.net.sitl(*ROV)
        service.wait_for("waiting_for_start", 60)
        page = browser.new_page()  # type: ignore[attr-defined]
        page.goto(site.url)
        _until(page, "armed", "disarmed", 10)
        answer = _click(page, "engage")
        assert "DENIED" in answer and "not armed in MANUAL" in answer, answer
        answer = _click(page, "stop")
        assert "nothing to stop" in answer, answer
        time.sleep(1.0)
        assert site.net.manual_controls() == []  # nothing reached the vehicle
        for path, headers, data, status in (
            ("api/action/arm", PAGE, None, 404),  # not an action the page has
            ("api/action/engage", {}, None, 403),  # not asked by the page's script (another site's form)
            ("api/action/engage", {**PAGE, "Origin": "http://elsewhere.example"}, None, 403),
        ):
            request = urllib.request.Request(site.url + path, data=data, headers=headers, method="POST")
            with pytest.raises(urllib.error.HTTPError) as refused:
                urllib.request.urlopen(request, timeout=10)
            assert refused.value.code == status, path
        big = http.client.HTTPConnection("127.0.0.1", site.port, timeout=10)  # 2 MiB announced, none sent:
        big.putrequest("POST", "/api/mission?name=big.plan")  # refused on the length, before any is read
        for name, value in {**PAGE, "Content-Length": str(2 << 20)}.items():
            big.putheader(name, value)
        big.endheaders()
        assert big.getresponse().status == 413
        big.close()

        service.stop()  # the service goes: the page says so, not that the link is lost
        _until(page, "service", "NO SERVICE", 5)
        assert "LINK LOST" not in _text(page, "link")
        site.serve()  # and comes back: the page follows it, and it is one service, not two
        _until(page, "service", "ok", 60)
        _until(page, "armed", "disarmed", 10)
        time.sleep(1.0)
        assert page.is_hidden("#services")  # type: ignore[attr-defined]
    finally:
        site.close()


HOME = ("56.1509", "10.2252")  # harbour_survey.plan's planned home
PLAN = Path(__file__).resolve().parents[1] / "service" / "mission" / "fixtures" / "harbour_survey.plan"


def test_a_plan_uploaded_from_the_page_is_flown_and_what_is_no_mission_is_refused(
    tmp_path: Path, browser: object
) -> None:
    site = Site(tmp_path)
    try:
        site.net.sitl(*ROV, "--home", *HOME)
        page = browser.new_page()  # type: ignore[attr-defined]
        page.goto(site.url)
        _until(page, "service", "NO SERVICE", 10)  # no service yet: the vehicle alone, its mission empty
        not_a_plan = {"name": "notes.txt", "mimeType": "text/plain", "buffer": b"hello"}
        page.set_input_files("#mission-file", files=[not_a_plan])  # type: ignore[attr-defined]
        assert "only a QGroundControl .plan goes to the vehicle" in _click(page, "upload")
        broken = {"name": "broken.plan", "mimeType": "application/json", "buffer": b'{"fileType": "Plan",'}
        page.set_input_files("#mission-file", files=[broken])  # type: ignore[attr-defined]
        answer = _click(page, "upload")
        assert "not sent to the vehicle: broken.plan: not valid JSON" in answer, answer
        page.set_input_files("#mission-file", str(PLAN))  # type: ignore[attr-defined]
        answer = _click(page, "upload")
        assert "items stored on the vehicle" in answer, answer
        # the vehicle's own mission, as QGC would have stored it: the service downloads and flies it
        service = site.serve("--mission", "vehicle", "--arm", "--engage", "on-arm")
        service.wait_for("guidance_engaged", 90)
        _until(page, "leg", " of 11", 20)  # harbour_survey's legs, as the vehicle gave them to the service
        assert "to item 2" in service.text()  # the vehicle's items: downloaded, not read from the file
        log = _text(page, "log")
        assert log.count("not sent to the vehicle") == 2 and "stored on the vehicle" in log
    finally:
        site.close()


def test_the_page_keeps_up_with_a_400_s_lockstep_run_without_a_backlog(
    tmp_path: Path, browser: object
) -> None:
    zenoh, port = free_tcp_port(), free_tcp_port()
    listen = ["--zenoh-listen", f"tcp/127.0.0.1:{zenoh}"]
    web = start(["web", "--port", str(port), *listen], tmp_path / "web.log")
    try:
        url = f"http://127.0.0.1:{port}/"
        _wait_http(url, web)
        page = browser.new_page()  # type: ignore[attr-defined]
        page.goto(url)
        _until(page, "service", "NO SERVICE", 10)
        connect = ["--zenoh-connect", f"tcp/127.0.0.1:{zenoh}"]
        sitl, service = start_pair(
            tmp_path,
            ["--clock", "lockstep", "--duration", "400"],
            ["--arm", "--duration", "400", *connect, "--out", str(tmp_path)],
        )
        _until(page, "engaged", "ENGAGED", 60)
        before, at = int(_text(page, "updates")), time.monotonic()
        assert service.wait(300) == 0, service.text()[-2000:]
        elapsed = time.monotonic() - at
        rate = (int(_text(page, "updates")) - before) / elapsed
        time.sleep(0.5)  # the last records through Zenoh and one more update
        last = page.evaluate("() => view.latest.state.vehicle_time")  # type: ignore[attr-defined]
        metrics = json.loads((tmp_path / "latest" / "metrics.json").read_text())
        # The rate is printed, not held to 5 Hz: flown 60x faster than real time, on two cores shared with the
        # SITL, the service, its telemetry worker and the browser, new states reach the page ~4 times a second
        # (the realtime test holds it to 5 Hz; a 10-minute realtime run: test_..._a_long_realtime_run)
        print(f"400 s lockstep in {elapsed:.1f} s: {rate:.1f} page updates a second, last state t {last}")
        assert rate > 0 and metrics["states_received"] == 8001
        assert last >= 399.0  # the page shows the run's end: it is not behind
        sitl.wait(30)
    finally:
        web.stop()


SOAK_S = float(os.environ.get("AUV_NPC_PAGE_SOAK_S", "0"))


@pytest.mark.skipif(SOAK_S <= 0, reason="a long run, on demand: AUV_NPC_PAGE_SOAK_S=600 (seconds)")
def test_the_page_keeps_up_over_a_long_realtime_run(tmp_path: Path, browser: object) -> None:
    site = Site(tmp_path)
    try:
        service = site.serve("--arm", "--engage", "on-arm")
        site.net.sitl(*ROV)
        page = browser.new_page()  # type: ignore[attr-defined]
        page.goto(site.url)
        _until(page, "engaged", "ENGAGED", 90)
        samples = []  # (wall, fresh updates, state time on the page)
        end = time.monotonic() + SOAK_S
        while time.monotonic() < end:
            time.sleep(10.0)
            t = page.evaluate("() => view.latest.state.vehicle_time")  # type: ignore[attr-defined]
            samples.append((time.monotonic(), int(_text(page, "updates")), t))
        rates = [(b[1] - a[1]) / (b[0] - a[0]) for a, b in itertools.pairwise(samples)]
        lags = [round(b[0] - a[0] - (b[2] - a[2]), 2) for a, b in itertools.pairwise(samples)]
        print(
            f"{SOAK_S:.0f} s realtime: fresh updates a second min {min(rates):.1f}, median "
            f"{sorted(rates)[len(rates) // 2]:.1f}; the page's state clock against the wall's, each 10 s: "
            f"worst {max(abs(x) for x in lags):.2f} s"
        )
        assert min(rates) >= 5.0 and max(abs(x) for x in lags) < 1.0  # keeping up, no backlog building
        assert service.popen.poll() is None
    finally:
        site.close()
