"""The fixed test windows: the official draws, cut from the right sequences."""

from __future__ import annotations

import numpy as np
import pytest

from motionlab.data.windows import cut_test_windows, srnn_window_starts
from motionlab.errors import DataError


def official_find_indices_srnn(t1: int, t2: int) -> list[int]:
    """Straight transcription of the official draw (seq2seq_model.find_indices_srnn)."""
    rng = np.random.RandomState(1234567890)
    prefix, suffix = 50, 100
    return [rng.randint(16, (t1 if k % 2 == 0 else t2) - prefix - suffix) for k in range(8)]


@pytest.mark.parametrize(("t1", "t2"), [(1200, 800), (3000, 3100), (170, 999)])
def test_starts_equal_the_official_draws(t1: int, t2: int) -> None:
    starts = srnn_window_starts(t1, t2)
    assert [k for k, _ in starts] == [1, 2, 1, 2, 1, 2, 1, 2]
    assert [s for _, s in starts] == official_find_indices_srnn(t1, t2)


def test_fresh_generator_every_call() -> None:
    assert srnn_window_starts(1000, 1000) == srnn_window_starts(1000, 1000)


def test_too_short_sequence_is_refused() -> None:
    with pytest.raises(DataError, match="subaction 2"):
        srnn_window_starts(1000, 166)


def test_windows_are_cut_from_alternating_subactions() -> None:
    seq1 = np.arange(900, dtype=np.float32)[:, None] * np.ones((1, 3), np.float32)
    seq2 = -np.arange(700, dtype=np.float32)[:, None] * np.ones((1, 3), np.float32)
    windows = cut_test_windows(seq1, seq2, future_frames=25)
    assert windows.shape == (8, 75, 3)
    for k, (subaction, start) in enumerate(srnn_window_starts(900, 700)):
        source = seq1 if subaction == 1 else seq2
        assert np.array_equal(windows[k], source[start : start + 75])
