"""A run's segments: every start or resume of a run trains one segment of its steps.

A long run is often stopped and resumed, on another day or machine, in another precision
or with newer code. Its results file is written by the process that trains the last
segment, so without a record of the earlier ones it would name only that process's wall
time and device. Each checkpoint therefore carries the segments so far: when each began,
the steps it trained (from, to), its wall seconds, device, precision and commit. A resume
reads them back and appends its own; the final results list them all.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import lightning as L

#: The checkpoint key that holds the segments trained before the current one.
KEY = "motionlab_segments"


class RunSegments(L.Callback):
    """Keeps ``current`` (the facts of the segment this process trains: started,
    precision, commit; the device in words, by ``describe``, once training starts on it)
    and the earlier segments read from the checkpoint the fit resumed from."""

    def __init__(self, current: dict[str, Any], describe: Callable[[Any], str] = str) -> None:
        self.current = dict(current)
        self.describe = describe
        self.earlier: list[dict[str, Any]] = []
        self.first_step = 0
        self._clock = time.monotonic()

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self.first_step = int(trainer.global_step)  # after any checkpoint was restored
        self.current["device"] = self.describe(pl_module.device)

    def on_save_checkpoint(
        self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]
    ) -> None:
        checkpoint[KEY] = self.segments(int(trainer.global_step))

    def on_load_checkpoint(
        self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]
    ) -> None:
        self.earlier = [dict(s) for s in checkpoint.get(KEY, [])]
        step = int(checkpoint.get("global_step", 0))
        if step and not self.earlier:  # a checkpoint written before segments were kept
            self.earlier = [{"steps_from": 0, "steps_to": step, "recorded": False}]

    def segments(self, step: int) -> list[dict[str, Any]]:
        """The earlier segments, then the current one up to ``step``."""
        current = {
            **self.current,
            "steps_from": self.first_step,
            "steps_to": step,
            "wall_s": round(time.monotonic() - self._clock, 1),
        }
        return [*self.earlier, current]


def total_wall_s(segments: list[dict[str, Any]]) -> float:
    """The wall seconds of every segment that recorded its own."""
    return round(sum(float(s.get("wall_s") or 0.0) for s in segments), 1)
