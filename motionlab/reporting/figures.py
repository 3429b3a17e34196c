"""Figures: error-versus-time curves (the paper's Figure 3).

Drawn on :class:`matplotlib.figure.Figure` objects, not pyplot: writing a file needs no
backend, so importing this module leaves the user's matplotlib backend as it was.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib import colormaps
from matplotlib.figure import Figure

from motionlab.data.h36m import FRAME_MS


def save_figure(figure: Figure | None, path: Path) -> Path | None:
    """``figure`` written to ``path`` at 110 dpi without matplotlib's version stamp, so
    that the same record draws the same bytes; None, and no file, without a figure."""
    if figure is None:
        return None
    figure.savefig(path, dpi=110, metadata={"Software": None})
    return path


def finish_time_panels(
    figure: Figure,
    axes: Sequence[Any],
    titles: Sequence[str],
    ylabel: str,
    title: str,
    legend_size: float,
) -> None:
    """Panels of error against time side by side: each titled, one y label, and one legend
    beside the last panel naming the lines of every panel once, so a row drawn in some
    panels only is still named. The constrained layout gives the legend the width its
    labels need and the panels the rest of the figure."""
    for axis, name in zip(axes, titles, strict=True):
        axis.set_title(name)
        axis.set_xlabel("ms after the last observed frame")
        axis.grid(alpha=0.3)
    axes[0].set_ylabel(ylabel)
    legend: dict[str, Any] = {}
    for axis in axes:
        for handle, label in zip(*axis.get_legend_handles_labels(), strict=True):
            legend.setdefault(label, handle)
    figure.set_layout_engine("constrained")
    figure.legend(legend.values(), legend.keys(), fontsize=legend_size, loc="outside right center")
    figure.suptitle(title)


def plot_error_curves(
    curves: Mapping[str, Mapping[str, Sequence[float]]],
    actions: Sequence[str],
    path: str | Path,
    title: str = "Mean Euler-angle error",
) -> Path:
    """One panel per action, one line per row: ``curves[row][action]`` is per-frame error.

    Frame k of a forecast lies (k + 1) x 40 ms after the last observed frame.
    """
    figure = Figure(figsize=(4 * len(actions), 3.4))
    axes = figure.subplots(1, len(actions), sharey=True, squeeze=False)
    palette = colormaps["tab20" if len(curves) > 10 else "tab10"]
    colours = {row: palette(i % palette.N) for i, row in enumerate(curves)}  # same in every panel
    for axis, action in zip(axes[0], actions, strict=True):
        drawn = 0
        for row, per_action in curves.items():
            curve = per_action.get(action)
            if curve is None:
                continue
            ms = [(k + 1) * FRAME_MS for k in range(len(curve))]
            axis.plot(ms, curve, label=row, linewidth=1.6, color=colours[row])
            drawn += 1
        if not drawn:
            axis.text(
                0.5,
                0.5,
                "not evaluated",
                ha="center",
                va="center",
                transform=axis.transAxes,
                color="grey",
            )
        axis.set_title(action)
        axis.set_xlabel("milliseconds")
        axis.grid(alpha=0.3)
    axes[0][0].set_ylabel("error")
    handles, labels = axes[0][0].get_legend_handles_labels()
    for axis in axes[0][1:]:
        h, lab = axis.get_legend_handles_labels()
        for handle, label in zip(h, lab, strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    if handles:
        figure.legend(handles, labels, loc="lower center", ncol=min(len(labels), 5), frameon=False)
    figure.suptitle(title)
    figure.tight_layout(rect=(0, 0.12 if handles else 0, 1, 1))
    path = Path(path)
    figure.savefig(path, dpi=120)
    return path


def plot_training_curves(
    curves: dict[str, dict[int, dict[int, float]]], path: str | Path, metric: str = "Euler error"
) -> Path:
    """One panel per row: its error in ``metric`` at each horizon against the training step."""
    rows = list(curves)
    columns = min(len(rows), 4)
    lines = -(-len(rows) // columns)
    figure = Figure(figsize=(3.2 * columns, 2.6 * lines))
    axes = figure.subplots(lines, columns, squeeze=False, sharey=True)
    for axis, row in zip(axes.flat, rows, strict=False):
        for ms, by_step in sorted(curves[row].items()):
            steps = sorted(by_step)
            axis.plot(steps, [by_step[s] for s in steps], marker=".", label=f"{ms} ms")
        axis.set_title(row, fontsize=9)
        axis.set_xlabel("step")
        axis.grid(alpha=0.3)
    for axis in list(axes.flat)[len(rows) :]:
        axis.set_visible(False)
    axes[0][0].set_ylabel(metric)
    axes[0][0].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    return Path(path)
