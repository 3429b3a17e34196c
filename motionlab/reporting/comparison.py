"""Two runs' difference on the same windows, with paired-bootstrap intervals.

For each action both runs scored, and for the average over those actions, the mean
difference B - A at each reported horizon with its 95% paired-bootstrap interval: the
windows are resampled together for both runs, which removes what the two share (a hard
window is hard for both). An interval that excludes 0 says the difference is unlikely to
come from the windows drawn. Runs that did not score the same windows and horizons are
refused with one line (:class:`ResultsError`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from motionlab.evaluation.intervals import Bootstrap, average_interval, paired_difference
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.schema import Results, ResultsError, read_results
from motionlab.reporting.across_protocols import per_window_views
from motionlab.reporting.markdown import markdown_table


def load(path: Path) -> Results:
    """The results file ``path`` is, or the one in the folder ``path`` is."""
    file = path / "results.json" if path.is_dir() else path
    if not file.is_file():
        raise ResultsError(f"{path}: no results.json there")
    return read_results(file)


def windows_of(results: Results, protocol: str) -> dict[str, list] | None:
    """The windows a run scored under ``protocol`` (None when the file does not list them:
    the single-protocol layout, whose windows are the official ones)."""
    scores = results.protocols.get(protocol)
    return scores.windows if scores else None


def compare(
    a: Results, b: Results, protocol: str, metric: str, bootstrap: Bootstrap
) -> tuple[list[int], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """{action or "average": (mean difference b - a, interval (2, ms))}."""
    views_a, views_b = per_window_views(a), per_window_views(b)
    for name, views in (("A", views_a), ("B", views_b)):
        if metric not in views.get(protocol, {}):
            raise ResultsError(f"run {name} has no per-window {metric} errors for {protocol}")
    ms = list(a.ms)
    if ms != list(b.ms):
        raise ResultsError(f"the runs report different horizons: {a.ms} and {b.ms}")
    windows_a, windows_b = windows_of(a, protocol), windows_of(b, protocol)
    actions = [x for x in views_a[protocol][metric] if x in views_b[protocol][metric]]
    if not actions:
        raise ResultsError("the two runs share no evaluated action")
    differences: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    paired: dict[str, np.ndarray] = {}
    for action in actions:
        if windows_a and windows_b and windows_a.get(action) != windows_b.get(action):
            raise ResultsError(f"{action}: the runs scored different windows")
        errors_a, errors_b = views_a[protocol][metric][action], views_b[protocol][metric][action]
        differences[action] = paired_difference(errors_a, errors_b, bootstrap, action)
        paired[action] = errors_b - errors_a
    mean = np.mean([d[0] for d in differences.values()], axis=0)
    differences[f"average ({len(actions)})"] = (mean, average_interval(paired, bootstrap))
    return ms, differences


def format_comparison(
    names: tuple[str, str], ms: list[int], differences: dict, protocol: str, metric: str
) -> str:
    """The differences as a markdown table under a line naming the runs; a star marks an
    interval that excludes 0."""
    digits = METRIC_REGISTRY[metric].digits + 1

    def cell(mean: float, low: float, high: float) -> str:
        real = "" if low <= 0 <= high else " *"
        return f"{mean:+.{digits}f} [{low:+.{digits}f}, {high:+.{digits}f}]{real}"

    rows = [
        [action, *(cell(mean[i], bounds[0, i], bounds[1, i]) for i in range(len(ms)))]
        for action, (mean, bounds) in differences.items()
    ]
    return "\n".join(
        [
            f"B - A, {protocol}, {metric}: A = {names[0]}, B = {names[1]}",
            *markdown_table(["action", *(f"{m} ms" for m in ms)], rows),
            "* the 95% paired interval excludes 0",
        ]
    )
