"""The report from finished runs: the paper's tables, every row and action with our number
(mean +- std over seeds), the published one and the difference (:mod:`.cells`), the
evidence that comes with each far cell (:mod:`.far_cells`), the in-training curves, the
protocol sections and the leaderboard, as markdown and CSV.

Several seeds of a row give mean +- std; a row or action that was not run (or could not be
evaluated) shows as missing, never dropped.
"""

from __future__ import annotations

import csv
import logging
import os
import statistics
from collections import defaultdict
from pathlib import Path

from motionlab.data.h36m import ACTIONS
from motionlab.evaluation.intervals import Bootstrap
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.results import paper_row
from motionlab.evaluation.schema import Results, ResultsError, read_results
from motionlab.reference import PAPER_MS, published, table_layout
from motionlab.reporting.across_protocols import plot_protocol_averages, protocol_sections
from motionlab.reporting.board import board_of, leaderboard_only
from motionlab.reporting.budget_figure import budget_panels, plot_budget
from motionlab.reporting.cells import (
    CSV_HEADER,
    MISSING,
    Cell,
    Comparison,
    average_cell,
    cell_text,
    gather,
    published_average,
    signed_difference,
)
from motionlab.reporting.entries import labelled
from motionlab.reporting.far_cells import budget_section, differences_section
from motionlab.reporting.figures import plot_error_curves, plot_training_curves
from motionlab.reporting.frame_figure import plot_frames
from motionlab.reporting.leaderboard import leaderboard_section
from motionlab.reporting.leaderboard_figure import plot_leaderboard
from motionlab.reporting.markdown import markdown_table
from motionlab.reporting.selection_figure import plot_selection
from motionlab.reporting.summary import data_of, precision_section, summary_section
from motionlab.reporting.training_curves import (
    SHOWN_METRICS,
    curves_section,
    row_curves,
)

log = logging.getLogger(__name__)

FIGURE_ACTIONS = ("walking", "eating", "smoking", "discussion")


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
        "" if results.step is None else str(results.trained_steps),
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
                    diffs.append(
                        MISSING if mine is None or pub is None else signed_difference(mine - pub)
                    )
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
                shown.append(
                    [label, *(cell_text(ours, m) for m in PAPER_MS), *published_cells, *diffs]
                )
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
    protocols.png (every protocol with intervals), for those with a 3D error
    leaderboard.png and frames.png, for runs that held S11 out selection.png, and for a
    row trained at both budgets budget.png; a ``notes.md`` in ``folder`` is included as
    the report's prose."""
    found = runs = find_results(folder)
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
    board = board_of(everything, bootstrap or Bootstrap())
    board_figure = plot_leaderboard(board, out / "leaderboard.png") if board else None
    written += [board_figure] if board_figure else []
    frames = plot_frames(board, out / "frames.png") if board else None
    written += [frames] if frames else []
    selection = plot_selection(everything, out / "selection.png")
    written += [selection] if selection else []
    budget = plot_budget(budget_panels(found), out / "budget.png")
    written += [budget] if budget else []

    extra = [
        *differences_section(runs, compared),
        *budget_section(compared, base, runs),
        *(
            [
                f"![The paper's budget, by training step]({link(budget)})",
                "",
            ]
            if budget
            else []
        ),
        *precision_section(runs, base),
        *([notes.read_text().rstrip(), ""] if notes.is_file() else []),
        f"![Error vs time, Figure 3's actions]({link(figure)})",
        "",
        *protocol_lines,
        *([f"![Error vs time per protocol]({link(bands)})", ""] if bands else []),
        *leaderboard_section(board, link(board_figure) if board_figure else None),
        *([f"![Each run's error at every predicted frame]({link(frames)})", ""] if frames else []),
        *(
            [f"![How each run that held S11 out chose its checkpoint]({link(selection)})", ""]
            if selection
            else []
        ),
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
