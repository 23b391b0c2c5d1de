"""The service's settings: one declaration each, from the TOML file and the command line alike."""

import json
from pathlib import Path

import pytest

from auv_npc.cli.main import build_parser
from auv_npc.service.settings import PRESET_NAMES, ServiceConfig, config_from_args, settings_of


def _load(tmp_path: Path, text: str, *argv: str) -> ServiceConfig:
    (tmp_path / "s.toml").write_text(text)
    return config_from_args(build_parser().parse_args(["serve", "--config", str(tmp_path / "s.toml"), *argv]))


def test_unknown_setting_bad_toml_and_missing_file_are_clear_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="unknown setting mavlnk"):
        _load(tmp_path, 'mavlnk = "udpin:0.0.0.0:1"\n')
    with pytest.raises(ValueError, match="not valid TOML"):
        _load(tmp_path, "preset = \n")
    with pytest.raises(ValueError, match="unknown setting mood"):
        _load(tmp_path, "[zenoh]\nmood = 'peer'\n")
    with pytest.raises(ValueError, match="does not exist"):
        config_from_args(build_parser().parse_args(["serve", "--config", str(tmp_path / "none.toml")]))


def test_command_line_wins_over_the_config_file(tmp_path: Path) -> None:
    config = _load(
        tmp_path,
        'preset = "paper"\nrate_hz = 10.0\n[zenoh]\nmode = "client"\nconnect = ["tcp/10.0.0.1:7447"]\n',
        "--preset",
        "default",
        "--zenoh-connect",
        "tcp/127.0.0.1:9",
    )
    assert config.preset == "default" and config.rate_hz == 10.0
    assert config.zenoh.mode == "client" and config.zenoh.connect == ("tcp/127.0.0.1:9",)
    assert config.arm is False  # never arms unless told to


@pytest.mark.parametrize(
    "line",
    [
        'arm = "false"',
        'arm = "true"',
        "arm = 0",
        'rate_hz = "fast"',
        "sysid = 2.5",
        "full_scale = [1, 2]",
        "full_scale = 3",
        "mavlink = 14550",
        "compensate_age = 1",
        'delay = "2"',
    ],
)
def test_a_config_value_of_the_wrong_type_is_refused(tmp_path: Path, line: str) -> None:
    name = line.split("=")[0].strip()
    with pytest.raises(ValueError, match=f"{name} = .* is not a"):
        _load(tmp_path, line + "\n")


