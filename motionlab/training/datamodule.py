"""The LightningDataModule: training windows, and the protocol's test windows as validation."""

from __future__ import annotations

from typing import Any

import lightning as L
import torch
from torch.utils.data import DataLoader

from motionlab.data.dataset import MotionData, load_motion_data
from motionlab.data.h36m import FRAME_MS, TRAIN_SUBJECTS
from motionlab.data.normalization import Normalization
from motionlab.data.sampling import EpochWindows, TrainingWindows
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.errors import ConfigError


class MotionDataModule(L.LightningDataModule):
    """Serves the seeded training stream and the 8 official windows per action."""

    def __init__(
        self,
        path: str,
        actions: str | list[str] = "all",
        one_hot: bool = True,
        allow_missing: bool = False,
        cache_dir: str | None = None,
        horizon_ms: int = 400,
        eval_horizon_ms: int = 1000,
        batch_size: int = 16,
        seed: int = 0,
        num_workers: int = 0,
        normalization: Normalization | None = None,
        both_phases: bool = False,
        windows: str = "random",
        window_frames: int | None = None,
        window_stride: int = 100,
        train_subjects: tuple[int, ...] = TRAIN_SUBJECTS,
    ) -> None:
        super().__init__()
        self.path, self.actions, self.one_hot = path, actions, one_hot
        #: training batches per epoch of windows (data.windows=strided; None: an endless
        #: stream without epochs)
        self.batches_per_epoch: int | None = None
        self.allow_missing, self.cache_dir = allow_missing, cache_dir
        self.target_frames = horizon_ms // FRAME_MS
        self.eval_frames = eval_horizon_ms // FRAME_MS
        self.batch_size, self.seed, self.num_workers = batch_size, seed, num_workers
        self.normalization = normalization
        self.both_phases, self.windows = both_phases, windows
        self.window_frames = window_frames or SOURCE_FRAMES + self.target_frames
        self.window_stride = window_stride
        self.train_subjects = train_subjects
        self.data: MotionData | None = None

    def prepare_data(self) -> None:
        """Fill the parse cache (reading only; nothing is written beside the data)."""
        self.load()

    def load(self) -> MotionData:
        if self.data is None:
            self.data = load_motion_data(
                self.path,
                self.actions,
                self.one_hot,
                self.allow_missing,
                self.cache_dir,
                normalization=self.normalization,
                both_phases=self.both_phases,
                train_subjects=self.train_subjects,
            )
        return self.data

    def setup(self, stage: str | None = None) -> None:
        self.load()

    def train_dataloader(self) -> DataLoader:
        trainer = self.trainer
        # Resuming: Lightning restores the step before asking for this loader, so the stream
        # continues with the batch of the next step.
        start_step = trainer.global_step if trainer is not None else 0
        if self.windows == "strided":  # the prior-work set-up: epochs of shuffled windows
            if trainer is not None and trainer.world_size > 1:
                raise ConfigError("data.windows=strided runs in one process (no DDP)")
            windows = self.epoch_windows(start_step)
            self.batches_per_epoch = windows.batches_per_epoch
            return DataLoader(
                windows, batch_size=None, num_workers=self.num_workers, persistent_workers=False
            )
        stream = TrainingWindows(
            self.load().training_sequences(),
            self.window_frames,
            self.batch_size,
            self.seed,
            start_step=start_step,
            rank=trainer.global_rank if trainer is not None else 0,
            world_size=trainer.world_size if trainer is not None else 1,
        )
        return DataLoader(
            stream, batch_size=None, num_workers=self.num_workers, persistent_workers=False
        )

    def epoch_windows(self, start_step: int = 0) -> EpochWindows:
        """The strided windows in epochs (``data.windows=strided``)."""
        return EpochWindows(
            self.load().training_sequences(),
            self.window_frames,
            self.window_stride,
            self.batch_size,
            self.seed,
            start_step,
        )

    def val_dataloader(self) -> DataLoader:
        data = self.load()
        # one batch per evaluable action: its 8 windows, observed + eval_frames future; under
        # data-parallel training every process scores every action (trainer.
        # use_distributed_sampler is false), so each holds the whole protocol's numbers
        items: list[dict[str, Any]] = [
            {"action": a, "windows": torch.from_numpy(data.test_windows(a, self.eval_frames))}
            for a in data.evaluable_actions
        ]
        return DataLoader(items, batch_size=None, shuffle=False)
