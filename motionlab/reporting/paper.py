"""The paper's tables from finished runs: every row and action with our number (mean +-
std over seeds), the published one and the difference, the evidence that comes with each
far cell, the in-training curves and the protocol sections, as markdown and CSV.

Several seeds of a row give mean +- std; a row or action that was not run (or could not be
evaluated) shows as missing, never dropped.
"""

from __future__ import annotations

import csv
import logging
import os
import statistics
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from motionlab.data.h36m import ACTIONS, TEST_SUBJECT
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results, ResultsError, read_results
from motionlab.precision_names import short as short_precision
from motionlab.reference import PAPER_MS, published, table_layout
from motionlab.reporting.across_protocols import plot_protocol_averages, protocol_sections
from motionlab.reporting.entries import entry_key, labelled
from motionlab.reporting.figures import plot_error_curves, plot_training_curves
from motionlab.reporting.leaderboard import leaderboard_only, leaderboard_section
from motionlab.reporting.markdown import markdown_table
from motionlab.reporting.summary import data_of, precision_section, summary_section
from motionlab.reporting.training_curves import (
    SHOWN_METRICS,
    curves_section,
    late_swing,
    row_curves,
)

log = logging.getLogger(__name__)

FIGURE_ACTIONS = ("walking", "eating", "smoking", "discussion")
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


def find_results(folder: Path) -> list[Results]:
    """Every readable results.json below ``folder``. An unreadable one is skipped with a
    warning beside readable ones; with none readable, the first is the error (a report of
    nothing would hide it)."""
    found: list[Results] = []
    broken: list[ResultsError] = []
    for file in sorted(folder.rglob("results.json")):
        try:
            found.append(read_results(file))
        except ResultsError as err:
            broken.append(err)
    if broken and not found:
        others = f" (and {len(broken) - 1} more results.json like it)" if len(broken) > 1 else ""
        raise ResultsError(f"{broken[0]}{others}")
    for err in broken:
        log.warning("skipping %s", err)
    return found


def job_of(results: Results, folder: Path) -> str:
    """The run's folder below ``folder`` (its job's name in a sweep); "." for ``folder``."""
    if results.file is None:
        return ""
    parent = results.file.parent
    return str(parent.relative_to(folder)) if parent != folder else "."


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


def _signed(difference: float) -> str:
    """+0.05 / -0.05; a difference that rounds to zero shows as +0.00, never -0.00."""
    return f"{round(difference, 2) or 0.0:+.2f}"


def _fmt(cell: Cell | None, ms: int) -> str:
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


#: Differences from a published cell larger than this are listed with their likely causes.
NOTABLE = 0.05
PAPER_STEPS = 100_000
#: Rows whose models were trained for another length: the prior-work rows, 15,000
#: iterations in the S-RNN authors' code (``conf/experiment/erd.yaml`` etc.).
AUTHORS_STEPS = {"ERD": 15_000, "LSTM-3LR": 15_000, "SRNN": 15_000}


