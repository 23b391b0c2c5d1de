from pathlib import Path

import pytest

from auv_npc.protocol.output_paths import ready_file, ready_folder


def test_a_folder_is_made_with_its_parents_and_an_existing_one_is_fine(tmp_path: Path) -> None:
    deep = tmp_path / "a" / "b" / "c"
    assert ready_folder(deep) == deep and deep.is_dir()
    assert ready_folder(deep) == deep  # again: nothing to do


def test_a_file_in_the_way_or_a_folder_that_cannot_be_made_is_one_line(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("x")
    with pytest.raises(ValueError, match=r"--out .*/f: a file of that name is in the way"):
        ready_folder(tmp_path / "f")
    with pytest.raises(ValueError, match=r"--out /proc/auv-npc-x: cannot create the folder"):
        ready_folder(Path("/proc/auv-npc-x"))  # /proc takes no new entries, whoever asks


def test_a_file_needs_a_name_and_gets_its_folder(tmp_path: Path) -> None:
    target = tmp_path / "new" / "run.mcap"
    assert ready_file(target, "OUT") == target
    assert target.parent.is_dir() and not target.exists()  # the folder is made, the file is the command's
    with pytest.raises(ValueError, match=r"OUT .*: is a folder, a file name is needed"):
        ready_file(tmp_path, "OUT")
