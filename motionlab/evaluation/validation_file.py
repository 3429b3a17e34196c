"""``validation.csv``: a run's in-training errors, its one reader and writer.

Training scores the model on the protocol's windows every ``trainer.val_check_interval``
steps; the file keeps those numbers beside ``results.json``, one line per step, action and
horizon (ms) and one column per metric the model was scored in: ``euler`` for a model in
angles, ``mm`` and ``mpjpe`` for every model (3D positions), so a model in 3D has a curve
too. A cell is empty where a step was not scored in that metric.
"""

from __future__ import annotations

import csv
import os
from pathlib import Path

FILE = "validation.csv"
#: The columns before the metrics.
KEYS = ("step", "action", "ms")
#: (step, action, ms, metric)
Key = tuple[int, str, int, str]


def read_rows(path: Path) -> dict[Key, float]:
    """(step, action, ms, metric) -> error of a ``validation.csv`` ({} when there is none)."""
    if not path.is_file():
        return {}
    rows: dict[Key, float] = {}
    with path.open() as handle:
        reader = csv.DictReader(handle)
        metrics = [name for name in reader.fieldnames or () if name not in KEYS]
        for line in reader:
            where = (int(line["step"]), line["action"], int(line["ms"]))
            rows.update({(*where, m): float(line[m]) for m in metrics if line[m]})
    return rows


def write_rows(path: Path, rows: dict[Key, float]) -> Path:
    """``validation.csv`` of ``rows``, by step, action and ms, the Euler-angle error the
    first metric; written whole or not at all."""
    metrics = sorted({metric for *_, metric in rows}, key=lambda m: (m != "euler", m))
    lines: dict[tuple[int, str, int], dict[str, float]] = {}
    for (step, action, ms, metric), error in rows.items():
        lines.setdefault((step, action, ms), {})[metric] = error
    partial = path.with_name(path.name + ".partial")
    with partial.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow([*KEYS, *metrics])
        for where, errors in sorted(lines.items()):
            writer.writerow([*where, *(f"{errors[m]:.4f}" if m in errors else "" for m in metrics)])
    os.replace(partial, path)
    return path


def curves(path: Path, metric: str) -> dict[str, dict[int, dict[int, float]]]:
    """action -> ms -> step -> error in ``metric``, from a ``validation.csv``."""
    by_action: dict[str, dict[int, dict[int, float]]] = {}
    for (step, action, ms, scored), error in read_rows(path).items():
        if scored == metric:
            by_action.setdefault(action, {}).setdefault(ms, {})[step] = error
    return by_action
