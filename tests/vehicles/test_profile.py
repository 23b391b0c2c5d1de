import dataclasses
import math
from pathlib import Path

import pytest

from auv_npc.protocol.command import DEFAULT_FULL_SCALE
from auv_npc.service.control.config import INFANTE_INERTIA, PRESETS
from auv_npc.sitl.dynamics import InfanteParams
from auv_npc.vehicles.profile import (
    VehicleProfile,
    known_profiles,
    load_profile,
)

SHIPPED = Path(__file__).parents[2] / "vehicles" / "profiles"


def test_shipped_profiles_are_known_by_name() -> None:
    assert known_profiles() == ("bluerov2-heavy", "infante")
    for name in known_profiles():
        profile = load_profile(name)
        assert isinstance(profile, VehicleProfile)
        assert profile.name == name and profile.source


def test_infante_reproduces_todays_plant_exactly() -> None:
    coefficients = load_profile("infante").planar_coefficients()
    assert coefficients["n_rr"] == 0.0
    assert InfanteParams(**coefficients) == InfanteParams()
    for field in dataclasses.fields(InfanteParams):
        assert coefficients[field.name] == getattr(InfanteParams(), field.name), field.name


def test_infante_reproduces_the_controllers_model_and_command_scaling() -> None:
    profile = load_profile("infante")
    assert profile.nominal_inertia == INFANTE_INERTIA
    assert profile.nominal_inertia == InfanteParams().inertia
    assert profile.saturation == PRESETS["default"].saturation
    assert profile.full_scale == DEFAULT_FULL_SCALE
    assert profile.manual_control.z == 2000.0
    assert profile.thrusters.time_constant == 0.0
    assert profile.heave.buoyancy_offset == 0.0


def test_bluerov2_numbers_are_the_benchmarks() -> None:
    p = load_profile("bluerov2-heavy")
    assert p.nominal_inertia == pytest.approx((13.5 + 6.36, 13.5 + 7.12, 0.37 + 0.222))
    assert (p.damping.x_u, p.damping.x_uu, p.damping.z_w, p.damping.z_ww) == (-13.7, -141.0, -33.0, -190.0)
    heave = p.heave_model()
    assert heave.inertia == pytest.approx(13.5 + 18.68)
    assert heave.buoyancy_offset == pytest.approx(13.5 * 9.82 - 1000 * 9.82 * 0.0134, abs=1e-3)
    assert heave.buoyancy_offset > 0  # slightly heavy: doing nothing sinks it
    # Full scale is the thrusters' single-axis maxima; the planner keeps well inside the top speed.
    assert p.full_scale == p.saturation
    drag_at_max = -p.damping.x_u * p.planning.max_speed - p.damping.x_uu * p.planning.max_speed**2
    assert drag_at_max < 0.6 * p.thrusters.x


def test_scaled_multiplies_every_mass_and_damping_term_like_infante_params() -> None:
    scaled = load_profile("infante").scaled(0.7)
    assert InfanteParams(**scaled.planar_coefficients()) == InfanteParams().scaled(0.7)
    blue = load_profile("bluerov2-heavy")
    scaled_blue = InfanteParams(**blue.scaled(1.3).planar_coefficients())
    assert scaled_blue.n_rr == pytest.approx(1.3 * blue.damping.n_rr)
    assert scaled.damping.u_ref == 1.0
    assert scaled.heave_model().inertia == pytest.approx(0.7 * (2234.5 + 1715.0))
    assert scaled.thrusters == load_profile("infante").thrusters
    assert scaled.name == "infante*0.7"
    for bad in (0.0, -1.0, math.inf, math.nan, True):
        with pytest.raises(ValueError, match="profile scale"):
            scaled.scaled(bad)


def test_a_profile_loads_from_a_path(tmp_path: Path) -> None:
    copy = tmp_path / "mine.toml"
    copy.write_text((SHIPPED / "bluerov2-heavy.toml").read_text())
    assert load_profile(copy) == load_profile("bluerov2-heavy")
    assert load_profile(str(copy)) == load_profile("bluerov2-heavy")


def test_unknown_profile_name_lists_the_known_ones() -> None:
    with pytest.raises(
        ValueError, match=r"unknown vehicle profile 'bluerov3'; known: bluerov2-heavy, infante"
    ):
        load_profile("bluerov3")


def test_missing_file_is_a_clear_error(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"cannot read vehicle profile .*nope.toml"):
        load_profile(tmp_path / "nope.toml")


