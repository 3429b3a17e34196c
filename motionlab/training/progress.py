"""The training progress bar in steps of the whole run, so that a resumed run shows it too.

Lightning's bar counts batches of the current epoch towards the steps left: a run resumed
at step 2,104 of 100,000 shows ``2104/?`` and a speed of thousands of steps a second. This
bar's total is ``trainer.max_steps``, its position the global step, and its speed and ETA
count the steps this process has run.
"""

from __future__ import annotations

from typing import Any

import lightning as L
from lightning.pytorch.callbacks import TQDMProgressBar


class StepProgressBar(TQDMProgressBar):
    """:class:`TQDMProgressBar` with the training bar at ``global_step`` of ``max_steps``."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._counting = False

    def on_train_start(self, trainer: L.Trainer, *args: Any) -> None:
        super().on_train_start(trainer, *args)
        self._counting = False

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, outputs: Any, batch: Any, idx: int
    ) -> None:
        if not (trainer.max_steps and trainer.max_steps > 0):
            super().on_train_batch_end(trainer, pl_module, outputs, batch, idx)
            return
        bar, step = self.train_progress_bar, trainer.global_step
        if not self._counting:  # the first step of this process: the restored one is known
            bar.reset(total=trainer.max_steps)
            bar.initial = bar.n = step - 1  # the rate and ETA count from here
            bar.set_description("Training")
            self._counting = True
        if step % max(self.refresh_rate, 1) == 0 or step == trainer.max_steps:
            bar.n = step
            bar.set_postfix(self.get_metrics(trainer, pl_module))  # refreshes the bar

    def on_train_epoch_start(self, trainer: L.Trainer, *args: Any) -> None:
        super().on_train_epoch_start(trainer, *args)
        if self._counting and trainer.max_steps and trainer.max_steps > 0:  # a later epoch
            bar = self.train_progress_bar
            bar.reset(total=trainer.max_steps)
            bar.initial = bar.n = trainer.global_step
            bar.set_description("Training")
