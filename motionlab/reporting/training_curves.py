"""The report's view of training: each run's ``validation.csv`` (written by training) read
back, averaged per paper row, and the swing of a run's own checkpoints."""

from __future__ import annotations

from collections import Counter, defaultdict
from collections.abc import Iterator

from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results
from motionlab.evaluation.validation_file import FILE, curves
from motionlab.reporting.cells import MISSING
from motionlab.reporting.markdown import markdown_table

#: The horizons the report follows through training.
SHOWN_MS = (80, 400, 1000)
#: The metrics it follows: angles for the paper's rows, the field's 3D error for every
#: model (the only curve of a model in 3D).
SHOWN_METRICS = ("euler", "mpjpe")
#: A table shows at most this many evaluations of a run, evenly spaced, the last included.
MAX_COLUMNS = 10

#: row -> ms -> step -> error
RowCurves = dict[str, dict[int, dict[int, float]]]


def counted_curves(
    runs: list[Results], metric: str
) -> Iterator[tuple[str, str, dict[int, dict[int, float]]]]:
    """(row, action, ms -> step -> error in ``metric``) for each run that kept a
    ``validation.csv`` beside its results file, for the actions its numbers count for (a
    single-action run: its own action only)."""
    for results in runs:
        path = results.file.with_name(FILE) if results.file is not None else None
        if path is None or not path.is_file():
            continue
        for action, by_ms in curves(path, metric).items():
            if counts_for(results, action):
                yield paper_row(results), action, by_ms


def row_curves(runs: list[Results], metric: str) -> RowCurves:
    """Paper row -> ms -> step -> error in ``metric`` averaged over the row's counted
    actions, for the runs that kept a ``validation.csv``; steps that not every action
    reached are left out."""
    gathered: dict[tuple[str, int, int], list[float]] = defaultdict(list)
    actions: Counter[str] = Counter()
    for row, _, by_ms in counted_curves(runs, metric):
        actions[row] += 1
        for ms in SHOWN_MS:
            for step, error in by_ms.get(ms, {}).items():
                gathered[(row, ms, step)].append(error)
    averaged: RowCurves = {}
    for (row, ms, step), errors in sorted(gathered.items()):
        if len(errors) == actions[row]:
            averaged.setdefault(row, {}).setdefault(ms, {})[step] = sum(errors) / len(errors)
    return averaged


def late_swing(runs: list[Results]) -> dict[tuple[str, str, int], tuple[float, float, int]]:
    """(row, action, ms) -> the lowest and highest in-training error over the second half
    of training, and the step that half starts at. A final checkpoint's distance from a
    published cell means little when the run's own checkpoints swing across that cell."""
    errors: dict[tuple[str, str, int], list[float]] = defaultdict(list)
    starts: dict[tuple[str, str, int], int] = {}
    for row, action, by_ms in counted_curves(runs, "euler"):
        for ms, by_step in by_ms.items():
            half = max(by_step) // 2
            errors[(row, action, ms)] += [e for step, e in by_step.items() if step >= half]
            starts[(row, action, ms)] = min(starts.get((row, action, ms), half), half)
    return {key: (min(e), max(e), starts[key]) for key, e in errors.items() if e}


def curves_section(by_metric: dict[str, RowCurves], figures: dict[str, str]) -> list[str]:
    """The report's tables of the in-training evaluation, one per metric of
    :data:`SHOWN_METRICS` that some run kept: each row's error (averaged over its actions)
    by step. Rows evaluated at the same steps share a table; a run evaluated more often
    than :data:`MAX_COLUMNS` times shows that many of its evaluations, evenly spaced."""
    lines: list[str] = []
    for metric, row_errors in by_metric.items():
        if not row_errors:
            continue
        title = METRIC_REGISTRY[metric].title
        lines += [
            f"{title} on the protocol's windows, averaged over each row's "
            "actions, by training step (from each run's `validation.csv`).",
            "",
        ]
        for steps, rows in _by_schedule(row_errors).items():
            shown = _spread(steps)
            if len(shown) < len(steps):
                lines += [f"{len(shown)} of these runs' {len(steps)} evaluations:", ""]
            lines += [*markdown_table(_header(shown), _rows(row_errors, rows, shown)), ""]
        if metric in figures:
            lines += [f"![{title} by training step]({figures[metric]})", ""]
    return ["## During training", "", *lines] if lines else []


def _by_schedule(row_errors: RowCurves) -> dict[tuple[int, ...], list[str]]:
    """The rows grouped by the steps they were evaluated at."""
    groups: dict[tuple[int, ...], list[str]] = defaultdict(list)
    for row, by_ms in row_errors.items():
        groups[tuple(sorted({s for by_step in by_ms.values() for s in by_step}))].append(row)
    return dict(groups)


def _spread(steps: tuple[int, ...]) -> list[int]:
    """At most :data:`MAX_COLUMNS` of ``steps``, evenly spaced, ending with the last."""
    if len(steps) <= MAX_COLUMNS:
        return list(steps)
    return [steps[round((k + 1) * len(steps) / MAX_COLUMNS) - 1] for k in range(MAX_COLUMNS)]


def _header(steps: list[int]) -> list[str]:
    return ["row", "ms", *(f"{s // 1000}k" if s % 1000 == 0 else str(s) for s in steps)]


def _rows(row_errors: RowCurves, rows: list[str], steps: list[int]) -> list[list[str]]:
    lines = []
    for row in rows:
        for ms, by_step in sorted(row_errors[row].items()):
            errors = (f"{by_step[s]:.2f}" if s in by_step else MISSING for s in steps)
            lines.append([row, str(ms), *errors])
    return lines
