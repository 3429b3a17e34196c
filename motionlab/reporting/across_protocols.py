"""The report's protocol sections: every protocol's tables with bootstrap intervals, and
whether the ranking of the rows holds from one protocol to the next.

Read from each run's per-window errors, which a results file lists per protocol
(:class:`motionlab.evaluation.schema.ProtocolScores`).
"""

from __future__ import annotations

import logging
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from motionlab.data.window_draws import PROTOCOLS
from motionlab.evaluation.intervals import (
    Bootstrap,
    Seeded,
    mean_interval,
    paired_seeds_average_interval,
    seeds_average_interval,
    seeds_interval,
)
from motionlab.evaluation.metrics import METRIC_REGISTRY
from motionlab.evaluation.results import counts_for, paper_row
from motionlab.evaluation.schema import Results
from motionlab.reporting.cells import MISSING
from motionlab.reporting.field3d import METRIC as FIELD_METRIC
from motionlab.reporting.field3d import field_section
from motionlab.reporting.figures import finish_time_panels, save_figure
from motionlab.reporting.markdown import markdown_table

log = logging.getLogger(__name__)

#: The horizon the ranking is read at (the paper's longest).
RANKING_MS = 400


@dataclass
class ProtocolCell:
    """One (protocol, row, action): each seed's per-window errors at ``ms``."""

    action: str
    ms: list[int]
    per_seed: list[np.ndarray] = field(default_factory=list)  # (windows, len(ms)) each
    seeds: list[int | None] = field(default_factory=list)  # which seed each is

    def mean(self) -> np.ndarray:
        return np.mean([e.mean(axis=0) for e in self.per_seed], axis=0)

    def interval(self, bootstrap: Bootstrap) -> np.ndarray:
        """One seed: the interval its results file holds (the same resamples)."""
        if len(self.per_seed) == 1:
            return mean_interval(self.per_seed[0], bootstrap, name=self.action)
        return seeds_interval(self.per_seed, bootstrap, self.action)

    def windows(self) -> np.ndarray:
        """Per-window errors averaged over seeds (the windows are the same for every seed)."""
        return np.mean(self.per_seed, axis=0)

    def seeded(self) -> Seeded:
        """Each seed's per-window errors, (seeds, windows, len(ms)), in seed order."""
        order = sorted(range(len(self.per_seed)), key=lambda k: _seed_key(self.seeds[k]))
        return Seeded(
            np.stack([self.per_seed[k] for k in order]), tuple(self.seeds[k] for k in order)
        )


def _seed_key(seed: int | None) -> tuple[bool, int]:
    return (seed is None, seed or 0)


def per_window_views(results: Results) -> dict[str, dict[str, dict[str, np.ndarray]]]:
    """{protocol: {metric: {action: (windows, ms)}}} of one results file, for the protocols
    and metrics it kept per-window errors of."""
    views: dict[str, dict[str, dict[str, np.ndarray]]] = {}
    for name, scores in results.protocols.items():
        metrics = {
            m: errors for m in METRIC_REGISTRY if (errors := scores.window_errors(m)) is not None
        }
        if metrics:
            views[name] = metrics
    return views


def gather_protocols(runs: Sequence[Results]) -> dict[tuple[str, str, str, str], ProtocolCell]:
    """{(protocol, metric, row, action): cell} over every run that kept per-window errors;
    a single-action run counts only for its own action."""
    cells: dict[tuple[str, str, str, str], ProtocolCell] = {}
    for results in runs:
        ms = list(results.ms)
        row = paper_row(results)
        for protocol, metrics in per_window_views(results).items():
            for metric, actions in metrics.items():
                for action, errors in actions.items():
                    if not counts_for(results, action):
                        continue
                    key = (protocol, metric, row, action)
                    cell = cells.setdefault(key, ProtocolCell(action, ms))
                    if cell.per_seed and (cell.ms, cell.per_seed[0].shape) != (ms, errors.shape):
                        log.warning(  # another horizon or stride: not the same windows
                            "%s: %s %s %s was scored on other windows than the runs before "
                            "it; left out of the protocol tables",
                            results.file or "a run",
                            protocol,
                            row,
                            action,
                        )
                        continue
                    cell.per_seed.append(errors)
                    cell.seeds.append(results.seed)
    return cells


def _fmt(mean: float, bounds: np.ndarray, digits: int) -> str:
    return f"{mean:.{digits}f} [{bounds[0]:.{digits}f}, {bounds[1]:.{digits}f}]"


def averages(
    cells: dict[tuple[str, str, str, str], ProtocolCell], bootstrap: Bootstrap
) -> dict[tuple[str, str, str], tuple[list[int], np.ndarray, np.ndarray, int]]:
    """{(protocol, metric, row): (ms, mean, interval, actions)} over the actions each row
    has; the interval resamples windows within each action and, for a row of several
    seeds, the seeds (:func:`~motionlab.evaluation.intervals.seed_draws`)."""
    grouped: dict[tuple[str, str, str], list[ProtocolCell]] = defaultdict(list)
    for (protocol, metric, row, _action), cell in sorted(cells.items()):
        grouped[(protocol, metric, row)].append(cell)
    out = {}
    for key, group in grouped.items():
        mean = np.mean([c.mean() for c in group], axis=0)
        bounds = seeds_average_interval({c.action: c.seeded() for c in group}, bootstrap)
        out[key] = (group[0].ms, mean, bounds, frozenset(c.action for c in group))
    return out


