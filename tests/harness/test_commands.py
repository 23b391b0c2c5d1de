from auv_npc.harness.commands import summary_line


def test_the_summary_shows_errors_of_the_nominal_plant_not_zero() -> None:
    metrics = {
        "diverged": False,
        "preset": "default",
        "rms_position_m": 3.3057352302868355e-05,
        "rms_heading_deg": 0.00123,
        "max_position_error_m": 0.000211,
        "settle_time_s": 17.25,
        "step_time_us_median": 41.2,
    }
    line = summary_line(metrics)
    assert (
        "rms position 3.31e-05 m" in line and "max 0.000211 m" in line and "rms heading 0.00123 deg" in line
    )
