"""The paper's budget as a picture: a row trained for 100,000 steps against its seeds
trained for the record's 10,000 and against the paper.

The record trains a tenth of the paper's steps. Where a row was also trained for the
paper's full budget, the question is whether its error walks towards the paper's as the
steps go on, and whether it leaves the band the 10,000-step seeds span. Each panel
(walking; the average over the row's actions) draws, per horizon, the long run's
in-training error against the step, the seeds' mean ± 2 std up to their last step, and
the paper's cell as a dashed line. The curves are each run's ``validation.csv``: the
official windows, scored as the run trained.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

from matplotlib.figure import Figure

from motionlab.data.h36m import ACTIONS
from motionlab.evaluation.results import counts_for
from motionlab.evaluation.schema import Results
from motionlab.evaluation.validation_file import FILE, curves
from motionlab.reference import published
from motionlab.reporting.entries import RECORD_STEPS, entry_key
from motionlab.reporting.figures import save_figure
from motionlab.run_names import short, steps_label

#: The horizons drawn (the opening table's).
BUDGET_MS = (80, 400)
#: The paper's budget.
PAPER_STEPS = 100_000
#: The width the figure gives its legend, beside the panels' 4.2 in each.
LEGEND_INCHES = 2.9

#: The key of the average over a run's actions, beside the actions' own.
AVERAGE = "average"
#: ms -> step -> error
Curve = dict[int, dict[int, float]]


@dataclass(frozen=True)
class BudgetPanel:
    """One view (an action, or the average over the row's actions) of a row at both
    budgets."""

    title: str
    precisions: tuple[str, str]  # the long run's and the seeds', short ("fp32", "bf16")
    long: Curve  # the 100,000-step run
    seeds: list[Curve]  # the 10,000-step runs, one curve per seed
    paper: dict[int, float]  # ms -> the paper's cell (averaged over the same actions)


def _curves(results: Results) -> dict[str, Curve]:
    """Action -> curve of one run's ``validation.csv`` for the actions the run counts for
    and, where there are several, "average" over them at the steps each was scored at;
    {} without a file."""
    path = results.file.with_name(FILE) if results.file is not None else None
    if path is None or not path.is_file():
        return {}
    by_action = {
        a: {ms: dict(c.get(ms, {})) for ms in BUDGET_MS}
        for a, c in sorted(curves(path, "euler").items(), key=lambda item: ACTIONS.index(item[0]))
        if counts_for(results, a)
    }
    if len(by_action) > 1:
        by_action[AVERAGE] = {
            ms: {
                s: statistics.fmean(c[ms][s] for c in by_action.values())
                for s in set.intersection(*(set(c[ms]) for c in by_action.values()))
            }
            for ms in BUDGET_MS
        }
    return by_action


def _views(actions: list[str]) -> list[tuple[str, str, list[str]]]:
    """(view, title, the actions the paper's cell is averaged over): a single action's run
    its action; else walking, where it is one of them, and the average."""
    if len(actions) == 1:
        return [(actions[0], actions[0], actions)]
    walking = [("walking", "walking", ["walking"])] if "walking" in actions else []
    return [*walking, (AVERAGE, f"average over {len(actions)} actions", actions)]


def budget_panels(runs: list[Results]) -> list[BudgetPanel]:
    """The panels of every paper row with a run of :data:`PAPER_STEPS` steps and runs of
    the record's :data:`RECORD_STEPS`, all with a ``validation.csv``; of the 10,000-step
    entries (one per precision) the one with the most runs. A view's seeds are the runs
    that count for it: a single-action row's runs of other actions are other models."""
    entries: dict[tuple[str, int, str], list[Results]] = defaultdict(list)
    for results in runs:
        entries[entry_key(results)].append(results)
    paper = published()
    panels = []
    for (row, steps, precision), (long, *_) in sorted(entries.items()):
        if steps != PAPER_STEPS:
            continue
        record = [
            ([c for r in group if (c := _curves(r))], seeds_precision)
            for (other, budget, seeds_precision), group in entries.items()
            if other == row and budget == RECORD_STEPS
        ]
        seeds, seeds_precision = max(record, key=lambda r: len(r[0]), default=([], ""))
        long_curves = _curves(long)
        if not long_curves or not seeds:
            continue
        for view, title, averaged in _views([a for a in long_curves if a != AVERAGE]):
            cells = {ms: [paper.get((row, a), {}).get(ms) for a in averaged] for ms in BUDGET_MS}
            panels.append(
                BudgetPanel(
                    title=f"{row}: {title}",
                    precisions=(short(precision), short(seeds_precision)),
                    long=long_curves[view],
                    seeds=[s[view] for s in seeds if view in s],
                    paper={
                        ms: statistics.fmean(v for v in c if v is not None)
                        for ms, c in cells.items()
                        if None not in c
                    },
                )
            )
    return panels


def seed_band(seeds: list[Curve], ms: int) -> tuple[list[int], list[float], list[float]]:
    """Steps every seed was scored at, and the seeds' mean - 2 std and mean + 2 std there
    (the band is the mean alone for one seed)."""
    steps = sorted(set.intersection(*(set(s.get(ms, {})) for s in seeds))) if seeds else []
    low, high = [], []
    for step in steps:
        values = [s[ms][step] for s in seeds]
        mean = statistics.fmean(values)
        std = statistics.stdev(values) if len(values) > 1 else 0.0
        low.append(mean - 2 * std)
        high.append(mean + 2 * std)
    return steps, low, high


def budget_figure(panels: list[BudgetPanel]) -> Figure | None:
    """The panels side by side (None without any): per horizon the long run solid, the
    seeds' band shaded, the paper dashed; the step axis logarithmic, so that the record's
    10,000 steps and the paper's 100,000 both have room."""
    if not panels:
        return None
    figure = Figure(figsize=(4.2 * len(panels) + LEGEND_INCHES, 3.4), layout="constrained")
    axes = figure.subplots(1, len(panels), squeeze=False)[0]
    for axis, panel in zip(axes, panels, strict=True):
        for k, ms in enumerate(BUDGET_MS):
            colour = f"C{k}"
            steps = sorted(panel.long.get(ms, {}))
            axis.plot(
                steps,
                [panel.long[ms][s] for s in steps],
                color=colour,
                label=f"{ms} ms, {steps_label(PAPER_STEPS)} steps ({panel.precisions[0]})",
            )
            band_steps, low, high = seed_band(panel.seeds, ms)
            seeds = f"{len(panel.seeds)} seed{'s' * (len(panel.seeds) > 1)}"
            if band_steps:
                axis.fill_between(
                    band_steps,
                    low,
                    high,
                    color=colour,
                    alpha=0.25,
                    label=f"{ms} ms, {steps_label(RECORD_STEPS)} steps ({panel.precisions[1]}): "
                    f"{seeds}, mean ± 2 std",
                )
            if ms in panel.paper:
                axis.axhline(panel.paper[ms], color=colour, linestyle="--", label=f"{ms} ms, paper")
        axis.set_xscale("log")
        axis.set_title(panel.title, fontsize=9)
        axis.set_xlabel("training step")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel("Euler-angle error (srnn8)")
    # "outside": the layout gives the legend the width it needs, beside the last panel.
    figure.legend(*axes[-1].get_legend_handles_labels(), fontsize=7, loc="outside right center")
    return figure


def plot_budget(panels: list[BudgetPanel], path: str | Path) -> Path | None:
    """:func:`budget_figure` written to ``path``; None, and no file, without panels."""
    return save_figure(budget_figure(panels), Path(path))