@dataclass
class Evidence:
    """What the runs themselves show about a cell far from the paper."""

    #: row -> the step counts its trained runs stopped at
    steps: dict[str, set[int]]
    #: (row, action) -> most training recordings absent from a run that counts there
    absent_training: dict[tuple[str, str], int]
    #: (action, ms) -> our zero-velocity minus the paper's
    zero_velocity_off: dict[tuple[str, str], float]
    #: (row, action, ms) -> lowest and highest in-training error over the second half
    swing: dict[tuple[str, str, int], tuple[float, float, int]]

    @classmethod
    def of(cls, runs: list[Results], compared: list[Comparison]) -> Evidence:
        steps: dict[str, set[int]] = defaultdict(set)
        absent_training: dict[tuple[str, str], int] = {}
        for results in runs:
            if not results.step:  # a baseline: no training to fall short
                continue
            row = paper_row(results)
            steps[row].add(results.step)
            missing = results.missing_recordings or []
            absent = [r for r in missing if f"S{TEST_SUBJECT}/" not in r]
            if not absent:
                continue
            counted = [a for a in results.first.actions_of("euler") or {} if counts_for(results, a)]
            for action in [*counted, "average"]:
                key = (row, action)
                absent_training[key] = max(absent_training.get(key, 0), len(absent))
        return cls(steps, absent_training, _zero_velocity_differences(compared), late_swing(runs))

    def causes(
        self, table: str, row: str, action: str, cells: list[tuple[int, float, float]]
    ) -> list[str]:
        """The causes for one (table, row, action)'s far cells, each ``(ms, diff, paper)``."""
        causes = []
        full = AUTHORS_STEPS.get(row, PAPER_STEPS)
        short = sorted(s for s in self.steps.get(row, ()) if s < full)
        if short:
            whose = "its authors'" if row in AUTHORS_STEPS else "the paper's"
            causes.append(f"trained {', '.join(map(str, short))} of {whose} {full} steps")
        if absent := self.absent_training.get((row, action)):
            causes.append(
                f"trained without {absent} absent training recording{'s' * (absent != 1)}"
            )
        if row == "Zero-velocity":
            if table == "Table 2":
                causes.append(
                    "the paper's Table 2 zero-velocity row is not the protocol's output: it "
                    "needs no training, and the same code reproduces Table 1's exactly"
                )
        elif same_way := [
            f"{ms} ms {zero:+.2f}"
            for ms, diff, _ in cells
            if (zero := self.zero_velocity_off.get((action, ms))) is not None
            and abs(zero) > NOTABLE
            and (zero > 0) == (diff > 0)
        ]:
            causes.append(
                "the paper's own zero-velocity cell is off the same way: " + ", ".join(same_way)
            )
        crossed = []
        for ms, _, paper in cells:
            swing = self.swing.get((row, action, ms))
            if swing is not None and swing[0] <= paper <= swing[1]:
                crossed.append((ms, *swing))
        if crossed:
            causes.append(
                f"the paper's cell is inside this run's own swing from step {crossed[0][3]} "
                "on: " + ", ".join(f"{ms} ms {lo:.2f}–{hi:.2f}" for ms, lo, hi, _ in crossed)
            )
        return causes


def differences_section(runs: list[Results], compared: list[Comparison]) -> list[str]:
    """Every cell further than ``NOTABLE`` from the paper, with what the runs show about
    it (:class:`Evidence`): fewer steps than the paper's, absent training recordings, the
    paper's own zero-velocity cell off the same way, the paper's value crossed during
    training; then Table 2's cells split by the zero-velocity test."""
    far: dict[tuple[str, str, str], list[tuple[int, float, float]]] = defaultdict(list)
    spreads: dict[tuple[str, str, str, int], float] = {}
    for c in compared:
        if c.diff is not None and c.paper is not None and abs(c.diff) > NOTABLE:
            far[(c.table, c.row, c.action)].append((c.ms, c.diff, c.paper))
            if c.std is not None:
                spreads[(c.table, c.row, c.action, c.ms)] = c.std
    lines = [f"## Cells more than {NOTABLE} from the paper", ""]
    if not far:
        return [*lines, "None.", ""]
    evidence = Evidence.of(runs, compared)
    for (table, row, action), cells in far.items():
        reason = "; ".join(evidence.causes(table, row, action, cells)) or "no cause the runs show"
        shown = ", ".join(
            f"{ms} ms {diff:+.2f}" + _against_spread(diff, spreads.get((table, row, action, ms)))
            for ms, diff, _ in cells
        )
        lines.append(f"- {table}, {row}, {action}: {shown} ({reason})")
    return [
        *lines,
        "",
        *_against_seeds(far, spreads),
        *_zero_velocity_agreement(compared, evidence.zero_velocity_off),
    ]


def _against_seeds(
    far: dict[tuple[str, str, str], list[tuple[int, float, float]]],
    spreads: dict[tuple[str, str, str, int], float],
) -> list[str]:
    """How many far cells of entries with several seeds lie within two seed standard
    deviations of the paper (seed noise could explain them) and which; the others are
    further from the paper than the seeds spread."""
    seeded = [
        (table, row, action, ms, diff)
        for (table, row, action), cells in far.items()
        for ms, diff, _ in cells
        if (table, row, action, ms) in spreads
    ]
    if not seeded:
        return []
    within = [
        f"{table} {row} {action} {ms} ms"
        for table, row, action, ms, diff in seeded
        if abs(diff) <= 2 * spreads[(table, row, action, ms)]
    ]
    return [
        f"Of the {len(seeded)} far cells of entries with several seeds, {len(within)} lie "
        "within two seed standard deviations of the paper, where the seeds' own spread "
        f"could explain them: {', '.join(within) or 'none'}; the other "
        f"{len(seeded) - len(within)} are further from the paper than the seeds spread.",
        "",
    ]


