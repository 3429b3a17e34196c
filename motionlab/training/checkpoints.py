"""Training checkpoints: written whole or not at all, and read back as a LightningModule.

A run killed mid-save leaves the previous checkpoint; a file that is not one of ours is
one line naming it, not a traceback from deep inside torch.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from lightning.pytorch.callbacks import ModelCheckpoint
from lightning.pytorch.plugins.io import TorchCheckpointIO

from motionlab.errors import ConfigError
from motionlab.training.module import MotionForecaster


class ResumePoint(ModelCheckpoint):
    """``last.ckpt`` every ``train_time_interval`` of training, so that a run killed
    without warning loses at most that much, however far apart its kept checkpoints are.

    Configured with ``save_top_k=0, save_last=True``: it keeps no checkpoint of its own.
    Unlike Lightning's callback it writes nothing when training ends: the kept
    checkpoints' callback writes the final ``last.ckpt`` there, and a second write at the
    end would replace it with a state that resumes one logging step later.
    """

    def on_train_end(self, trainer: Any, pl_module: Any) -> None:
        return None


class AtomicCheckpointIO(TorchCheckpointIO):
    """Write to a temporary file beside the target, then rename it into place."""

    def save_checkpoint(
        self, checkpoint: dict[str, Any], path: Any, storage_options: Any | None = None
    ) -> None:
        target = Path(path)
        partial = target.with_name(target.name + ".partial")
        super().save_checkpoint(checkpoint, partial, storage_options)
        os.replace(partial, target)


def check_checkpoint(key: str, path: str) -> None:
    """A checkpoint to resume from must exist and be one that motionlab.train wrote: read as
    weights only (tensors, numbers, strings and containers; no pickled code runs), which is
    all a motionlab checkpoint holds."""
    import torch

    if not Path(path).is_file():
        raise ConfigError(f"{key}={path}: no such checkpoint file")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True, mmap=True)
    except Exception as error:  # truncated, not a zip, not a torch file...
        raise ConfigError(
            f"{key}={path}: not a checkpoint that reads as weights only "
            f"({type(error).__name__}); point {key}= at a .ckpt that motionlab.train wrote"
        ) from None
    if not isinstance(state, dict) or not {"state_dict", "hyper_parameters"} <= state.keys():
        raise ConfigError(f"{key}={path}: a torch file, but not a motionlab training checkpoint")


def load_checkpoint(path: str, device: str) -> MotionForecaster:
    """A training checkpoint as its LightningModule, in evaluation mode."""
    check_checkpoint("ckpt", path)
    try:
        return MotionForecaster.load_from_checkpoint(
            path, map_location=device, weights_only=True
        ).eval()
    except TypeError as error:  # hyperparameters this version's LightningModule lacks
        raise ConfigError(
            f"ckpt={path}: written by another version of motionlab ({error}); evaluate it "
            "with the commit that trained it (its results.json names the commit)"
        ) from None
