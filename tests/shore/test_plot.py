from pathlib import Path

import pytest

from auv_npc.shore.plot import plot_recording
from auv_npc.shore.recorder import McapRecorder


def test_a_file_that_is_not_mcap_is_named_as_such_and_no_folder_is_made(tmp_path: Path) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(ValueError, match=r"junk\.mcap: no MCAP records could be read \(InvalidMagic"):
        plot_recording(junk, tmp_path / "figures")
    assert not (tmp_path / "figures").exists()


def test_a_good_recording_that_heard_nothing_says_so(tmp_path: Path) -> None:
    empty = tmp_path / "empty.mcap"
    McapRecorder(empty, {"key_expr": "auv/**"}).close()  # a recorder that never received a sample
    with pytest.raises(ValueError, match=r"empty\.mcap: no auv/<vehicle>/\.\.\. channels in the recording"):
        plot_recording(empty, tmp_path / "figures")
