from pathlib import Path

import pytest

from auv_npc.shore.plot import plot_recording


def test_a_file_that_is_not_mcap_is_named_as_such_and_no_folder_is_made(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match=r"junk\.mcap: no MCAP records could be read \(InvalidMagic"):
        plot_recording(junk, tmp_path / "figures")
    assert not (tmp_path / "figures").exists()
