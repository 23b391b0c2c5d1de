"""Runs never overwrite runs: each `serve --out D` writes a folder of its own in D, `D/latest` the newest."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest

from auv_npc.harness.launch import fly, free_udp_port, read_json, run_cli

pytestmark = pytest.mark.integration


def _snapshot(folder: Path) -> dict[str, str]:
    """Every file under folder (links not followed) by its bytes' hash."""
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.is_symlink() and "latest" not in p.parts
    }


def test_a_failed_start_after_a_good_run_leaves_the_good_run_whole_and_makes_its_own(tmp_path: Path) -> None:
    out = tmp_path / "runs"
    good, _ = fly(
        out, ["--clock", "lockstep", "--duration", "10"], ["--arm", "--duration", "10", "--no-telemetry"]
    )
    good_run = (out / "latest").resolve()
    assert good["duration_s"] == pytest.approx(10.0, abs=0.1) and (good_run / "trace.npz").is_file()
    before = _snapshot(out)
    # nobody at this port: no HEARTBEAT, exit 1 after the timeout
    port = free_udp_port()
    failed = run_cli(
        [
            "serve",
            "--mavlink",
            f"udpin:127.0.0.1:{port}",
            "--heartbeat-timeout",
            "1",
            "--no-telemetry",
            "--out",
            str(out),
        ],
        timeout=60,
    )
    assert failed.returncode == 1, failed.stderr
    assert _snapshot(out).items() >= before.items()  # every file there before, byte for byte
    new_run = (out / "latest").resolve()
    assert new_run != good_run and new_run.parent == out.resolve()
    assert os.readlink(out / "latest") == new_run.name
    assert read_json(new_run / "metrics.json")["states_received"] == 0
    assert read_json(good_run / "metrics.json")["duration_s"] == good["duration_s"]
    assert not (new_run / "trace.npz").exists()