#: Said where a row's two budgets were trained in different precisions.
_PRECISIONS_DIFFER = (
    ' The precisions differ; what a change of precision alone moves is in "One seed in both'
    ' precisions".'
)


def budget_section(
    compared: list[Comparison], base: dict[str, str], runs: list[Results]
) -> list[str]:
    """For each row trained both at the record's 10,000 steps and at the paper's 100,000:
    which of its cells moved towards the paper's with the longer budget and which did not,
    the test of "the budget" as the cause of a far cell. Each side names its precision
    (the two may differ: precision follows the machine a run was trained on)."""
    diffs = {(c.table, c.row, c.action, c.ms): c.diff for c in compared if c.diff is not None}
    precision = {paper_row(r): entry_key(r)[2] for r in runs}
    lines = []
    for entry, row in sorted(base.items()):
        if entry == row or "[100k steps" not in entry:
            continue
        towards, away = [], []
        for (table, name, action, ms), long in diffs.items():
            short = diffs.get((table, row, action, ms))
            if name != entry or short is None or action == "average":
                continue
            cell = f"{action} {ms} ms {short:+.2f} -> {long:+.2f}"
            (towards if abs(long) < abs(short) else away).append(cell)
        if towards or away:
            short_in, long_in = short_precision(precision[row]), short_precision(precision[entry])
            lines += [
                f"- {row}, 10,000 steps ({short_in}) -> 100,000 ({long_in}): {len(towards)} "
                f"cell{'' if len(towards) == 1 else 's'} moved towards the paper "
                f"({', '.join(towards) or 'none'}); "
                f"{len(away)} did not ({', '.join(away) or 'none'})."
                + ("" if short_in == long_in else _PRECISIONS_DIFFER),
            ]
    if not lines:
        return []
    return ["## The paper's budget", "", "Ours - paper at each budget.", "", *lines, ""]


def _against_spread(difference: float, std: float | None) -> str:
    """How the difference compares with the seed spread, where several seeds give one."""
    if std is None:
        return ""
    if abs(difference) <= 2 * std:
        return f" (within 2 seed std {std:.2f})"
    if std < 0.005:  # two seeds that agree to the printed digits: no ratio worth printing
        return " (seed std below 0.01)"
    return f" ({abs(difference) / std:.0f}x the seed std {std:.2f})"


def _zero_velocity_agreement(
    compared: list[Comparison], zero_velocity_off: dict[tuple[str, int], float]
) -> list[str]:
    """How far Table 2's trained cells are from the paper, split by whether the paper's
    zero-velocity cell for the same action and horizon is the protocol's: the evidence
    for reading a far Table 2 cell as the paper's printing rather than our training."""
    split: dict[bool, list[float]] = {True: [], False: []}
    for c in compared:
        zero = zero_velocity_off.get((c.action, c.ms))
        trained = c.row != "Zero-velocity" and c.action != "average"
        if c.table == "Table 2" and trained and c.diff is not None and zero is not None:
            split[abs(zero) <= NOTABLE].append(abs(c.diff))
    if not split[True] or not split[False]:
        return []
    return [
        f"Table 2's trained cells, by whether the paper's zero-velocity cell for the same "
        f"action and horizon is within {NOTABLE} of what the protocol computes: where it "
        f"is, ours are a median {statistics.median(split[True]):.2f} from the paper's "
        f"({len(split[True])} cells); where it is not, "
        f"{statistics.median(split[False]):.2f} ({len(split[False])} cells).",
        "",
    ]


def _zero_velocity_differences(compared: list[Comparison]) -> dict[tuple[str, int], float]:
    """Our zero-velocity minus the paper's, by (action, ms). Zero-velocity needs no training,
    so where its printed cell is off, the paper scored that action and horizon otherwise
    than the protocol does, and its trained cells there may be off with it."""
    return {
        (c.action, c.ms): c.diff
        for c in compared
        if c.row == "Zero-velocity" and c.diff is not None
    }


