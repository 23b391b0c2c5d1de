from pathlib import Path

import pytest

from service.cli import build_parser
from service.commands import config_from_args
from service.config import ServiceConfig, load_config_file


def test_unknown_setting_bad_toml_and_missing_file_are_clear_errors(tmp_path: Path) -> None:
    (tmp_path / "a.toml").write_text('mavlnk = "udpin:0.0.0.0:1"\n')
    with pytest.raises(ValueError, match="unknown settings mavlnk"):
        load_config_file(tmp_path / "a.toml")
    (tmp_path / "b.toml").write_text("preset = \n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_config_file(tmp_path / "b.toml")
    with pytest.raises(ValueError, match="does not exist"):
        load_config_file(tmp_path / "c.toml")
    (tmp_path / "d.toml").write_text("[zenoh]\nmood = 'peer'\n")
    with pytest.raises(ValueError, match=r"\[zenoh\] takes"):
        load_config_file(tmp_path / "d.toml")


def test_command_line_wins_over_the_config_file(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(
        'preset = "paper"\nrate_hz = 10.0\n[zenoh]\nmode = "client"\nconnect = ["tcp/10.0.0.1:7447"]\n'
    )
    args = build_parser().parse_args(
        [
            "serve",
            "--config",
            str(tmp_path / "s.toml"),
            "--preset",
            "default",
            "--zenoh-connect",
            "tcp/127.0.0.1:9",
        ]
    )
    config = config_from_args(args)
    assert config.preset == "default" and config.rate_hz == 10.0
    assert config.zenoh.mode == "client" and config.zenoh.connect == ("tcp/127.0.0.1:9",)
    assert config.arm is False  # never arms unless told to


def test_no_telemetry_and_bad_values() -> None:
    config = config_from_args(build_parser().parse_args(["serve", "--no-telemetry"]))
    assert config.zenoh.enabled is False
    with pytest.raises(ValueError, match="rate"):
        ServiceConfig(rate_hz=0.0)
    with pytest.raises(ValueError, match="system id"):
        ServiceConfig(sysid=300)
