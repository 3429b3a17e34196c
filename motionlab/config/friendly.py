"""Problems with the user's input as one line and exit status 2, not a traceback."""

from __future__ import annotations

import shutil
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import Any

from motionlab.data import DataError
from motionlab.errors import ConfigError
from motionlab.run_state import output_dir


def friendly_errors(task: Callable[..., Any]) -> Callable[..., Any]:
    """Turn problems with the user's input into one clear line and exit status 2, and
    take back the run folder Hydra made for the run if nothing but its own logs is in it."""

    @wraps(task)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return task(*args, **kwargs)
        except (DataError, ConfigError) as err:
            print(f"error: {err}", file=sys.stderr)
            remove_empty_run_folder()
            raise SystemExit(2) from None

    return wrapper


def remove_empty_run_folder() -> None:
    """Take back the folder Hydra made for this command when nothing but Hydra's own files
    and logs is in it (and its date folder, if that is left empty)."""
    folder = output_dir()
    if folder is None:
        return
    if not folder.is_dir() or folder == Path.cwd() or folder in Path.cwd().parents:
        return
    if all(p.name == ".hydra" or p.suffix == ".log" for p in folder.iterdir()):
        shutil.rmtree(folder, ignore_errors=True)
        for parent in list(folder.parents)[:3]:  # e.g. the date folder, if now empty
            if parent == Path.cwd() or not parent.is_dir() or any(parent.iterdir()):
                break
            parent.rmdir()
