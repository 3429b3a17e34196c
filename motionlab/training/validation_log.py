"""A run's validation curves, written as training runs: ``validation.csv``.

Training scores the model on the protocol's windows every ``trainer.val_check_interval``
steps and logs it (``val/<action>/<ms>ms`` in Euler angles, ``val_<metric>/...`` in 3D:
TensorBoard's curves). ``validation.csv`` keeps every metric's curves beside
``results.json`` (:mod:`motionlab.evaluation.validation_file`), so that a record of final
numbers also shows how each got there (a long-horizon error that rises while the short one
still falls is a model drifting on its own predictions, not one short of steps). The
callback below rewrites it after every in-training evaluation, so a stopped run has its
curve up to its last evaluation and a resumed one continues the same file.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import lightning as L

from motionlab.evaluation.validation_file import FILE, Key, read_rows, write_rows

#: The in-training scalars: val/<action>/<ms>ms (Euler angles), val_<metric>/... (3D).
TAG = re.compile(r"^val(?:_(?P<metric>[a-z]+))?/(?P<action>[a-z]+)/(?P<ms>\d+)ms$")


class ValidationCurves(L.Callback):
    """After each in-training evaluation, its per-action errors in every metric into
    ``dirpath/validation.csv`` at the optimiser steps done (1000, 2000, ...); a step
    evaluated again (a run resumed from an earlier checkpoint) keeps the newer value."""

    def __init__(self, dirpath: str | Path) -> None:
        self.path = Path(dirpath) / FILE

    def on_validation_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking or not trainer.is_global_zero:
            return
        step = int(trainer.global_step)
        new: dict[Key, float] = {}
        for name, value in trainer.callback_metrics.items():
            match = TAG.match(name)
            if match and match["action"] != "average":
                where = (step, match["action"], int(match["ms"]), match["metric"] or "euler")
                new[where] = _number(value)
        if new:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            write_rows(self.path, {**read_rows(self.path), **new})


def _number(value: Any) -> float:
    return float(value.item() if hasattr(value, "item") else value)
