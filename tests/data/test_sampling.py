"""The training stream: batch k is a pure function of (seed, k), drawn as the official code."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from motionlab.data.sampling import TrainingWindows
from motionlab.errors import DataError


def sequences() -> list[np.ndarray]:
    """Two recordings whose frames hold (recording id, frame index)."""
    out = []
    for k, n in enumerate((120, 3000)):
        frames = np.zeros((n, 2), dtype=np.float32)
        frames[:, 0], frames[:, 1] = k, np.arange(n)
        out.append(frames)
    return out


def test_batch_is_a_pure_function_of_seed_and_step() -> None:
    stream = TrainingWindows(sequences(), 60, 16, seed=3)
    assert torch.equal(stream.batch(7), TrainingWindows(sequences(), 60, 16, seed=3).batch(7))
    assert not torch.equal(stream.batch(7), stream.batch(8))
    assert not torch.equal(stream.batch(7), TrainingWindows(sequences(), 60, 16, seed=4).batch(7))


def test_windows_are_contiguous_and_start_after_frame_16() -> None:
    stream = TrainingWindows(sequences(), 60, 16, seed=0)
    for step in range(50):
        batch = stream.batch(step)
        assert batch.shape == (16, 60, 2)
        first = batch[:, 0, 1]
        lengths = torch.where(batch[:, 0, 0] == 0, 120, 3000)
        assert torch.all(first >= 16) and torch.all(first < lengths - 60)
        assert torch.equal(batch[:, :, 1] - first[:, None], torch.arange(60.0).expand(16, 60))


def test_recordings_are_chosen_uniformly_not_by_length() -> None:
    stream = TrainingWindows(sequences(), 60, 16, seed=0)
    short = torch.cat([stream.batch(k)[:, 0, 0] for k in range(200)]).eq(0).float().mean()
    assert 0.45 < short < 0.55  # by length it would be about 0.04


def test_resumed_stream_and_workers_continue_the_same_sequence() -> None:
    stream = TrainingWindows(sequences(), 60, 4, seed=1)
    expected = [stream.batch(k) for k in range(5, 11)]
    resumed = TrainingWindows(sequences(), 60, 4, seed=1, start_step=5)
    assert all(
        torch.equal(a, b) for a, b in zip(expected, itertools.islice(resumed, 6), strict=True)
    )
    loader = DataLoader(resumed, batch_size=None, num_workers=2)
    assert all(
        torch.equal(a, b) for a, b in zip(expected, itertools.islice(loader, 6), strict=True)
    )


def test_data_parallel_processes_share_the_global_batch() -> None:
    """Rank r of N takes rows r*B/N..(r+1)*B/N of the one-process batch of the same step."""
    rng = np.random.default_rng(0)
    sequences = [rng.normal(size=(200 + 10 * k, 4)).astype(np.float32) for k in range(5)]
    whole = TrainingWindows(sequences, 60, 16, seed=3)
    shares = [TrainingWindows(sequences, 60, 16, seed=3, rank=r, world_size=4) for r in range(4)]
    for step in (0, 7, 12345):
        assert torch.equal(torch.cat([s.batch(step) for s in shares]), whole.batch(step))


def test_a_global_batch_must_split_evenly() -> None:
    with pytest.raises(DataError, match="batch_size=16 does not split evenly over 3"):
        TrainingWindows([np.zeros((300, 4), np.float32)], 60, 16, seed=0, world_size=3)


def test_strided_windows_are_every_window_from_16_at_the_stride() -> None:
    from motionlab.data.sampling import StridedWindows

    sequences = [
        np.arange(400, dtype=np.float32)[:, None],
        np.arange(200, dtype=np.float32)[:, None],
    ]
    windows = StridedWindows(sequences, window_frames=151, stride=100)
    # 400 frames: starts 16, 116, 216 (316 + 151 > 400); 200 frames: only 16
    assert windows.starts == [(0, 16), (0, 116), (0, 216), (1, 16)]
    assert torch.equal(windows[2][:, 0], torch.arange(216, 367, dtype=torch.float32))


def test_epoch_windows_serve_every_window_once_an_epoch_in_a_fresh_order() -> None:
    from motionlab.data.sampling import EpochWindows

    sequences = [np.arange(n, dtype=np.float32)[:, None] for n in (1000, 700, 400)]
    windows = EpochWindows(sequences, 151, 100, batch_size=4, seed=3)
    total = len(windows.windows)  # 9 + 6 + 3 windows
    assert total == 18 and windows.batches_per_epoch == 5  # the last batch has 2

    def first_frames(epoch: int) -> list[float]:
        batches = [windows.batch(epoch * 5 + j) for j in range(5)]
        assert [len(b) for b in batches] == [4, 4, 4, 4, 2]
        return [float(w[0, 0]) for b in batches for w in b]

    starts = sorted(float(windows.windows[i][0, 0]) for i in range(total))
    epoch0, epoch1 = first_frames(0), first_frames(1)
    assert sorted(epoch0) == starts and sorted(epoch1) == starts  # each window once
    assert epoch0 != epoch1  # reshuffled
    # batch k depends on (seed, k) only: a stream resumed at step 7 serves batch 7
    resumed = EpochWindows(sequences, 151, 100, batch_size=4, seed=3, start_step=7)
    assert torch.equal(next(iter(resumed)), windows.batch(7))
    other_seed = EpochWindows(sequences, 151, 100, batch_size=4, seed=4)
    assert not torch.equal(other_seed.batch(0), windows.batch(0))


def test_both_phases_add_the_odd_frames_of_each_training_recording(synthetic_folder) -> None:
    from motionlab.data import load_motion_data
    from motionlab.data.reader import parse_sequence

    data = load_motion_data(synthetic_folder, actions=["walking"], one_hot=False, both_phases=True)
    assert len(data.training_sequences()) == 2 * len(data.train)
    [(sequence, odd)] = [(s, x) for s, x in data.train_second_phase.items() if s.subject == 1][:1]
    raw = parse_sequence(
        (synthetic_folder / "S1" / f"walking_{sequence.subaction}.txt").read_bytes(),
        "test",
    )
    assert np.allclose(odd, data.normalization.normalize(raw[1::2]))
    assert np.allclose(data.train[sequence], data.normalization.normalize(raw[::2]))