def _edited(tmp_path: Path, old: str, new: str, profile: str = "infante") -> Path:
    text = (SHIPPED / f"{profile}.toml").read_text()
    assert old in text, old
    path = tmp_path / "edited.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("mass = 2234.5", 'mass = "2234.5"', r"\[rigid_body\] mass must be a number, got '2234.5'"),
        ("mass = 2234.5", "mass = true", r"\[rigid_body\] mass must be a number, got True"),
        ("mass = 2234.5", "mass = 0.0", r"\[rigid_body\] mass must be > 0, got 0.0"),
        ("mass = 2234.5", "mass = nan", r"\[rigid_body\] mass must be finite"),
        ("x_u = -50.0", "x_u = 50.0", r"\[damping\] x_u must be <= 0"),
        ("x_udot = -142.0", "x_udot = 142.0", r"\[added_mass\] x_udot must be <= 0"),
        ("n = 2000.0", "n = -1.0", r"\[thrusters\] n must be > 0"),
        ("time_constant = 0.0", "time_constant = -0.1", r"\[thrusters\] time_constant must be >= 0"),
        ("max_speed = 1.0", "max_speed = 0", r"\[planning\] max_speed must be > 0"),
        ("x_u = -50.0", "x_u = -50.0\nx_v = 1.0", r"\[damping\] unknown key\(s\) x_v"),
        ("x_u = -50.0", "", r"\[damping\] missing key x_u \(kg/s\)"),
        ('name = "infante"', 'name = "infante"\ncolour = "yellow"', r"unknown key\(s\) colour"),
        ('name = "infante"', "name = 3", r"name must be a non-empty string"),
        (
            'name = "infante"',
            'name = "infante"\nframe = "vectored-8"',
            r"frame 'vectored-8' is not an ArduSub frame; known: bluerov1, vectored, vectored_6dof",
        ),
        ("[heave]\nbuoyancy_offset = 0.0", "", r"missing table \[heave\]"),
        ("mass = 2234.5", "mass = ", r"not valid TOML"),
    ],
)
def test_bad_profile_files_name_the_file_and_key(tmp_path: Path, old: str, new: str, message: str) -> None:
    path = _edited(tmp_path, old, new)
    with pytest.raises(ValueError, match=message) as info:
        load_profile(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("pilot_gain = 1.0", "", r"\[actuators\] missing key pilot_gain"),
        ("pilot_gain = 1.0", "pilot_gain = 2.0", r"\[actuators\] pilot_gain must be in \[0.1, 1\]"),
        ("deadband_us = 25.0", "deadband_us = 500.0", r"\[actuators\] deadband_us must be in \[0, 400\)"),
        ("reverse_max = 23.9", "reverse_max = -1", r"\[actuators\] reverse_max must be > 0"),
        ('frame = "vectored_6dof"', 'frame = "bluerov1"', r"frame 'bluerov1' has no mixer for \[actuators\]"),
        ('frame = "vectored_6dof"', "", r"frame '\(none\)' has no mixer for \[actuators\]"),
        ("roll_inertia = 0.26", "", r"\[roll_pitch\] missing key roll_inertia \(kg m\^2\)"),
        ("m_qq = -0.47", "m_qq = 0.47", r"\[roll_pitch\] m_qq must be <= 0"),
        ("righting_moment = 1.316", "righting_moment = -1", r"\[roll_pitch\] righting_moment must be >= 0"),
    ],
)
def test_bad_actuator_fields_name_the_field(tmp_path: Path, old: str, new: str, message: str) -> None:
    path = _edited(tmp_path, old, new, "bluerov2-heavy")
    with pytest.raises(ValueError, match=message) as info:
        load_profile(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_actuators_are_optional_and_the_heavy_has_them() -> None:
    assert load_profile("infante").thrust_chain() is None
    chain = load_profile("bluerov2-heavy").thrust_chain()
    assert chain is not None and chain.frame == "vectored_6dof" and chain.curve.reverse_max == 23.9


def test_roll_and_pitch_are_optional_and_the_heavy_has_table_a1s() -> None:
    assert load_profile("infante").roll_pitch is None
    rp = load_profile("bluerov2-heavy").roll_pitch
    assert rp is not None and (rp.roll_inertia, rp.pitch_inertia, rp.m_q, rp.k_pp) == (
        0.26,
        0.23,
        -0.8,
        -1.19,
    )
    assert load_profile("bluerov2-heavy").scaled(2.0).roll_pitch.righting_moment == 1.316  # type: ignore[union-attr]


def test_a_profile_names_the_preset_that_flies_it_and_the_heavys_is_the_current_model() -> None:
    assert load_profile("bluerov2-heavy").controller == "default-current"
    assert load_profile("infante").controller == ""  # Example 5's vehicle: `default`, as the paper's rows
    for name in known_profiles():
        assert load_profile(name).controller in (*PRESETS, "")
