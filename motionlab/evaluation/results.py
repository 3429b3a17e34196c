"""What results mean to a reader: the terminal's tables, the paper row a run belongs
to, and the step every command ends with (tables printed, files written through
:mod:`motionlab.evaluation.schema`, the layout's one writer)."""

from __future__ import annotations

import csv
from pathlib import Path

from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.schema import Results, write_results

#: Paper rows of runs made without an experiment preset (e.g. ``motionlab.evaluate``).
ROW_OF_MODEL = {
    "zero_velocity": "Zero-velocity",
    "running_average_2": "Running avg. 2",
    "running_average_4": "Running avg. 4",
}


#: How results and reports title each checkpoint rule of a run that held subject 11 out
#: (motionlab.training.selection).
SELECTION_TITLES = {"last": "last", "s11": "chosen on S11", "test": "chosen on S5 (oracle)"}
#: The file of such a run's folder (and of its record) that keeps every kept checkpoint's
#: criterion on subject 11 and on subject 5: step, s11, s5.
SCORES_FILE = "selection.csv"
#: The folder of such a run (and of its record) that holds its results under the rules
#: its ``select=`` did not name: ``selection/<rule>/results.json``.
SELECTION_FOLDER = "selection"


def read_selection_scores(path: Path) -> list[tuple[int, float, float]]:
    """(step, criterion on S11, criterion on S5) of each checkpoint a ``selection.csv``
    lists, by step."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))[1:]
    return sorted((int(step), float(s11), float(s5)) for step, s11, s5 in rows)


#: What a row trained or scored on synthetic data is marked with.
SYNTHETIC = " (synthetic data)"


def paper_row(results: Results) -> str:
    """The table row a results file belongs to: its own ``row``, a baseline's paper row,
    or else the model's name; marked "(synthetic data)" for a run on synthetic data."""
    row = results.row or ROW_OF_MODEL.get(results.model, results.model)
    data = (results.config or {}).get("data") or {}
    if data.get("synthetic") and not row.endswith(SYNTHETIC):
        return f"{row}{SYNTHETIC}"  # never set beside the paper's numbers
    return row


def counts_for(results: Results, action: str) -> bool:
    """Whether a run's numbers for ``action`` belong in the tables: a single-action model
    counts only for the action it was trained on."""
    trained_on = "all" if results.trained_on is None else results.trained_on
    return not isinstance(trained_on, str) or trained_on in ("all", action)


def format_tables(results: Results) -> str:
    """Every protocol's tables (every metric's, one after the other); for a model in 3D,
    one line saying why the Euler-angle error is absent."""
    tables = []
    for name, scores in results.protocols.items():
        if scores.actions_of("euler") is None:
            tables.append(
                f"{results.model}: {METRIC_REGISTRY['euler'].title} ({scores.name_or(name)}): — "
                "(a model in 3D positions: no angles to score)"
            )
        tables += [format_table(results, name, metric) for metric in scores.scored_metrics()]
    return "\n\n".join(tables)


def format_table(results: Results, protocol: str, metric: str = "euler") -> str:
    """Actions x milliseconds under ``protocol``, then the average; missing actions say
    so in their row."""
    scores, shown = results.protocols[protocol], METRIC_REGISTRY[metric]
    title, number = shown.title, f"5.{shown.digits}f"
    ms, rows, missing = results.ms, scores.actions_of(metric) or {}, results.missing_actions or []
    width = max([len(a) for a in [*rows, *missing, "average (15)"]])
    header = f"{'ms':<{width}} | " + " | ".join(f"{m:>5}" for m in ms)
    windows = (scores.protocol or {}).get("windows")
    count = f", {sum(windows.values())} windows" if isinstance(windows, dict) else ""
    lines = [
        f"{results.model}: {title} ({scores.name_or(protocol)}{count})",
        header,
        "-" * len(header),
    ]
    for action, values in rows.items():
        lines.append(f"{action:<{width}} | " + " | ".join(f"{values[str(m)]:{number}}" for m in ms))
    for action in missing:
        lines.append(
            f"{action:<{width}} | "
            + " | ".join(f"{'-':>5}" for _ in ms)
            + "   (no test recordings)"
        )
    lines.append("-" * len(header))
    average = scores.average_of(metric)
    if average:
        label = f"average ({len(rows)})" if missing else "average"
        lines.append(f"{label:<{width}} | " + " | ".join(f"{average[str(m)]:{number}}" for m in ms))
    return "\n".join(lines)


def print_and_write(results: Results, folder: str | Path, quiet: bool = False) -> list[Path]:
    """What every command ends with: the tables on the terminal, the files in its run folder."""
    if not quiet:
        print(format_tables(results))
    files = write_results(results, folder)
    print("wrote " + ", ".join(str(f) for f in files))
    return files
