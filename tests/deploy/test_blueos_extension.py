"""The BlueOS extension (deploy/blueos/): its image's labels as BlueOS's Extensions Manager and Bazaar read
them, and its entrypoint run exactly as the container runs it (no container engine runs on CI's machines):
the page served, BlueOS's /register_service answered, the service flying a SITL over the link it is given,
SIGTERM stopping both."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import time
import tomllib
import urllib.request
from pathlib import Path

import pytest

from auv_npc.harness.launch import CLI, free_tcp_port, free_udp_port, start

BLUEOS = Path(__file__).resolve().parents[2] / "deploy" / "blueos"
TYPES = {"device-integration", "example", "tool", "other"}  # BlueOS's ExtensionType, as its docs give them


def _labels() -> dict[str, str]:
    """LABEL key=value of the Dockerfile, with its ARG defaults put in as `docker build` would."""
    text = (BLUEOS / "Dockerfile").read_text()
    args = dict(re.findall(r'^ARG (\w+)="([^"]*)"', text, re.M))
    labels = {}
    for key, single, double in re.findall(r"""^LABEL (\w+)=(?:'([^']*)'|"((?:[^"\\]|\\.)*)")$""", text, re.M):
        if single:
            labels[key] = single  # no substitution inside single quotes
        else:
            value = double.replace('\\"', '"')
            labels[key] = re.sub(r"\$\{(\w+)\}", lambda m: args[m.group(1)], value)
    return labels


def test_the_labels_are_the_json_blueos_reads_and_name_what_it_needs() -> None:
    labels = _labels()
    pyproject = tomllib.loads((BLUEOS.parents[1] / "pyproject.toml").read_text())
    assert labels["version"] == pyproject["project"]["version"]
    assert labels["type"] in TYPES and labels["requirements"].startswith("core >=")
    tags = json.loads(labels["tags"])
    assert 0 < len(tags) <= 10 and all(re.fullmatch(r"[a-z0-9-]+", t) for t in tags)
    permissions = json.loads(labels["permissions"])
    assert permissions["HostConfig"]["NetworkMode"] == "host"  # the helper finds the page on the host's ports
    assert permissions["HostConfig"]["Binds"] == ["/usr/blueos/extensions/auv-npc:/data"]
    authors = json.loads(labels["authors"])
    assert authors and all({"name", "email"} <= set(a) for a in authors)
    assert json.loads(labels["company"])["name"]
    assert set(json.loads(labels["links"])) == {"website", "support"}
    assert labels["readme"].startswith("https://raw.githubusercontent.com/") and "{tag}" in labels["readme"]


def test_the_image_copies_every_room_and_runs_its_own_entrypoint() -> None:
    text = (BLUEOS / "Dockerfile").read_text()
    pyproject = tomllib.loads((BLUEOS.parents[1] / "pyproject.toml").read_text())
    rooms = set(pyproject["tool"]["setuptools"]["package-dir"].values())
    assert rooms <= set(re.findall(r"^COPY (\S+) \./\1$", text, re.M))
    assert "'.[web]'" in text and '"/opt/auv-npc/deploy/blueos/start.sh"' in text
    assert os.access(BLUEOS / "start.sh", os.X_OK)


def test_the_extensions_default_settings_load() -> None:
    from auv_npc.service.settings import config_from_file

    config = config_from_file(BLUEOS / "serve.toml")
    assert config.mavlink == "tcp:127.0.0.1:5777" and config.arm is False and config.engage == "command"
    assert str(config.out) == "/data/runs" and config.zenoh.connect == ("tcp/127.0.0.1:7447",)


