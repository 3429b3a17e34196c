"""Per-column standardisation, exactly as the official code does it.

Statistics come from every 50 Hz frame of the training recordings in use; columns whose
standard deviation is below 1e-4 are left out of the model's input and output, and come
back as the training mean when a prediction is turned into a pose again.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import torch

from motionlab.data.h36m import NUM_COLUMNS

#: Columns whose std falls below this are constant for the model (official threshold).
MIN_STD = 1e-4


@dataclass(frozen=True)
class Normalization:
    """Mean and std of the 99 raw columns, and the columns the model sees."""

    mean: np.ndarray  # (99,) float64
    std: np.ndarray  # (99,) float64, 1.0 where the column is dropped
    dims_to_use: np.ndarray  # (D,) int64, increasing

    @classmethod
    def from_frames(cls, frames: Iterable[np.ndarray]) -> Normalization:
        """Statistics over all frames of all given recordings (numpy, population std).

        Two passes in float64 over the float32 values the reader keeps (the official code
        accumulated in float32; the difference is about 1e-7 and never changes which
        columns are dropped).
        """
        frames = list(frames)
        count = sum(len(f) for f in frames)
        mean = sum(np.asarray(f, dtype=np.float64).sum(axis=0) for f in frames) / count
        var = sum(((np.asarray(f, dtype=np.float64) - mean) ** 2).sum(axis=0) for f in frames)
        std = np.sqrt(var / count)
        keep = std >= MIN_STD
        std = np.where(keep, std, 1.0)
        return cls(mean=mean, std=std, dims_to_use=np.flatnonzero(keep).astype(np.int64))

    @property
    def width(self) -> int:
        """Number of pose columns the model reads and writes."""
        return len(self.dims_to_use)

    def normalize(self, raw: np.ndarray) -> np.ndarray:
        """(..., 99) raw frames -> (..., D) float32 standardised frames."""
        scaled = (np.asarray(raw, dtype=np.float64) - self.mean) / self.std
        return scaled[..., self.dims_to_use].astype(np.float32)

    def denormalize(self, normalized: torch.Tensor) -> torch.Tensor:
        """(..., D) standardised frames -> (..., 99) float64 raw frames.

        As in the official code the standardised values pass through float32 (the model's
        precision) and dropped columns are filled with the training mean.
        """
        values = normalized.to(torch.float32).to(torch.float64)
        mean = torch.as_tensor(self.mean, dtype=torch.float64, device=values.device)
        std = torch.as_tensor(self.std, dtype=torch.float64, device=values.device)
        full = torch.zeros(
            *values.shape[:-1], NUM_COLUMNS, dtype=torch.float64, device=values.device
        )
        full[..., torch.as_tensor(self.dims_to_use, device=values.device)] = values
        return full * std + mean

    def to_array(self) -> np.ndarray:
        """(3, 99) float64: mean, std and a 0/1 row marking the columns in use."""
        used = np.zeros(NUM_COLUMNS)
        used[self.dims_to_use] = 1.0
        return np.stack([self.mean, self.std, used])

    @classmethod
    def from_array(cls, array: np.ndarray) -> Normalization:
        return cls(
            mean=array[0].copy(),
            std=array[1].copy(),
            dims_to_use=np.flatnonzero(array[2]).astype(np.int64),
        )

    def state_dict(self) -> dict[str, list[float] | list[int]]:
        """Plain lists, so the statistics travel inside a checkpoint's hyperparameters."""
        return {
            "mean": self.mean.tolist(),
            "std": self.std.tolist(),
            "dims_to_use": self.dims_to_use.tolist(),
        }

    @classmethod
    def from_state_dict(cls, state: dict) -> Normalization:
        return cls(
            mean=np.asarray(state["mean"], dtype=np.float64),
            std=np.asarray(state["std"], dtype=np.float64),
            dims_to_use=np.asarray(state["dims_to_use"], dtype=np.int64),
        )
