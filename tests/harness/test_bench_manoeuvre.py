from auv_npc.harness.bench_manoeuvre import _row, lawnmower, markdown


def test_the_lawnmower_is_scored_after_its_first_leg_in_turns_and_straights() -> None:
    scenario, reference = lawnmower()
    assert len(reference.legs) == 7 and scenario.metrics_from == reference.legs[0].end
    row = _row("default", "ArduSub chain", 0.5)
    assert row["diverged_at_s"] is None
    assert row["rms_position_m"] < 0.01 and row["rms_in_turns_m"] is not None  # measured 0.0026 m
    assert 0.0 < row["turning_share"] < 1.0
    table = markdown([row])
    assert "| ArduSub chain | 0.5 | default |" in table