@pytest.mark.integration
def test_the_entrypoint_serves_the_page_and_flies_the_sitl_as_in_the_container(tmp_path: Path) -> None:
    data, bin_dir = tmp_path / "data", tmp_path / "bin"
    bin_dir.mkdir()
    launcher = bin_dir / "auv-npc"  # the image's console script: this interpreter's auv-npc
    launcher.write_text(f'#!/bin/sh\nexec {" ".join(CLI)} "$@"\n')
    launcher.chmod(0o755)
    vehicle, page, zenoh = free_udp_port(), free_tcp_port(), free_tcp_port()
    data.mkdir()
    settings = (BLUEOS / "serve.toml").read_text()
    settings = settings.replace('"tcp:127.0.0.1:5777"', f'"udpin:127.0.0.1:{vehicle}"')
    settings = settings.replace('"/data/runs"', f'"{data / "runs"}"')
    settings = settings.replace('"tcp/127.0.0.1:7447"', f'"tcp/127.0.0.1:{zenoh}"')
    settings = settings.replace('mission = "vehicle"', 'mission = "lawnmower"')  # the SITL stores none
    (data / "serve.toml").write_text(settings)  # as the operator would edit it in the extension's folder
    env = {
        **os.environ,
        "PATH": f"{bin_dir}:{os.environ['PATH']}",
        "AUV_NPC_DATA": str(data),
        "AUV_NPC_WEB_PORT": str(page),
        "AUV_NPC_GCS_LINK": f"udpout:127.0.0.1:{free_udp_port()}",
        "AUV_NPC_ZENOH": f"tcp/127.0.0.1:{zenoh}",  # not the machine's 7447: other tests' sessions meet there
    }
    log = (tmp_path / "entrypoint.log").open("wb")
    entry = subprocess.Popen([str(BLUEOS / "start.sh")], env=env, stdout=log, stderr=subprocess.STDOUT)
    sitl_args = ["--mavlink", f"udpout:127.0.0.1:{vehicle}", "--profile", "bluerov2-heavy"]
    sitl = start(["sitl", *sitl_args, "--out", str(tmp_path / "sitl")], tmp_path / "sitl.log")
    try:
        card = _get_json(f"http://127.0.0.1:{page}/register_service", 60)
        assert {"name", "description", "icon", "company", "version", "webpage", "api"} <= set(card)
        with urllib.request.urlopen(f"http://127.0.0.1:{page}/", timeout=5) as r:
            assert "<title>auv-npc</title>" in r.read().decode()
        deadline = time.monotonic() + 60
        status = {}
        while time.monotonic() < deadline and status.get("phase") != "standby":
            status = _get_json(f"http://127.0.0.1:{page}/api/snapshot", 5)["latest"].get("status", {})
            time.sleep(0.5)
        assert status.get("phase") == "standby" and status.get("armed") is False, status  # never armed by us
    finally:
        entry.send_signal(signal.SIGTERM)
        code = entry.wait(30)
        sitl.stop()
        log.close()
    text = (tmp_path / "entrypoint.log").read_text()
    assert code == 0, text
    assert "service_stop" in text  # the service was stopped, not killed: its neutral and its report
    assert list((data / "runs").iterdir())  # the run folder in the extension's folder


def _get_json(url: str, timeout_s: float) -> dict:
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            with urllib.request.urlopen(url, timeout=5) as r:
                return json.loads(r.read())
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.3)


def _fake_auv_npc(tmp_path: Path, serve_exit: int, web_lives: bool) -> dict[str, str]:
    """An `auv-npc` on PATH that notes each start and plays a service ending with `serve_exit`."""
    bin_dir, data = tmp_path / "bin", tmp_path / "data"
    bin_dir.mkdir()
    data.mkdir()
    fake = bin_dir / "auv-npc"
    web = "exec sleep 60" if web_lives else "sleep 7; exit 1"  # the page ends after one restart
    fake.write_text(
        f'#!/bin/sh\necho "$1" >> {tmp_path / "starts"}\n'
        f'if [ "$1" = web ]; then {web}; fi\nsleep 0.2\nexit {serve_exit}\n'
    )
    fake.chmod(0o755)
    return {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "AUV_NPC_DATA": str(data)}


@pytest.mark.integration
def test_a_run_the_service_aborted_is_not_started_again_and_the_page_stays(tmp_path: Path) -> None:
    env = _fake_auv_npc(tmp_path, serve_exit=3, web_lives=True)
    entry = subprocess.Popen([str(BLUEOS / "start.sh")], env=env, stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)  # time for two restarts, were it to restart
    assert entry.poll() is None  # the page is still up, saying why
    entry.send_signal(signal.SIGTERM)
    _, err = entry.communicate(timeout=10)
    starts = (tmp_path / "starts").read_text().split()
    assert sorted(starts) == ["serve", "web"] and "not started again" in err  # the two start at once


@pytest.mark.integration
def test_a_service_that_ends_otherwise_is_started_again_and_the_container_ends_with_its_page(
    tmp_path: Path,
) -> None:
    env = _fake_auv_npc(tmp_path, serve_exit=1, web_lives=False)
    entry = subprocess.run([str(BLUEOS / "start.sh")], env=env, capture_output=True, text=True, timeout=30)
    assert entry.returncode == 1 and "the page ended" in entry.stderr  # BlueOS restarts the container
    assert sorted((tmp_path / "starts").read_text().split()) == ["serve", "serve", "web"]  # ended 1: again
