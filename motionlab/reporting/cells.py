"""The paper's cells: our numbers for each (row, action) over seeds beside the printed
ones, one :class:`Comparison` per cell and horizon, and how a cell is written."""

from __future__ import annotations

import statistics
from collections import defaultdict
from dataclasses import dataclass, field

from motionlab.data.h36m import ACTIONS
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results
from motionlab.reference import PAPER_MS

#: What a table shows for a number that was not run or could not be evaluated.
MISSING = "—"


@dataclass
class Cell:
    """Our values for one (row, action) over seeds: {ms: [value per run]}."""

    values: dict[int, list[float]] = field(default_factory=lambda: defaultdict(list))
    curves: list[list[float]] = field(default_factory=list)

    def mean(self, ms: int) -> float | None:
        runs = self.values.get(ms)
        return statistics.fmean(runs) if runs else None

    def std(self, ms: int) -> float | None:
        runs = self.values.get(ms)
        return statistics.stdev(runs) if runs and len(runs) > 1 else None

    def runs(self, ms: int) -> int:
        return len(self.values.get(ms, []))


def gather(runs: list[Results]) -> dict[tuple[str, str], Cell]:
    """Group per-action errors by (row, action); a single-action run counts only for its own."""
    cells: dict[tuple[str, str], Cell] = defaultdict(Cell)
    for results in runs:
        row, curves = paper_row(results), results.per_frame_of("euler") or {}
        for action, values in (results.first.actions_of("euler") or {}).items():  # none in 3D
            if not counts_for(results, action):
                continue
            cell = cells[(row, action)]
            for ms, value in values.items():
                cell.values[int(ms)].append(float(value))
            if action in curves:
                cell.curves.append(curves[action])
    return cells


def average_cell(
    cells: dict[tuple[str, str], Cell], row: str, actions: tuple[str, ...]
) -> tuple[Cell, list[str]]:
    """Our average over the actions we have numbers for, and which actions those are."""
    have = [a for a in actions if (row, a) in cells]
    average = Cell()
    for ms in PAPER_MS:
        means = [cells[(row, a)].mean(ms) for a in have if cells[(row, a)].mean(ms) is not None]
        if means:
            average.values[ms] = [statistics.fmean(means)]
    return average, have


def published_average(
    paper: dict[tuple[str, str], dict[int, float]], row: str, actions: list[str]
) -> dict[int, float] | None:
    """The paper's cells for ``row`` averaged over ``actions``; the printed average when
    those are all 15 (or when we have none). An average over fewer actions than the
    paper's is only comparable with the paper's mean over the same actions."""
    if not actions or len(actions) == len(ACTIONS):
        return paper.get((row, "average"))
    if any((row, a) not in paper for a in actions):
        return None
    return {ms: statistics.fmean(paper[(row, a)][ms] for a in actions) for ms in PAPER_MS}


def signed_difference(difference: float) -> str:
    """+0.05 / -0.05; a difference that rounds to zero shows as +0.00, never -0.00."""
    return f"{round(difference, 2) or 0.0:+.2f}"


def cell_text(cell: Cell | None, ms: int) -> str:
    if cell is None or cell.mean(ms) is None:
        return MISSING
    std = cell.std(ms)
    return f"{cell.mean(ms):.2f}" + (f" ± {std:.2f}" if std is not None else "")


@dataclass(frozen=True)
class Comparison:
    """One cell of the paper's tables: ours (the mean over the runs that give it, their
    std where several) beside the printed value; None where either is missing."""

    table: str
    row: str
    action: str
    ms: int
    ours: float | None
    std: float | None
    runs: int
    paper: float | None

    @property
    def diff(self) -> float | None:
        """Ours minus the paper's."""
        return None if self.ours is None or self.paper is None else self.ours - self.paper

    def csv_row(self) -> list[str]:
        """The cell as a report.csv row (:data:`CSV_HEADER`)."""
        return [
            self.table,
            self.row,
            self.action,
            str(self.ms),
            _number(self.ours, 4),
            _number(self.std, 4),
            str(self.runs),
            _number(self.paper, 2),
            _number(self.diff, 4),
        ]


#: report.csv's columns: one row per :class:`Comparison`.
CSV_HEADER = ["table", "row", "action", "ms", "ours", "ours_std", "runs", "paper", "diff"]


def _number(value: float | None, digits: int) -> str:
    return "" if value is None else f"{value:.{digits}f}"