def protocol_sections(
    runs: Sequence[Results], bootstrap: Bootstrap
) -> tuple[list[str], list[list[str]], dict]:
    """Markdown lines, CSV rows (protocol, metric, row, action, ms, mean, low, high) and the
    averages (for the figure) of every protocol present in ``runs``."""
    cells = gather_protocols(runs)
    if not cells:
        return [], [], {}
    average = averages(cells, bootstrap)
    protocols = sorted({p for p, *_ in cells}, key=_protocol_order)
    lines = [
        "## Protocols, with 95% intervals",
        "",
        f"Each cell: mean [95% interval]; {bootstrap.describe()['method']}, "
        f"{bootstrap.resamples} resamples, seed {bootstrap.seed}; several seeds: seeds "
        "and windows resampled together; averages: windows resampled within each action, "
        "and several seeds drawn as whole models, the same seeds in every action.",
        "",
    ]
    csv_rows = [["protocol", "metric", "row", "action", "ms", "mean", "low", "high", "runs"]]
    for protocol in protocols:
        for metric, shown in METRIC_REGISTRY.items():
            keys = sorted(k for k in cells if k[0] == protocol and k[1] == metric)
            if not keys or metric == FIELD_METRIC:  # per action in its own section
                continue
            ms = cells[keys[0]].ms
            actions = sorted({k[3] for k in keys})
            rows = sorted({k[2] for k in keys})
            digits = shown.digits
            unit = shown.title if metric == "euler" else f"{shown.title}, average"
            lines += [f"### {protocol}: {unit}", ""]
            header = ["row", "action", *(f"{m} ms" for m in ms)]
            shown_rows = []
            # per action for the paper's metric; the 3D error's average only
            for action in [*actions, "average"] if metric == "euler" else ["average"]:
                for row in rows:
                    if action == "average":
                        if (protocol, metric, row) not in average:
                            continue
                        _, mean, bounds, covered = average[(protocol, metric, row)]
                        label, runs_count = f"average ({len(covered)})", ""
                    else:
                        cell = cells.get((protocol, metric, row, action))
                        if cell is None:
                            continue
                        mean, bounds = cell.mean(), cell.interval(bootstrap)
                        label, runs_count = action, str(len(cell.per_seed))
                    shown = [_fmt(mean[i], bounds[:, i], digits) for i in range(len(ms))]
                    shown_rows.append([row, label, *shown])
                    for i, m in enumerate(ms):
                        csv_rows.append(
                            [protocol, metric, row, label, str(m)]
                            + [f"{mean[i]:.4f}", f"{bounds[0, i]:.4f}", f"{bounds[1, i]:.4f}"]
                            + [runs_count]
                        )
            without = _rows_without_angles(cells, protocol) if metric == "euler" else []
            shown_rows += [[row, "average", *(MISSING for _ in ms)] for row in without]
            lines += [*markdown_table(header, shown_rows), ""]
            if without:
                no_angles = f"{MISSING}: a model in 3D positions; it has no Euler angles to score."
                lines += [no_angles, ""]
    field_lines, field_rows = field_section(cells, average, protocols, bootstrap)
    lines += field_lines
    csv_rows += field_rows
    lines += ranking_section(average, cells, bootstrap, protocols)
    lines += ranking_section(average, cells, bootstrap, protocols, FIELD_METRIC)
    return lines, csv_rows, average


def _rows_without_angles(cells: dict, protocol: str) -> list[str]:
    """The rows scored under ``protocol`` in 3D but not in Euler angles."""
    rows_of = {m: {k[2] for k in cells if k[:2] == (protocol, m)} for m in METRIC_REGISTRY}
    return sorted(rows_of[FIELD_METRIC] - rows_of["euler"])


def paired_average(
    cells: dict, protocol: str, metric: str, rows: tuple[str, str], actions: frozenset[str],
    bootstrap: Bootstrap,
) -> tuple[np.ndarray, np.ndarray] | None:  # fmt: skip
    """The average over ``actions`` of ``rows[1]`` minus ``rows[0]``, window by window, and
    its interval with each action's windows resampled together for both rows and their
    seeds drawn by :func:`~motionlab.evaluation.intervals.seed_draws` (alike for rows of
    the same seeds): (ms,), (2, ms); None where an action's windows or horizons differ
    between them."""
    group = {row: [cells[(protocol, metric, row, a)] for a in sorted(actions)] for row in rows}
    for a, b in zip(*group.values(), strict=True):
        if a.ms != b.ms or a.per_seed[0].shape != b.per_seed[0].shape:
            return None
    first, second = ({c.action: c.seeded() for c in group[row]} for row in rows)
    mean = np.mean([c.mean() for c in group[rows[1]]], axis=0) - np.mean(
        [c.mean() for c in group[rows[0]]], axis=0
    )
    return mean, paired_seeds_average_interval(first, second, bootstrap)


