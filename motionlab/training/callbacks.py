"""Training callbacks the configs can add (``callbacks=...``)."""

from __future__ import annotations

from collections.abc import Sequence

import lightning as L
import numpy as np
import torch

#: The prior-work code's input-noise schedule: (iteration, std in normalised units).
PRIOR_WORK_NOISE: tuple[tuple[int, float], ...] = (
    (0, 1e-5),
    (250, 0.01),
    (500, 0.05),
    (1000, 0.1),
    (1300, 0.2),
    (2000, 0.3),
    (2500, 0.5),
    (3300, 0.7),
)


def noise_at(iteration: int, schedule: Sequence[tuple[int, float]] = PRIOR_WORK_NOISE) -> float:
    """The std in force at ``iteration``: that of the last change at or before it."""
    current = schedule[0][1]
    for start, std in schedule:
        if iteration >= start:
            current = std
    return current


class InputNoiseSchedule(L.Callback):
    """Before every training step, sets the model's ``input_noise_std`` from the schedule
    and its ``noise_generator`` for the step.

    The std is the schedule's value at the first step of the epoch of windows the step is
    in (``datamodule.batches_per_epoch``; every step if the data has no epochs), as the
    prior-work code changed it only between epochs. The noise of step ``k`` is drawn from
    ``(seed, k)`` alone, so that a run resumed from a checkpoint draws the noise the
    uninterrupted run drew.
    """

    def __init__(self, schedule: Sequence[Sequence[float]] = PRIOR_WORK_NOISE) -> None:
        self.schedule = [(int(start), float(std)) for start, std in schedule]

    def on_train_batch_start(
        self, trainer: L.Trainer, pl_module: L.LightningModule, batch, batch_idx: int
    ) -> None:
        step = trainer.global_step
        datamodule = getattr(trainer, "datamodule", None)
        per_epoch = getattr(datamodule, "batches_per_epoch", None) or 1
        std = noise_at(step - step % per_epoch, self.schedule)
        seed = int(getattr(datamodule, "seed", 0))
        model = pl_module.model
        model.input_noise_std = std
        generator = torch.Generator(device=batch.device)
        generator.manual_seed(int(np.random.SeedSequence([seed, step]).generate_state(1)[0]))
        model.noise_generator = generator
        pl_module.log("train/input_noise_std", std, on_step=True, on_epoch=False)