def runs_section(runs: list[Results], folder: Path) -> list[str]:
    """How each run was made: job (below ``folder``), row, what it trained on and whether
    its data were complete, seed, steps, precision, device, commit, wall time."""
    header = [
        "job",
        "row",
        "trained on",
        "data",
        "seed",
        "steps",
        "precision",
        "device",
        "commit",
        "min",
    ]
    return ["## Runs", "", *markdown_table(header, (_run_cells(r, folder) for r in runs)), ""]


def _run_cells(results: Results, folder: Path) -> list[str]:
    made = results.provenance or {}
    commit = (made.get("commit") or "")[:7] + ("+dirty" if made.get("dirty") else "")
    trained_on = "all" if results.trained_on is None else results.trained_on
    return [
        job_of(results, folder),
        paper_row(results),
        trained_on if isinstance(trained_on, str) else ", ".join(trained_on),
        data_of(results),
        "" if results.seed is None else str(results.seed),
        "" if results.step is None else str(results.step),
        str(made.get("precision") or ""),
        str(made.get("device", "")),
        commit,
        f"{made['wall_s'] / 60:.1f}" if "wall_s" in made else "",
    ]


def _tables(
    cells: dict[tuple[str, str], Cell], runs: int, base: dict[str, str] | None = None
) -> tuple[str, list[Comparison]]:
    """Markdown and every compared cell from gathered cells (``runs``: how many results went in;
    ``base``: an entry's paper row, for an entry named after its steps and precision)."""
    paper, base = published(), base or {}
    our_rows = sorted({row for row, _ in cells})
    lines = [
        "# motionlab report",
        "",
        f"{runs} runs. Ours: mean Euler-angle error of the final checkpoint (mean ± std "
        "over seeds where several); paper: Martinez et al. 2017 as printed; "
        f"diff = ours - paper; {MISSING} = not run or not evaluable.",
        "",
    ]
    compared: list[Comparison] = []
    paper_rows = {r for rows, _ in table_layout().values() for r in rows}
    for table, (rows, actions) in table_layout().items():
        # rows of our own (a study, a researcher's model), in the tables they have numbers for
        own = [r for r in our_rows if r not in paper_rows]
        for action in actions:
            measured = [a for a in actions if a != "average"] if action == "average" else [action]
            extra = [r for r in own if any((r, a) in cells for a in measured)]
            entries = [
                entry for row in rows for entry in [row, *(r for r in extra if base.get(r) == row)]
            ]
            entries += [r for r in extra if base.get(r) not in rows]
            lines += [f"## {table} — {action}", ""]
            header = [
                "row",
                *(f"ours {m}" for m in PAPER_MS),
                *(f"paper {m}" for m in PAPER_MS),
                *(f"diff {m}" for m in PAPER_MS),
            ]
            shown = []
            for row in entries:
                if action == "average":
                    ours, have = average_cell(cells, row, ACTIONS)
                    label = f"{row} ({len(have)} of {len(ACTIONS)} actions)" if have else row
                    theirs = published_average(paper, base.get(row, row), have)
                else:
                    ours, label = cells.get((row, action)), row
                    theirs = paper.get((base.get(row, row), action))
                diffs = []
                for ms in PAPER_MS:
                    mine = ours.mean(ms) if ours is not None else None
                    pub = theirs[ms] if theirs else None
                    diffs.append(MISSING if mine is None or pub is None else _signed(mine - pub))
                    compared.append(
                        Comparison(
                            table,
                            row,
                            action,
                            ms,
                            mine,
                            None if ours is None else ours.std(ms),
                            0 if ours is None else ours.runs(ms),
                            pub,
                        )
                    )
                published_cells = [f"{theirs[ms]:.2f}" if theirs else MISSING for ms in PAPER_MS]
                shown.append([label, *(_fmt(ours, m) for m in PAPER_MS), *published_cells, *diffs])
            lines += [*markdown_table(header, shown), ""]
        if table == "Table 2":
            lines += [
                "Average: a row with numbers for fewer than all 15 actions is set beside "
                "the paper's cells averaged over the same actions, not its printed "
                "15-action average.",
                "",
                "The paper's Table 2 zero-velocity row is not what the official protocol "
                "computes (its greeting and phoning cells are identical); ours is the "
                "protocol's.",
                "",
            ]
    return "\n".join(lines), compared


