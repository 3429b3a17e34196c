"""The test windows of subject 5: the official 8 per action, and those of later work.

Protocols (``eval.protocol=``):

- ``srnn8``: the official protocol, 8 windows per action drawn by a fresh
  ``RandomState(1234567890)`` alternating subactions 1 and 2 (the "SRNN seeds");
- ``random256``: the 256 windows per action of later work (LTD, HisRepItself, siMLPe):
  the same generator and draw continued, 128 pairs (subaction 1, then 2), so its first 8
  windows are exactly ``srnn8``'s;
- ``all``: every window of both subactions at a stride, from the first start with 50
  observed frames (frame 0) to the last one whose full forecast horizon is in the
  recording: starts ``0, stride, 2*stride, ... <= T - 50 - future_frames``, for each
  subaction, so ``floor((T - 50 - future_frames) / stride) + 1`` windows per recording.
"""

from __future__ import annotations

import numpy as np

from motionlab.data.h36m import SUBACTIONS
from motionlab.errors import ConfigError, DataError

SRNN_SEED = 1234567890
NUM_TEST_WINDOWS = 8
#: Windows per action of the ``random256`` protocol.
RANDOM_WINDOWS = 256
PROTOCOLS: tuple[str, ...] = ("srnn8", "random256", "all")
#: Default stride of the ``all`` protocol, in 25 fps frames (400 ms).
ALL_STRIDE = 10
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


def all_window_starts(
    length_1: int, length_2: int, future_frames: int, stride: int = ALL_STRIDE
) -> list[tuple[int, int]]:
    """(subaction, first frame) of every window at ``stride``, subaction 1 first."""
    if stride < 1:
        raise ConfigError(f"eval.stride must be a positive number of frames, got {stride}")
    shortest = SOURCE_FRAMES + future_frames
    if min(length_1, length_2) < shortest:
        raise DataError(
            f"a test recording has {min(length_1, length_2)} frames at 25 fps; the 'all' "
            f"protocol needs {shortest} (50 observed + {future_frames} forecast)"
        )
    return [
        (subaction, start)
        for subaction, length in ((1, length_1), (2, length_2))
        for start in range(0, length - SOURCE_FRAMES - future_frames + 1, stride)
    ]


def protocol_window_starts(
    protocol: str, length_1: int, length_2: int, future_frames: int, stride: int = ALL_STRIDE
) -> list[tuple[int, int]]:
    """(subaction, first frame) of each window ``protocol`` scores for one action."""
    if protocol == "srnn8":
        return srnn_window_starts(length_1, length_2)
    if protocol == "random256":
        return srnn_window_starts(length_1, length_2, count=RANDOM_WINDOWS)
    if protocol == "all":
        return all_window_starts(length_1, length_2, future_frames, stride)
    raise ConfigError(f"eval.protocol={protocol!r}: choose from {', '.join(PROTOCOLS)}")


def cut_test_windows(
    sequence_1: np.ndarray,
    sequence_2: np.ndarray,
    future_frames: int,
    protocol: str = "srnn8",
    stride: int = ALL_STRIDE,
) -> np.ndarray:
    """Stack the test windows of one action: (windows, 50 + future_frames, columns)."""
    if not 1 <= future_frames <= MAX_FUTURE_FRAMES:
        raise ConfigError(f"future_frames must be in 1..{MAX_FUTURE_FRAMES}, got {future_frames}")
    sequences = {1: sequence_1, 2: sequence_2}
    starts = protocol_window_starts(
        protocol, len(sequence_1), len(sequence_2), future_frames, stride
    )
    length = SOURCE_FRAMES + future_frames
    table = np.array(starts)  # (windows, 2): subaction, first frame
    windows = np.empty((len(starts), length, sequence_1.shape[1]), dtype=sequence_1.dtype)
    for subaction, sequence in sequences.items():  # one gather per recording
        rows = table[:, 0] == subaction
        windows[rows] = sequence[table[rows, 1, None] + np.arange(length)]
    return windows
