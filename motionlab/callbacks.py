"""Training callbacks the configs can add (``callbacks=...``)."""

from __future__ import annotations

from collections.abc import Sequence

import lightning as L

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
    """Sets ``model.input_noise_std`` from the iteration (global step) at the start of
    each epoch, as the prior-work code changed it only between epochs."""

    def __init__(self, schedule: Sequence[Sequence[float]] = PRIOR_WORK_NOISE) -> None:
        self.schedule = [(int(start), float(std)) for start, std in schedule]

    def on_train_epoch_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        pl_module.model.input_noise_std = noise_at(trainer.global_step, self.schedule)
        pl_module.log("train/input_noise_std", pl_module.model.input_noise_std)