def test_arm_false_in_the_config_does_not_arm(tmp_path: Path) -> None:
    config = _load(tmp_path, "arm = false\nrate_hz = 10\n")
    assert config.arm is False and config.rate_hz == 10.0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--rate", "0"], r"rate_hz \(--rate\) = 0: must be > 0"),
        (["--sysid", "300"], r"sysid \(--sysid\) = 300: must be in 1..255"),
        (
            ["--mavlink", "nonsense:14550"],
            r"mavlink \(--mavlink\) = 'nonsense:14550': expected udpin:HOST:PORT",
        ),
        (["--mavlink", "udpin:127.0.0.1:99999"], "port 99999 is not in 0..65535"),
        (["--mavlink", "nonsense:xyz"], "expected udpin:HOST:PORT"),
        (["--full-scale", "1", "-2", "3"], "must be > 0"),
        (["--zenoh-connect", "10.0.0.1"], "not a Zenoh endpoint"),
        (["--vehicle-id", "a/b"], "one Zenoh key chunk"),
        (["--stale-timeout", "-1"], "must be > 0"),
    ],
)
def test_bad_values_name_the_setting(argv: list[str], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        config_from_args(build_parser().parse_args(["serve", *argv]))


def test_no_telemetry_and_code_built_configs_are_checked_too() -> None:
    assert config_from_args(build_parser().parse_args(["serve", "--no-telemetry"])).telemetry is False
    with pytest.raises(ValueError, match="rate"):
        ServiceConfig(rate_hz=0.0)
    with pytest.raises(ValueError, match="sysid"):
        ServiceConfig(sysid=300)


def test_without_a_preset_the_vehicle_profiles_controller_flies(tmp_path: Path) -> None:
    heavy = _load(tmp_path, 'profile = "bluerov2-heavy"\n')
    assert heavy.preset is None and heavy.flown_preset == "default-current"
    assert settings_of(heavy)["preset"] == "default-current"  # the recording says what flew
    assert _load(tmp_path, "").flown_preset == "default"  # infante names none
    assert _load(tmp_path, 'profile = "bluerov2-heavy"\n', "--preset", "default").flown_preset == "default"


def test_a_profile_naming_an_unknown_preset_is_one_line_naming_its_controller(tmp_path: Path) -> None:
    shipped = Path(__file__).parents[2] / "vehicles" / "profiles" / "bluerov2-heavy.toml"
    profile = tmp_path / "mine.toml"
    profile.write_text(shipped.read_text().replace('controller = "default-current"', 'controller = "fast"'))
    refused = r"its controller = 'fast' is not a controller preset; choose from"
    with pytest.raises(ValueError, match=refused) as info:
        _load(tmp_path, f'profile = "{profile}"\n')
    assert "\n" not in str(info.value)


def test_the_preset_names_match_the_registry() -> None:
    from auv_npc.service.control.config import PRESETS

    assert set(PRESET_NAMES) >= set(PRESETS)


def test_the_published_settings_are_json_with_every_kind_of_value(tmp_path: Path) -> None:
    zenoh_file = tmp_path / "zenoh.json5"
    zenoh_file.write_text("{}")
    config = _load(tmp_path, f'out = "{tmp_path}"\n[zenoh]\nconfig_file = "{zenoh_file}"\n')
    settings = json.loads(json.dumps(settings_of(config)))
    assert settings["zenoh"]["config_file"] == str(zenoh_file) and settings["out"] == str(tmp_path)


def test_a_file_key_spelt_as_its_option_is_told_the_files_name(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"unknown setting rate \(--rate is rate_hz in a file\)"):
        _load(tmp_path, "rate = 10\n")
    with pytest.raises(ValueError, match=r"--no-telemetry is telemetry = false in a file"):
        _load(tmp_path, "no_telemetry = true\n")


def test_a_bad_value_in_the_file_names_the_file_not_the_option(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"config file .*s\.toml: zenoh\.mode = 'bogus': must be one of"):
        _load(tmp_path, '[zenoh]\nmode = "bogus"\n')
    with pytest.raises(ValueError, match=r"config file .*s\.toml: rate_hz = -1: must be > 0"):
        _load(tmp_path, "rate_hz = -1\n")
    with pytest.raises(ValueError, match=r"^rate_hz \(--rate\) = -2: must be > 0$"):  # the command line wins
        _load(tmp_path, "rate_hz = -1\n", "--rate", "-2")


def test_a_path_is_shown_as_the_path_given(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"= '/nonexistent\.json5': no such file"):
        _load(tmp_path, "", "--zenoh-config", "/nonexistent.json5")


def test_the_command_line_can_undo_a_files_arm_true(tmp_path: Path) -> None:
    assert _load(tmp_path, "arm = true\n").arm is True
    assert _load(tmp_path, "arm = true\n", "--no-arm").arm is False  # the command line wins, both ways
    assert _load(tmp_path, "", "--arm").arm is True
    assert _load(tmp_path, "").arm is False


def test_a_file_key_spelt_as_a_flat_zenoh_option_is_told_its_table(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match=r"--zenoh-connect is \[zenoh\] connect in a file"):
        _load(tmp_path, 'zenoh_connect = ["tcp/10.0.0.1:7447"]\n')


def test_a_bad_value_built_in_code_names_the_option_not_a_file() -> None:
    with pytest.raises(ValueError, match=r"^rate_hz \(--rate\) = -1: must be > 0$"):
        ServiceConfig(rate_hz=-1.0)
