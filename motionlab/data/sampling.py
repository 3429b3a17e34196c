"""The endless stream of random training windows, drawn as the official code draws them:
a recording chosen uniformly (not weighted by length), then a start uniformly in
``[16, frames - window)``.

Batch ``k`` is a pure function of ``(seed, k)``: a resumed run draws exactly the windows
the uninterrupted run would have drawn, without saving any sampler state, and so does a
run with any number of loader workers.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from itertools import count

import numpy as np
import torch
from torch.utils.data import Dataset, IterableDataset, get_worker_info

from motionlab.data.windows import SKIP_FRAMES
from motionlab.errors import DataError

#: The third seed word of the time-reversal draws (apart from the windows' own draws).
REVERSAL_STREAM = 1


def reversed_in_time(count: int, probability: float, seed: int, step: int) -> np.ndarray:
    """Which of step ``step``'s ``count`` windows play backwards (later work's augmentation:
    a motion played backwards is a motion too): each with ``probability``, drawn from
    ``(seed, step)`` alone; none, without a draw, when ``probability`` is 0."""
    if not probability:
        return np.zeros(count, dtype=bool)
    return np.random.default_rng([seed, step, REVERSAL_STREAM]).random(count) < probability


def play_backwards(batch: torch.Tensor, flips: np.ndarray) -> torch.Tensor:
    """``batch`` (windows, frames, columns) with the ``flips`` windows reversed in time."""
    if flips.any():
        batch[torch.from_numpy(flips)] = batch[torch.from_numpy(flips)].flip(1)
    return batch


class TrainingWindows(IterableDataset):
    """Yields (batch_size, window_frames, columns) float32 batches for steps start, start+1...

    Each window: a recording chosen uniformly (not weighted by length), then a first frame
    uniformly in [16, n - window_frames), as the official ``get_batch`` does.

    Under data-parallel training with ``world_size`` processes, ``batch_size`` is the global
    batch and process ``rank`` takes its contiguous share of it: the processes together
    compute the step one process would compute on the whole batch.
    """

    def __init__(
        self,
        sequences: Sequence[np.ndarray],
        window_frames: int,
        batch_size: int,
        seed: int,
        start_step: int = 0,
        rank: int = 0,
        world_size: int = 1,
        time_reversal: float = 0.0,
    ) -> None:
        super().__init__()
        if batch_size % world_size:
            raise DataError(
                f"batch_size={batch_size} does not split evenly over {world_size} processes; "
                f"choose a multiple of {world_size}"
            )
        short = [len(s) for s in sequences if len(s) - window_frames <= SKIP_FRAMES]
        if short or not sequences:
            raise DataError(
                f"every training recording needs more than {SKIP_FRAMES + window_frames} frames "
                f"at 25 fps; {len(short)} of {len(sequences)} are shorter"
            )
        self.sequences = [torch.from_numpy(np.ascontiguousarray(s)) for s in sequences]
        self.window_frames, self.batch_size = window_frames, batch_size
        self.seed, self.start_step, self.time_reversal = seed, start_step, time_reversal
        share = batch_size // world_size
        self.rows = slice(rank * share, (rank + 1) * share)

    def batch(self, step: int) -> torch.Tensor:
        """This process's share of the batch of training step ``step`` (0-based)."""
        rng = np.random.default_rng([self.seed, step])
        chosen = rng.integers(0, len(self.sequences), size=self.batch_size)
        lengths = np.array([len(self.sequences[i]) for i in chosen])
        starts = rng.integers(SKIP_FRAMES, lengths - self.window_frames)
        batch = torch.stack(
            [
                self.sequences[i][s : s + self.window_frames]
                for i, s in zip(chosen[self.rows], starts[self.rows], strict=True)
            ]
        )
        flips = reversed_in_time(self.batch_size, self.time_reversal, self.seed, step)
        return play_backwards(batch, flips[self.rows])

    def __iter__(self) -> Iterator[torch.Tensor]:
        worker = get_worker_info()
        offset, stride = (worker.id, worker.num_workers) if worker else (0, 1)
        for step in count(self.start_step + offset, stride):
            yield self.batch(step)


