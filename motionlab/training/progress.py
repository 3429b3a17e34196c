"""How far a run is, in steps of the whole run, so that a resumed run shows it too.

Lightning's bar counts batches of the current epoch towards the steps left: a run resumed
at step 2,104 of 100,000 shows ``2104/?`` and a speed of thousands of steps a second. This
bar's total is ``trainer.max_steps``, its position the global step, and its speed and ETA
count the steps this process has run.

A run in the background (the campaign, ``trainer.enable_progress_bar=false``) writes its
output to a log file, where a bar is a stream of carriage returns. There
:class:`ProgressLines` prints one line every few minutes instead: the step, the speed and
the time left.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import lightning as L
from lightning.pytorch.callbacks import TQDMProgressBar

from motionlab.training.campaign import hours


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


def progress_line(step: int, total: int, steps_run: int, seconds: float, loss: float | None) -> str:
    """``step 34,200 of 100,000 (34%), 0.33 s/step, about 6h02m left, train/loss 0.61``:
    the speed and time left from the ``steps_run`` this process has run in ``seconds``."""
    line = f"step {step:,} of {total:,} ({100 * step // total}%)"
    if steps_run > 0:
        per_step = seconds / steps_run
        line += f", {per_step:.2f} s/step, about {hours(per_step * (total - step))} left"
    if loss is not None:
        line += f", train/loss {loss:.4g}"
    return line


class ProgressLines(L.Callback):
    """Where no progress bar is shown, :func:`progress_line` every ``minutes`` of training
    and at the last step (of a run with ``trainer.max_steps``)."""

    def __init__(self, minutes: float, clock: Callable[[], float] = time.monotonic) -> None:
        self.seconds = 60.0 * minutes
        self.clock = clock
        self._first_step = 0
        self._started = self._printed = 0.0

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._first_step = int(trainer.global_step)  # after any checkpoint was restored
        self._started = self._printed = self.clock()

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, outputs: Any, batch: Any, idx: int
    ) -> None:
        total, step = int(trainer.max_steps or 0), int(trainer.global_step)
        if trainer.progress_bar_callback is not None or not trainer.is_global_zero or total <= 0:
            return
        now = self.clock()
        if now - self._printed < self.seconds and step < total:
            return
        self._printed = now
        loss = trainer.callback_metrics.get("train/loss")
        line = progress_line(
            step,
            total,
            step - self._first_step,
            now - self._started,
            None if loss is None else float(loss),
        )
        print(line, flush=True)
