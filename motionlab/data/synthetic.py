"""Small generated recordings in the release's exact file format.

Every command can be tried, and every test run, without Human3.6M: the files are written
to a folder (or zip) and read back by the very reader that reads the real release.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from motionlab.data.cache import default_cache_dir
from motionlab.data.h36m import ACTIONS, NUM_COLUMNS, SUBJECTS, SequenceId, sequence_ids

#: Bump when the generator changes, so cached synthetic releases are regenerated.
SYNTHETIC_VERSION = "v2"

#: 50 Hz frames per generated recording: long enough for the protocol's test windows
#: (it needs more than 166 frames at 25 fps).
DEFAULT_FRAMES = 400
#: The columns that are constant in the release's training recordings (the std test drops
#: them, leaving 54), constant here too: the synthetic data has the real standardised
#: width and the real columns per body part.
STILL_COLUMNS = (
    *(10, 11, 16, 17, 18, 19, 20, 25, 26, 31, 32, 33, 34, 35, 48, 49, 50, 58, 59),
    *range(63, 75),
    *(82, 83),
    *range(87, 99),
)


def synthetic_recording(sequence: SequenceId, frames: int = DEFAULT_FRAMES) -> np.ndarray:
    """A smooth, action-dependent motion: per-column sinusoids plus a little noise."""
    seed = (sequence.subject * 100 + ACTIONS.index(sequence.action)) * 10 + sequence.subaction
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / 50.0
    action_index = ACTIONS.index(sequence.action)
    frequency = 0.3 + 0.1 * action_index + 0.5 * rng.random(NUM_COLUMNS)
    phase = 2 * np.pi * rng.random(NUM_COLUMNS)
    amplitude = 0.2 + 0.3 * rng.random(NUM_COLUMNS)
    motion = amplitude * np.sin(2 * np.pi * frequency * t + phase)
    motion += 0.01 * rng.standard_normal(motion.shape)
    motion[:, list(STILL_COLUMNS)] = 0.0
    motion[:, :3] *= 100.0  # global translation is in millimetres in the release
    return motion


def _format(frames: np.ndarray) -> str:
    return "\n".join(map(",".join, np.char.mod("%.7f", frames).tolist())) + "\n"


def write_synthetic_release(
    folder: str | os.PathLike[str],
    actions: Iterable[str] = ACTIONS,
    subjects: Iterable[int] = SUBJECTS,
    frames: int = DEFAULT_FRAMES,
    as_zip: bool = False,
    skip: Iterable[str] = (),
) -> Path:
    """Write ``h3.6m/dataset/S*/<action>_<k>.txt`` under ``folder``; return the path to load.

    ``skip`` names recordings (``"S5/walking_1"``) to leave out, to mimic a partial copy.
    With ``as_zip`` the files go into ``folder/h3.6m.zip`` instead, laid out as the release.
    """
    folder = Path(folder)
    skipped = set(skip)
    members = {
        f"h3.6m/dataset/{s.relpath}": _format(synthetic_recording(s, frames))
        for s in sequence_ids(tuple(subjects), tuple(actions))
        if s.relpath.removesuffix(".txt") not in skipped
    }
    if as_zip:
        folder.mkdir(parents=True, exist_ok=True)
        target = folder / "h3.6m.zip"
        with zipfile.ZipFile(target, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name, text in members.items():
                archive.writestr(name, text)
        return target
    for name, text in members.items():
        file = folder / name
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(text)
    return folder / "h3.6m" / "dataset"


def ensure_synthetic_release(folder: str | os.PathLike[str]) -> Path:
    """A full synthetic release under ``folder``, written once and reused afterwards.

    Written into a temporary sibling and renamed, so a concurrent or interrupted run
    never sees half a release.
    """
    folder = Path(folder)
    dataset = folder / "h3.6m" / "dataset"
    if dataset.is_dir():
        return dataset
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}-"))
    write_synthetic_release(staging)
    try:
        os.replace(staging, folder)
    except OSError:  # another process finished first
        shutil.rmtree(staging, ignore_errors=True)
    return dataset


def cached_synthetic_release(cache_dir: str | os.PathLike[str] | None = None) -> Path:
    """The synthetic release ``data=synthetic`` reads: generated once into the cache folder
    (``cache_dir``, else the default cache) and reused by every later run."""
    folder = Path(cache_dir).expanduser() if cache_dir else default_cache_dir()
    return ensure_synthetic_release(folder / f"synthetic-{SYNTHETIC_VERSION}")
