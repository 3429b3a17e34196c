"""A run's validation curves, out of its TensorBoard events into a small text file.

Training scores the model on the protocol's windows every ``trainer.val_check_interval``
steps and logs it to TensorBoard (``val/<action>/<ms>ms``). ``validation.csv`` keeps the
Euler-angle curves beside ``results.json``, so that a record of final numbers also shows
how each got there (a long-horizon error that rises while the short one still falls is a
model drifting on its own predictions, not one short of steps). Training writes it at the
end of a run; ``python -m motionlab.curves RUN_DIR`` writes it for an older run.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

from motionlab.evaluation.results import VALIDATION_FILE as FILE

#: The in-training Euler-angle scalars: val/<action>/<ms>ms.
TAG = re.compile(r"^val/(?P<action>[a-z]+)/(?P<ms>\d+)ms$")


def validation_curves(run_dir: Path) -> list[tuple[int, str, int, float]]:
    """(step, action, ms, error) of every in-training evaluation under
    ``run_dir/tensorboard``; a step logged twice (a resumed run's event files overlap)
    keeps the value written last (by wall time: file names do not sort in writing order)."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    values: dict[tuple[int, str, int], tuple[float, float]] = {}  # key -> (wall time, error)
    for events in (run_dir / "tensorboard").glob("events.out.tfevents.*"):
        accumulator = EventAccumulator(str(events), size_guidance={"scalars": 0})
        accumulator.Reload()
        for tag in accumulator.Tags()["scalars"]:
            match = TAG.match(tag)
            if match is None or match["action"] == "average":
                continue
            for event in accumulator.Scalars(tag):
                key = (event.step + 1, match["action"], int(match["ms"]))
                if key not in values or event.wall_time >= values[key][0]:
                    values[key] = (event.wall_time, event.value)
    return [(step, action, ms, error) for (step, action, ms), (_, error) in sorted(values.items())]


def write_curves(run_dir: Path, folder: Path | None = None) -> Path | None:
    """``validation.csv`` in ``folder`` (default ``run_dir``); None when the run logged no
    in-training evaluation. Steps count the optimiser steps done (1000, 2000, ...)."""
    rows = validation_curves(run_dir)
    if not rows:
        return None
    target = (folder or run_dir) / FILE
    with target.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["step", "action", "ms", "euler"])
        writer.writerows([step, action, ms, f"{error:.4f}"] for step, action, ms, error in rows)
    return target
