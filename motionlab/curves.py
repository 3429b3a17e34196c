"""A run's validation curves, out of its TensorBoard events into a small text file.

Training scores the model on the protocol's windows every ``trainer.val_check_interval``
steps and logs it to TensorBoard (``val/<action>/<ms>ms``). ``validation.csv`` keeps the
Euler-angle curves beside ``results.json``, so that a record of final numbers also shows
how each got there (a long-horizon error that rises while the short one still falls is a
model drifting on its own predictions, not one short of steps). Training writes it at the
end of a run; for older runs:

    python -m motionlab.curves RUN_DIR [RUN_DIR ...]
"""

from __future__ import annotations

import csv
import re
import sys
from collections import Counter, defaultdict
from collections.abc import Iterator
from pathlib import Path

#: The in-training Euler-angle scalars: val/<action>/<ms>ms.
TAG = re.compile(r"^val/(?P<action>[a-z]+)/(?P<ms>\d+)ms$")
FILE = "validation.csv"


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


def read_curves(path: Path) -> dict[str, dict[int, dict[int, float]]]:
    """action -> ms -> step -> error, from a ``validation.csv``."""
    curves: dict[str, dict[int, dict[int, float]]] = {}
    with path.open() as handle:
        for row in csv.DictReader(handle):
            by_ms = curves.setdefault(row["action"], {}).setdefault(int(row["ms"]), {})
            by_ms[int(row["step"])] = float(row["euler"])
    return curves


#: The horizons the report follows through training.
SHOWN_MS = (80, 400, 1000)


def counted_curves(runs: list[dict]) -> Iterator[tuple[str, str, dict[int, dict[int, float]]]]:
    """(row, action, ms -> step -> error) for each run that kept a ``validation.csv``, for
    the actions its numbers count for (a single-action run: its own action only)."""
    from motionlab.evaluation.results import counts_for, paper_row

    for results in runs:
        path = Path(results["_file"]).with_name(FILE) if "_file" in results else None
        if path is None or not path.is_file():
            continue
        for action, by_ms in read_curves(path).items():
            if counts_for(results, action):
                yield paper_row(results), action, by_ms


def row_curves(runs: list[dict]) -> dict[str, dict[int, dict[int, float]]]:
    """Paper row -> ms -> step -> error averaged over the row's counted actions, for the
    runs that kept a ``validation.csv``; steps that not every action reached are left out."""
    gathered: dict[tuple[str, int, int], list[float]] = defaultdict(list)
    actions: Counter[str] = Counter()
    for row, _, by_ms in counted_curves(runs):
        actions[row] += 1
        for ms in SHOWN_MS:
            for step, error in by_ms.get(ms, {}).items():
                gathered[(row, ms, step)].append(error)
    curves: dict[str, dict[int, dict[int, float]]] = {}
    for (row, ms, step), errors in sorted(gathered.items()):
        if len(errors) == actions[row]:
            curves.setdefault(row, {}).setdefault(ms, {})[step] = sum(errors) / len(errors)
    return curves


def late_swing(runs: list[dict]) -> dict[tuple[str, str, int], tuple[float, float, int]]:
    """(row, action, ms) -> the lowest and highest in-training error over the second half
    of training, and the step that half starts at. A final checkpoint's distance from a
    published cell means little when the run's own checkpoints swing across that cell."""
    errors: dict[tuple[str, str, int], list[float]] = defaultdict(list)
    starts: dict[tuple[str, str, int], int] = {}
    for row, action, by_ms in counted_curves(runs):
        for ms, by_step in by_ms.items():
            half = max(by_step) // 2
            errors[(row, action, ms)] += [e for step, e in by_step.items() if step >= half]
            starts[(row, action, ms)] = min(starts.get((row, action, ms), half), half)
    return {key: (min(e), max(e), starts[key]) for key, e in errors.items() if e}


def curves_section(curves: dict[str, dict[int, dict[int, float]]], figure: str | None) -> list[str]:
    """The report's table of the in-training evaluation: each row's error (averaged over
    its actions) every 1000 steps."""
    if not curves:
        return []
    steps = sorted({s for by_ms in curves.values() for by_step in by_ms.values() for s in by_step})
    lines = [
        "## During training",
        "",
        "Euler-angle error on the protocol's windows, averaged over each row's actions, by "
        "training step (from each run's `validation.csv`).",
        "",
        "| row | ms | "
        + " | ".join(f"{s // 1000}k" if s % 1000 == 0 else str(s) for s in steps)
        + " |",
        "|" + "---|" * (len(steps) + 2),
    ]
    for row, by_ms in curves.items():
        for ms in sorted(by_ms):
            cells = [f"{by_ms[ms][s]:.2f}" if s in by_ms[ms] else "—" for s in steps]
            lines.append(f"| {row} | {ms} | " + " | ".join(cells) + " |")
    lines.append("")
    if figure:
        lines += [f"![Error by training step]({figure})", ""]
    return lines


def main(argv: list[str] | None = None) -> None:
    folders = [Path(a) for a in (sys.argv[1:] if argv is None else argv)]
    if not folders:
        raise SystemExit("usage: python -m motionlab.curves RUN_DIR [RUN_DIR ...]")
    for folder in folders:
        written = write_curves(folder)
        print(f"wrote {written}" if written else f"{folder}: no in-training evaluation logged")


if __name__ == "__main__":
    main()