def ranking_section(
    average: dict, cells: dict, bootstrap: Bootstrap, protocols: Sequence[str],
    metric: str = "euler",
) -> list[str]:  # fmt: skip
    """The rows ordered by their average ``metric`` at ``RANKING_MS`` under each protocol,
    and whether the order holds. Neighbours whose intervals overlap get their paired
    difference: both scored the same windows, so what makes a window hard for both cancels,
    and the order can be resolved where the two intervals alone cannot."""
    title = "Euler error" if metric == "euler" else METRIC_REGISTRY[metric].title
    digits = 3 if metric == "euler" else 1
    if not any(m == metric for _, m, _ in average):
        return []
    lines = [
        f"## Does the ranking hold? (average {title} at {RANKING_MS} ms)",
        "",
        "Ranked: the rows whose averages are over the same, largest set of actions.",
        "",
    ]
    orders = {}
    for protocol in protocols:
        entries = []
        for (p, scored, row), (ms, mean, bounds, covered) in average.items():
            if p == protocol and scored == metric and RANKING_MS in ms:
                i = ms.index(RANKING_MS)
                entries.append((mean[i], row, bounds[:, i], covered, i))
        if not entries:
            continue
        largest = max((e[3] for e in entries), key=lambda c: (len(c), sorted(c)))
        most = len(largest)
        left_out = sorted(e[1] for e in entries if e[3] != largest)
        entries = [e for e in entries if e[3] == largest]
        entries.sort(key=lambda e: (e[0], e[1]))
        orders[protocol] = [row for _, row, *_ in entries]
        ranked = " < ".join(
            f"{row} {m:.{digits}f} [{b[0]:.{digits}f}, {b[1]:.{digits}f}]"
            for m, row, b, *_ in entries
        )
        overlapping = []
        for a, b in zip(entries, entries[1:], strict=False):
            if a[2][1] < b[2][0]:
                continue
            paired = paired_average(cells, protocol, metric, (a[1], b[1]), largest, bootstrap)
            if paired is None:
                overlapping.append(f"{a[1]} / {b[1]} (not paired: other windows or horizons)")
                continue
            i = a[4]  # the same horizons for both: paired_average checks
            mean, low, high = paired[0][i], *paired[1][:, i]
            verdict = "the order holds" if low > 0 else "not resolved"
            overlapping.append(
                f"{a[1]} / {b[1]}: paired {mean:+.{digits}f} [{low:+.{digits}f}, "
                f"{high:+.{digits}f}], {verdict}"
            )
        lines.append(f"- **{protocol}** ({most} actions): {ranked}")
        if left_out:
            lines.append(f"  - over other actions, not ranked: {', '.join(left_out)}")
        lines.append(
            "  - neighbours whose intervals overlap: "
            + ("; ".join(overlapping) if overlapping else "none")
        )
    if len(orders) > 1:
        reference, *others = list(orders)
        for other in others:
            common = [r for r in orders[reference] if r in orders[other]]
            theirs = [r for r in orders[other] if r in common]
            verdict = (
                "the same order" if common == theirs else "a different order: " + " < ".join(theirs)
            )
            lines.append(f"- {other} against {reference}: {verdict}")
    return [*lines, ""]


def _protocol_order(name: str) -> tuple[int, str]:
    return (PROTOCOLS.index(name) if name in PROTOCOLS else len(PROTOCOLS), name)


def plot_protocol_averages(average: dict, path: Path) -> Path | None:
    """:func:`protocol_figure` written to ``path``; None, and no file, without Euler rows."""
    return save_figure(protocol_figure(average), path)


def protocol_figure(average: dict) -> Figure | None:
    """Average Euler error vs time, one panel per protocol, interval bands per row."""
    protocols = sorted({p for p, m, _ in average if m == "euler"}, key=_protocol_order)
    if not protocols:
        return None
    rows = sorted({r for p, m, r in average if m == "euler"})
    palette = colormaps["tab20" if len(rows) > 10 else "tab10"]
    figure = Figure(figsize=(4.2 * len(protocols) + 2.4, 3.6))  # the legend's 2.4 in
    axes = figure.subplots(1, len(protocols), sharey=True, squeeze=False)
    for axis, protocol in zip(axes[0], protocols, strict=True):
        for k, row in enumerate(rows):
            if (protocol, "euler", row) not in average:
                continue
            ms, mean, bounds, _ = average[(protocol, "euler", row)]
            colour = palette(k % palette.N)
            axis.plot(ms, mean, marker="o", markersize=3, label=row, color=colour)
            axis.fill_between(ms, bounds[0], bounds[1], color=colour, alpha=0.18, linewidth=0)
    finish_time_panels(
        figure,
        axes[0],
        protocols,
        "average Euler-angle error",
        "Error vs time per protocol (bands: 95% intervals)",
        legend_size=7,
    )
    return figure
