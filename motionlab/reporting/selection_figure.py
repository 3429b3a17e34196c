"""How a run's checkpoint was chosen, as a picture: every kept checkpoint's criterion on
subject 11 and on the test subject 5, against its step.

A run that holds subject 11 out scores each kept checkpoint on both subjects with one
criterion (``selection.csv``, :mod:`motionlab.training.selection`). The honest choice is
the lowest S11 score; a codebase that chooses on its test set prints the lowest S5 score
instead. One panel per run shows both curves and both choices: the gap between S5's
curve at the S11 choice and S5's own minimum is what test-set selection flatters the
number by.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from motionlab.data.h36m import HELD_OUT_SUBJECT, TEST_SUBJECT
from motionlab.evaluation.results import SCORES_FILE, paper_row, read_selection_scores
from motionlab.evaluation.schema import Results

#: Panels per line of the figure.
COLUMNS = 4


def selection_runs(runs: Sequence[Results]) -> list[tuple[str, list[tuple[int, float, float]]]]:
    """(title, scores) of each run whose folder keeps a ``selection.csv``, by title."""
    found = []
    for results in runs:
        if results.file is None or not (path := results.file.parent / SCORES_FILE).is_file():
            continue
        found.append((f"{paper_row(results)}, seed {results.seed}", read_selection_scores(path)))
    return sorted(found)


def selection_figure(runs: Sequence[Results]) -> Figure | None:
    """One panel per run with a ``selection.csv`` (None without any)."""
    found = selection_runs(runs)
    if not found:
        return None
    columns = min(len(found), COLUMNS)
    lines = -(-len(found) // columns)
    figure = Figure(figsize=(3.6 * columns, 3.0 * lines + 0.6))
    axes = figure.subplots(lines, columns, squeeze=False)
    for axis, (title, scores) in zip(axes.flat, found, strict=False):
        steps = [step for step, _, _ in scores]
        held_out = [s11 for _, s11, _ in scores]
        test = [s5 for _, _, s5 in scores]
        honest = min(range(len(scores)), key=lambda k: (held_out[k], steps[k]))
        oracle = min(range(len(scores)), key=lambda k: (test[k], steps[k]))
        axis.plot(steps, held_out, marker="o", markersize=3, label=f"S{HELD_OUT_SUBJECT}")
        axis.plot(steps, test, marker="o", markersize=3, label=f"S{TEST_SUBJECT} (test)")
        axis.axvline(steps[honest], color="C0", linestyle="--", linewidth=1, label="chosen on S11")
        axis.axvline(
            steps[oracle], color="C1", linestyle=":", linewidth=1.5, label="chosen on S5 (oracle)"
        )
        gain = test[honest] - test[oracle]
        axis.set_title(f"{title}\nthe oracle's gain on S5: {gain:.2f}", fontsize=8)
        axis.set_xlabel("step")
        axis.grid(alpha=0.3)
    for axis in list(axes.flat)[len(found) :]:
        axis.set_visible(False)
    axes[0][0].set_ylabel("criterion (lower is better)")
    axes[0][0].legend(fontsize=7)
    figure.suptitle(
        "Checkpoint selection: each kept checkpoint's criterion (its model's own error on "
        "random256) on S11 and on S5",
        fontsize=9,
    )
    figure.tight_layout()
    return figure


def plot_selection(runs: Sequence[Results], path: Path) -> Path | None:
    """:func:`selection_figure` written to ``path`` (nothing without a ``selection.csv``)."""
    figure = selection_figure(runs)
    if figure is None:
        return None
    figure.savefig(path, dpi=110, metadata={"Software": None})
    return path
