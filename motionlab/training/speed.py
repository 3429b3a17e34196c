"""Seconds per training step of a configuration, measured on this machine in a few steps.

The campaign's dry run says how long each job still takes here; a job never run on this
machine has no segments to tell, so a handful of its training steps are timed (after a
few that warm the caches and build the C++ step), with no logger, checkpoint or
evaluation. The figure leaves out the in-training evaluations (a few per cent of a run).
"""

from __future__ import annotations

import time

import lightning as L
from omegaconf import DictConfig

from motionlab.training.build import build
from motionlab.training.quiet import quiet_lightning


class _StepClock(L.Callback):
    """The wall time of the training steps after the first ``warmup``."""

    def __init__(self, warmup: int) -> None:
        self.warmup, self.started, self.timed = warmup, 0.0, 0

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        if trainer.global_step == self.warmup:
            self.started = time.perf_counter()

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        if trainer.global_step > self.warmup:
            self.timed = trainer.global_step - self.warmup
            self.elapsed = time.perf_counter() - self.started


def seconds_per_step(cfg: DictConfig, precision: str, steps: int = 5, warmup: int = 2) -> float:
    """The mean seconds of ``steps`` training steps of ``cfg``'s model in ``precision``."""
    quiet_lightning()
    datamodule, module = build(cfg)
    clock = _StepClock(warmup)
    trainer = L.Trainer(
        accelerator=str(cfg.trainer.accelerator),
        devices=1,
        precision=precision,
        max_steps=warmup + steps,
        limit_val_batches=0,
        num_sanity_val_steps=0,
        gradient_clip_val=cfg.trainer.get("gradient_clip_val"),
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        callbacks=[clock],
    )
    trainer.fit(module, datamodule=datamodule)
    return clock.elapsed / max(clock.timed, 1)
