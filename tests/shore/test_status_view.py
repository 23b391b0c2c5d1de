from auv_npc.shore.status_view import link_line, link_verdict, service_verdict, shared_ids, status_lines

FLYING = {
    "phase": "engaged",
    "engaged": True,
    "why": "flying the mission",
    "armed": True,
    "mode": "MANUAL",
    "heartbeat_age_s": 0.4,
    "state_age_s": 0.02,
    "state_rate_hz": 20.0,
    "depth_m": 1.02,
    "target_depth_m": 1.0,
    "position": [12.34, -4.5],
    "heading_deg": 87.2,
    "leg": 3,
    "legs": 8,
    "time_to_go_s": 123.4,
    "signing": True,
    "rejected_frames": 2,
    "pilot_gain": 0.5,
}


def test_a_dead_service_is_not_a_lost_link() -> None:
    assert service_verdict(0.3) is None
    assert service_verdict(2.5).startswith("NO SERVICE: no status for 2.5 s")
    assert service_verdict(None).startswith("NO SERVICE: no status record heard")
    assert link_verdict(FLYING) == "ok"


def test_a_lost_link_is_said_from_the_heartbeat_or_the_states() -> None:
    assert link_verdict({**FLYING, "heartbeat_age_s": 3.0}) == "LINK LOST: no HEARTBEAT for 3.0 s"
    assert link_verdict({**FLYING, "state_age_s": 1.5}) == "LINK LOST: no state for 1.5 s"
    # before the streams are asked for, no state is expected
    assert link_verdict({**FLYING, "phase": "check_sysid", "state_age_s": None}) == "ok"
    assert link_verdict({**FLYING, "heartbeat_age_s": None}).startswith("no vehicle yet")


def test_two_run_ids_heard_together_are_two_services() -> None:
    assert shared_ids({"a:1:1": (90.0, 100.0), "b:2:2": (95.0, 99.8)}, 100.0) == ["a:1:1", "b:2:2"]
    # a restart: the old run's last status came before the new one's first
    assert shared_ids({"a:1:1": (90.0, 97.0), "b:2:2": (97.5, 100.0)}, 100.0) == []
    assert shared_ids({"a:1:1": (80.0, 90.0), "b:2:2": (85.0, 100.0)}, 100.0) == []  # a is long gone


def test_the_lines_say_the_vehicle_the_mission_and_the_link() -> None:
    first, second = status_lines(FLYING)
    assert first == "  ENGAGED: flying the mission   vehicle ARMED in MANUAL"
    assert "depth 1.02 m (target 1.00)" in second and "position N +12.3 E -4.5 m" in second
    assert "heading 87.2 deg" in second and "leg 3/8" in second and "to go 123 s" in second
    line = link_line(FLYING)
    assert "ok   heartbeat 0.4 s ago   states 20.0 Hz   signing on   rejected frames 2" in line
    assert line.endswith("rejected frames 2   pilot gain 50 %")
    assert link_line({**FLYING, "pilot_gain": None}).endswith("pilot gain -")  # linear commands: no gain
    bare = status_lines({"phase": "wait_vehicle", "engaged": False, "why": "waiting", "armed": None})
    assert bare[0] == "  not engaged: waiting   vehicle - in -" and "leg -" in bare[1]
