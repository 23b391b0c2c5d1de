"""Where a command writes its results, made ready before it starts: a folder or a file that cannot be written
is one line at the start, not a traceback after a whole run whose results are then lost."""

from __future__ import annotations

import os
from pathlib import Path


def ready_folder(path: Path, what: str = "--out") -> Path:
    """Create `path` (and its parents) now; a ValueError naming `what` if it is not a writable folder."""
    try:
        path.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise ValueError(f"{what} {path}: a file of that name is in the way, a folder is needed") from None
    except OSError as exc:
        raise ValueError(f"{what} {path}: cannot create the folder ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ValueError(f"{what} {path}: the folder is not writable")
    return path


def ready_file(path: Path, what: str = "--out") -> Path:
    """The folder of `path` made ready; a ValueError if `path` is a folder or cannot be created there."""
    if path.is_dir():
        raise ValueError(f"{what} {path}: is a folder, a file name is needed")
    ready_folder(path.parent, what)
    if path.exists() and not os.access(path, os.W_OK):
        raise ValueError(f"{what} {path}: the file is not writable")
    return path
