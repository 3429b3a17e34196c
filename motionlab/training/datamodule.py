"""The LightningDataModule: training windows, and the protocol's test windows as validation.

It is what the ``data=...`` config group builds (``hydra.utils.instantiate(cfg.data, ...)``):
the group's keys are its arguments, and their defaults live in the group's yaml only.
"""

from __future__ import annotations

from typing import Any

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader

from motionlab.data.dataset import MotionData, load_motion_data
from motionlab.data.h36m import FRAME_MS, HELD_OUT_SUBJECT
from motionlab.data.normalization import Normalization
from motionlab.data.sampling import EpochWindows, TrainingWindows
from motionlab.data.synthetic import cached_synthetic_release
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.errors import ConfigError
from motionlab.evaluation.spaces import to_model_space
from motionlab.models.contract import Space


class MotionDataModule(L.LightningDataModule):
    """Serves the seeded training stream (in the model's space) and the 8 official
    windows per action (standardised, as every evaluation reads them).

    Every data option is required (``conf/data/`` holds their values and says why); the
    training run's own keys (``batch_size``, ``seed``, ``num_workers``, ``eval_horizon_ms``)
    are given by the command that trains, and an evaluating command gives none of them.
    """

    def __init__(
        self,
        *,
        path: str,
        actions: str | list[str],
        one_hot: bool,
        allow_missing: bool,
        cache_dir: str | None,
        synthetic: bool,
        windows: str,
        window_frames: int | None,
        window_stride: int,
        first_frame: int,
        drop_last: bool,
        time_reversal: float,
        both_phases: bool,
        train_subjects: list[int] | tuple[int, ...],
        horizon_ms: int | None = None,
        action: str | None = None,
        eval_horizon_ms: int | None = None,
        batch_size: int | None = None,
        seed: int | None = None,
        num_workers: int = 0,
        normalization: Normalization | None = None,
        with_train: bool = True,
    ) -> None:
        """``horizon_ms``: the loss horizon (``horizon=...`` sets it; an evaluating command
        has none); ``action``: the one action of ``data=single_action`` (its ``actions`` is
        that action too); ``normalization``: statistics to use instead of the training
        recordings' (a checkpoint's); ``with_train=False`` reads the test subject only."""
        super().__init__()
        self.actions = actions if isinstance(actions, str) else [str(a) for a in actions]
        if action is not None and self.actions not in (action, [action]):
            raise ConfigError(f"data.action={action} but data.actions={actions}: give one")
        self.path = str(cached_synthetic_release(cache_dir) if synthetic else path)
        self.one_hot, self.allow_missing, self.cache_dir = one_hot, allow_missing, cache_dir
        #: training batches per epoch of windows (data.windows=strided; None: an endless
        #: stream without epochs)
        self.batches_per_epoch: int | None = None
        self.eval_frames = eval_horizon_ms // FRAME_MS if eval_horizon_ms else None
        self.batch_size, self.seed, self.num_workers = batch_size, seed, num_workers
        self.normalization, self.with_train = normalization, with_train
        self.both_phases, self.windows = both_phases, windows
        if window_frames is None and horizon_ms is not None:
            window_frames = SOURCE_FRAMES + horizon_ms // FRAME_MS
        self.window_frames = window_frames
        self.window_stride, self.first_frame = window_stride, first_frame
        self.drop_last, self.time_reversal = drop_last, float(time_reversal)
        if not 0.0 <= self.time_reversal <= 1.0:
            raise ConfigError(f"data.time_reversal={time_reversal}: a probability, 0..1")
        self.train_subjects = tuple(int(s) for s in train_subjects)
        self.data: MotionData | None = None
        #: the space training windows are served in (:meth:`serve_space`)
        self.space: Space = "normalized"
        self._sequences: tuple[Space, list[np.ndarray]] | None = None

    def serve_space(self, space: Space) -> None:
        """Serve training windows in ``space``, the model's: every training sequence is
        converted once (forward kinematics of every frame for an ``xyz`` model), not every
        batch."""
        self.space = space

    def training_sequences(self) -> list[np.ndarray]:
        """The training sequences in :attr:`space`, converted on first use and kept."""
        if self._sequences is None or self._sequences[0] != self.space:
            data = self.load()
            sequences = data.training_sequences()
            if self.space != "normalized":
                sequences = [
                    to_model_space(torch.from_numpy(s), self.space, data.normalization).numpy()
                    for s in sequences
                ]
            self._sequences = (self.space, sequences)
        return self._sequences[1]

    @property
    def holds_out(self) -> bool:
        """Whether training leaves subject 11 out (later work's split): then it is read
        too, to choose checkpoints on (:mod:`motionlab.training.selection`)."""
        return self.with_train and HELD_OUT_SUBJECT not in self.train_subjects

    @property
    def trained_on(self) -> str | list[str]:
        """What the report groups a run by: ``"all"``, one action, or a list of them."""
        return self.actions

    def prepare_data(self) -> None:
        """Fill the parse cache (reading only; nothing is written beside the data)."""
        self.load()

    def load(self) -> MotionData:
        if self.data is None:
            self.data = load_motion_data(
                self.path,
                self.actions,
                one_hot=self.one_hot,
                allow_missing=self.allow_missing,
                cache_dir=self.cache_dir,
                normalization=self.normalization,
                with_train=self.with_train,
                both_phases=self.both_phases,
                train_subjects=self.train_subjects,
                held_out_subjects=(HELD_OUT_SUBJECT,) if self.holds_out else (),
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
            self.training_sequences(),
            self.window_frames,
            self.batch_size,
            self.seed,
            start_step=start_step,
            rank=trainer.global_rank if trainer is not None else 0,
            world_size=trainer.world_size if trainer is not None else 1,
            time_reversal=self.time_reversal,
        )
        return DataLoader(
            stream, batch_size=None, num_workers=self.num_workers, persistent_workers=False
        )

    def epoch_windows(self, start_step: int = 0) -> EpochWindows:
        """The strided windows in epochs (``data.windows=strided``)."""
        return EpochWindows(
            self.training_sequences(),
            self.window_frames,
            self.window_stride,
            self.batch_size,
            self.seed,
            start_step,
            first_frame=self.first_frame,
            drop_last=self.drop_last,
            time_reversal=self.time_reversal,
        )

    def validation_batches(self) -> list[dict[str, Any]]:
        """One batch per evaluable action: its 8 official windows, observed + eval_frames
        future, standardised."""
        data = self.load()
        return [
            {"action": a, "windows": torch.from_numpy(data.test_windows(a, self.eval_frames))}
            for a in data.evaluable_actions
        ]

    def val_dataloader(self) -> DataLoader:
        # under data-parallel training every process scores every action (trainer.
        # use_distributed_sampler is false), so each holds the whole protocol's numbers
        return DataLoader(self.validation_batches(), batch_size=None, shuffle=False)
