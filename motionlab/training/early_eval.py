"""One early evaluation, so that a run shows it is sane long before its first validation.

The in-training validation comes every ``trainer.val_check_interval`` steps (1000 by
default: several minutes on a CPU). :class:`EarlyEvaluation` scores the model once,
at ``early_eval_step`` (``conf/train.yaml``), as that validation does (the official srnn8
windows of every action, the same precision), prints one line and logs the same
``val/...`` scalars to the run's loggers (TensorBoard's curves then begin at that step).

It is a look, not part of the record: it writes no checkpoint and no ``validation.csv``
row (that file holds the validation every ``val_check_interval`` steps, which the report
averages and draws), and it runs with the random state forked, so that a run trains
exactly as it would without it.
"""

from __future__ import annotations

from typing import Any

import lightning as L
import torch

from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.training.datamodule import MotionDataModule
from motionlab.training.module import MotionForecaster, scalar_prefix, validation_metrics

#: The metrics the line may show, the first one scored: the Euler-angle error, or for a
#: model in 3D (no angles) the MPJPE.
SHOWN = ("euler", "mpjpe")


def is_due(step: int | None, global_step: int, val_check_interval: Any) -> bool:
    """Whether the early evaluation runs now: at ``step`` steps done, unless the
    validation every ``val_check_interval`` steps scores that step anyway."""
    if step is None or global_step != step:
        return False
    return not (isinstance(val_check_interval, int) and step % val_check_interval == 0)


def summary(step: int, metrics: dict[str, float]) -> str:
    """The one line: the average over actions at each reported horizon."""
    for metric in SHOWN:
        prefix = scalar_prefix(metric)
        averages = {
            int(key.rsplit("/", 1)[1].removesuffix("ms")): value
            for key, value in metrics.items()
            if key.startswith(f"{prefix}/average/")
        }
        if averages:
            shown = ", ".join(f"{ms} ms {averages[ms]:.2f}" for ms in sorted(averages))
            title = METRIC_REGISTRY[metric].title
            return f"early evaluation at step {step} (srnn8, average over actions): {title} {shown}"
    return f"early evaluation at step {step}: no windows to score"


class EarlyEvaluation(L.Callback):
    """At ``step`` optimiser steps done (None: never), the validation's numbers once, of a
    :class:`MotionForecaster` trained on a :class:`MotionDataModule` (``motionlab.train``)."""

    def __init__(self, step: int | None) -> None:
        self.step = step

    def on_train_batch_end(
        self,
        trainer: L.Trainer,
        pl_module: L.LightningModule,
        outputs: Any,
        batch: Any,
        batch_idx: int,
    ) -> None:
        step = int(trainer.global_step)
        if not trainer.is_global_zero or not is_due(self.step, step, trainer.val_check_interval):
            return
        self.step = None  # once, also when a step spans several batches (accumulation)
        metrics = self.evaluate(trainer, pl_module)  # type: ignore[arg-type]
        for logger in trainer.loggers:  # at the x of the step's other scalars (step - 1)
            logger.log_metrics(metrics, step=step - 1)
        line = summary(step, metrics)
        bar = trainer.progress_bar_callback
        if bar is not None:
            bar.print(line)  # above the progress bar, not through it
        else:
            print(line, flush=True)

    @staticmethod
    def evaluate(trainer: L.Trainer, module: MotionForecaster) -> dict[str, float]:
        """The validation's scalars now, in eval mode and the run's precision, with the
        random state forked (so that training goes on as it would without this)."""
        modes = {m: m.training for m in module.modules()}
        cuda = [module.device] if module.device.type == "cuda" else []
        datamodule: MotionDataModule = trainer.datamodule  # type: ignore[assignment]
        errors: dict[str, dict[str, torch.Tensor]] = {}
        try:
            module.eval()
            with (
                torch.random.fork_rng(devices=cuda),
                torch.no_grad(),
                trainer.precision_plugin.val_step_context(),
            ):
                for batch in datamodule.validation_batches():
                    windows = batch["windows"].to(module.device)
                    for metric, curves in module.protocol_errors(batch["action"], windows).items():
                        errors.setdefault(metric, {}).update(curves)
        finally:
            for submodule, training in modes.items():
                submodule.train(training)
        return validation_metrics(errors)
