"""The fixed test windows of the official protocol (the "SRNN seeds")."""

from __future__ import annotations

import numpy as np

from motionlab.data.h36m import SUBACTIONS
from motionlab.errors import ConfigError, DataError

SRNN_SEED = 1234567890
NUM_TEST_WINDOWS = 8
#: Observed frames of every window (2 s at 25 fps).
SOURCE_FRAMES = 50
#: Frames the official draw reserves after the observed ones; bounds the longest horizon.
MAX_FUTURE_FRAMES = 100
#: Frames at the start of each recording that no window uses (official choice).
SKIP_FRAMES = 16


def srnn_window_starts(
    length_1: int, length_2: int, count: int = NUM_TEST_WINDOWS, seed: int = SRNN_SEED
) -> list[tuple[int, int]]:
    """(subaction, first frame) of each test window, for 25 fps lengths of subactions 1, 2.

    A fresh generator per action, drawing alternately from subaction 1 and 2, reproduces
    the windows every published number on this benchmark was computed on.
    """
    lengths = {1: length_1, 2: length_2}
    for subaction, length in lengths.items():
        if length - SOURCE_FRAMES - MAX_FUTURE_FRAMES <= SKIP_FRAMES:
            raise DataError(
                f"test recording S5 subaction {subaction} has {length} frames at 25 fps; "
                f"the protocol needs more than {SKIP_FRAMES + SOURCE_FRAMES + MAX_FUTURE_FRAMES}"
            )
    rng = np.random.RandomState(seed)
    starts = []
    for k in range(count):
        subaction = SUBACTIONS[k % 2]
        upper = lengths[subaction] - SOURCE_FRAMES - MAX_FUTURE_FRAMES
        starts.append((subaction, int(rng.randint(SKIP_FRAMES, upper))))
    return starts


def cut_test_windows(
    sequence_1: np.ndarray, sequence_2: np.ndarray, future_frames: int
) -> np.ndarray:
    """Stack the test windows of one action: (8, 50 + future_frames, columns)."""
    if not 1 <= future_frames <= MAX_FUTURE_FRAMES:
        raise ConfigError(f"future_frames must be in 1..{MAX_FUTURE_FRAMES}, got {future_frames}")
    sequences = {1: sequence_1, 2: sequence_2}
    starts = srnn_window_starts(len(sequence_1), len(sequence_2))
    length = SOURCE_FRAMES + future_frames
    return np.stack([sequences[k][start : start + length] for k, start in starts])