def curves_by_row(cells: dict[tuple[str, str], Cell]) -> dict[str, dict[str, list[float]]]:
    """Mean per-frame curve over seeds for each (row, action), for the figure."""
    curves: dict[str, dict[str, list[float]]] = defaultdict(dict)
    for (row, action), cell in cells.items():
        if cell.curves:
            length = min(len(c) for c in cell.curves)
            curves[row][action] = [
                statistics.fmean(c[k] for c in cell.curves) for k in range(length)
            ]
    return curves


def _training_figure(metric: str) -> str:
    """The figure of the in-training curves in ``metric``: training.png for the paper's
    Euler angles, training_<metric>.png for another."""
    return "training.png" if metric == "euler" else f"training_{metric}.png"


def write_report(
    folder: Path,
    out: Path | None = None,
    markdown_path: Path | None = None,
    bootstrap: Bootstrap | None = None,
) -> list[Path]:
    """report.md (or ``markdown_path``), report.csv and figure3.png of every run below
    ``folder``, and for the runs that kept per-window errors protocols.csv and
    protocols.png (every protocol with intervals); a ``notes.md`` in ``folder`` is
    included as the report's prose."""
    runs = find_results(folder)
    if not runs:
        raise ResultsError(
            f"{folder}: no results.json below it; run an evaluation or a sweep first"
        )
    everything, base = labelled(runs)
    # a run's results under its other checkpoint rules, per-horizon models: the board's
    runs = [r for r in everything if not leaderboard_only(r)]
    out = out or folder
    out.mkdir(parents=True, exist_ok=True)
    markdown_path = markdown_path or out / "report.md"
    cells = gather(runs)
    markdown, compared = _tables(cells, len(runs), base)
    figure = plot_error_curves(
        curves_by_row(cells),
        FIGURE_ACTIONS,
        out / "figure3.png",
        title="Error vs time (Figure 3 layout)",
    )
    protocol_lines, protocol_rows, averages = protocol_sections(runs, bootstrap or Bootstrap())
    written = [markdown_path, out / "report.csv", figure]
    bands = plot_protocol_averages(averages, out / "protocols.png") if averages else None
    if protocol_rows:
        with (out / "protocols.csv").open("w", newline="") as handle:
            csv.writer(handle).writerows(protocol_rows)
        written.append(out / "protocols.csv")
    notes = folder / "notes.md"

    def link(path: Path) -> str:
        return Path(os.path.relpath(path, markdown_path.parent)).as_posix()

    training = {metric: row_curves(runs, metric) for metric in SHOWN_METRICS}
    training_figures = {
        metric: plot_training_curves(
            curves, out / _training_figure(metric), METRIC_REGISTRY[metric].title
        )
        for metric, curves in training.items()
        if curves
    }
    written += training_figures.values()

    extra = [
        *differences_section(runs, compared),
        *budget_section(compared, base, runs),
        *precision_section(runs, base),
        *([notes.read_text().rstrip(), ""] if notes.is_file() else []),
        f"![Error vs time, Figure 3's actions]({link(figure)})",
        "",
        *protocol_lines,
        *([f"![Error vs time per protocol]({link(bands)})", ""] if bands else []),
        *leaderboard_section(everything, bootstrap or Bootstrap()),
        *curves_section(training, {m: link(f) for m, f in training_figures.items()}),
        *runs_section(runs, folder),
    ]
    head, tables = markdown.split("\n## ", 1)
    markdown = "\n".join([head.rstrip("\n"), "", *summary_section(runs, base), "## " + tables])
    markdown = markdown.rstrip("\n") + "\n\n" + "\n".join(extra)
    print(markdown)
    markdown_path.write_text(markdown.rstrip("\n") + "\n")
    with (out / "report.csv").open("w", newline="") as handle:
        csv.writer(handle).writerows([CSV_HEADER, *(c.csv_row() for c in compared)])
    return [*written, *([bands] if bands else [])]
