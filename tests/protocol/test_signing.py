"""The signing key file: read as a passphrase or hex, and refused (as ssh does) when others can read it."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_npc.protocol.signing import key_from_text, load_key


def _key_file(tmp_path: Path, mode: int) -> Path:
    path = tmp_path / "signing.key"
    path.write_text("a passphrase shared with MAVProxy's signing setup\n")
    path.chmod(mode)
    return path


@pytest.mark.parametrize("mode", [0o600, 0o400])
def test_a_key_file_only_its_owner_can_read_is_taken(tmp_path: Path, mode: int) -> None:
    key = load_key(_key_file(tmp_path, mode), link_id=3)
    assert key == key_from_text("a passphrase shared with MAVProxy's signing setup", 3)


@pytest.mark.parametrize(("mode", "shown"), [(0o644, "644"), (0o640, "640"), (0o604, "604"), (0o620, "620")])
def test_a_key_file_group_or_others_can_reach_is_refused_naming_file_mode_and_fix(
    tmp_path: Path, mode: int, shown: str
) -> None:
    path = _key_file(tmp_path, mode)
    with pytest.raises(ValueError) as err:
        load_key(path)
    text = str(err.value)
    assert str(path) in text and f"mode {shown}" in text and f"chmod 600 {path}" in text
    assert "\n" not in text and "passphrase" not in text  # one line, and the secret never in it


def test_a_missing_key_file_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="cannot read the signing key file"):
        load_key(tmp_path / "none.key")