class StridedWindows(Dataset):
    """Every window of ``window_frames`` frames starting at ``first_frame``,
    ``first_frame + stride``, ... of every sequence: the prior-work code's training set
    (frame 16 on, stride 100), or later work's (every window: frame 0 on, stride 1);
    :class:`EpochWindows` serves it."""

    def __init__(
        self,
        sequences: Sequence[np.ndarray],
        window_frames: int,
        stride: int = 100,
        first_frame: int = SKIP_FRAMES,
    ) -> None:
        self.sequences = [torch.from_numpy(np.ascontiguousarray(s)) for s in sequences]
        self.window_frames = window_frames
        self.starts = [
            (k, start)
            for k, sequence in enumerate(sequences)
            for start in range(first_frame, len(sequence) - window_frames + 1, stride)
        ]
        if not self.starts:
            raise DataError(
                f"no training recording has the {first_frame + window_frames} frames at 25 fps "
                "a window needs"
            )

    def __len__(self) -> int:
        return len(self.starts)

    def __getitem__(self, index: int) -> torch.Tensor:
        k, start = self.starts[index]
        return self.sequences[k][start : start + self.window_frames]


class EpochWindows(IterableDataset):
    """The prior-work training set (:class:`StridedWindows`) in epochs, each in a fresh
    random order, as their code served it: batch ``k`` is batch ``k % E`` of epoch
    ``k // E`` (``E`` = :attr:`batches_per_epoch`; an epoch's last batch is short when the
    windows do not divide evenly, as theirs was, or dropped with ``drop_last``, as later
    work's loaders do), each window reversed in time with ``time_reversal``
    (:func:`reversed_in_time`), the epoch's order a permutation drawn from
    ``(seed, epoch)`` alone. Batch ``k`` is thus a pure function of ``(seed, k)``, as in
    :class:`TrainingWindows`: a run resumed mid-epoch trains on what the uninterrupted run
    would have."""

    def __init__(
        self,
        sequences: Sequence[np.ndarray],
        window_frames: int,
        stride: int,
        batch_size: int,
        seed: int,
        start_step: int = 0,
        first_frame: int = SKIP_FRAMES,
        drop_last: bool = False,
        time_reversal: float = 0.0,
    ) -> None:
        super().__init__()
        self.windows = StridedWindows(sequences, window_frames, stride, first_frame)
        self.batch_size, self.seed, self.start_step = batch_size, seed, start_step
        self.time_reversal = time_reversal
        if drop_last and len(self.windows) < batch_size:
            raise DataError(
                f"{len(self.windows)} training windows do not fill one batch of {batch_size}"
            )
        full, short = divmod(len(self.windows), batch_size)
        self.batches_per_epoch = full + (1 if short and not drop_last else 0)
        self._order: tuple[int, np.ndarray] | None = None

    def order(self, epoch: int) -> np.ndarray:
        """Epoch ``epoch``'s order of the windows."""
        if self._order is None or self._order[0] != epoch:
            rng = np.random.default_rng([self.seed, epoch])
            self._order = epoch, rng.permutation(len(self.windows))
        return self._order[1]

    def batch(self, step: int) -> torch.Tensor:
        epoch, position = divmod(step, self.batches_per_epoch)
        chosen = self.order(epoch)[position * self.batch_size : (position + 1) * self.batch_size]
        batch = torch.stack([self.windows[int(i)] for i in chosen])
        return play_backwards(
            batch, reversed_in_time(len(batch), self.time_reversal, self.seed, step)
        )

    def __iter__(self) -> Iterator[torch.Tensor]:
        worker = get_worker_info()
        offset, stride = (worker.id, worker.num_workers) if worker else (0, 1)
        for step in count(self.start_step + offset, stride):
            yield self.batch(step)
