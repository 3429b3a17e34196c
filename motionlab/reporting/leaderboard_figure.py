"""The leaderboard as a picture: every row's MPJPE against time, one panel per protocol.

The tables give three horizons; the curves show where two models part (siMLPe and STARS
close at 80 ms, apart by 400) and how wide each interval is. A row keeps its colour in
every panel; the line says how its checkpoint was chosen (released weights solid, a run
trained here dashed, its test-chosen oracle dash-dotted, a baseline dotted). The papers'
printed numbers that take the error at the horizon stand as black marks under the protocol
their paper used; a cumulative printed number (the mean up to the horizon) measures
something else and is left out.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib import colormaps
from matplotlib.figure import Figure

from motionlab.evaluation.results import SELECTION_TITLES
from motionlab.reference import printed_3d
from motionlab.reporting.board import NOTHING_TRAINED, RELEASED, Board, ranked_rows
from motionlab.reporting.figures import finish_time_panels, save_figure

#: The line of a row by how its checkpoint was chosen; any other (a trained run) dashed.
LINE_STYLE = {RELEASED: "-", NOTHING_TRAINED: ":", SELECTION_TITLES["test"]: "-."}
TRAINED_STYLE = "--"
#: The marks of the printed numbers, one per paper, in black.
PRINTED_MARKERS = ("x", "+", "^", "s", "D", "v", "o", "*", "P")


def plot_leaderboard(board: Board, path: Path) -> Path:
    """:func:`leaderboard_figure` written to ``path``."""
    save_figure(leaderboard_figure(board), path)
    return path


def leaderboard_figure(board: Board) -> Figure:
    """The board's rows in each protocol's panel, ranked as the tables rank them, with
    their 95% bands, and the printed numbers of that protocol."""
    ranked = {p: [name for name, *_ in ranked_rows(board.average, p)] for p in board.protocols}
    rows = list(dict.fromkeys(name for names in ranked.values() for name in names))
    palette = colormaps["tab20" if len(rows) > 10 else "tab10"]
    colour = {row: palette(k % palette.N) for k, row in enumerate(rows)}
    printed = [p for p in printed_3d() if p.averaging == "frame" and p.values]
    figure = Figure(figsize=(4.0 * len(board.protocols) + 3.0, 4.2))  # the legend's 3 in
    axes = figure.subplots(1, len(board.protocols), sharey=True, squeeze=False)
    for axis, protocol in zip(axes[0], board.protocols, strict=True):
        for row in ranked[protocol]:
            ms, mean, bounds, _ = board.average[(protocol, "mpjpe", row)]
            style = LINE_STYLE.get(board.checkpoint[row], TRAINED_STYLE)
            axis.plot(ms, mean, style, marker="o", markersize=2.5, label=row, color=colour[row])
            axis.fill_between(ms, bounds[0], bounds[1], color=colour[row], alpha=0.12, lw=0)
        for reference in printed:
            if reference.windows != protocol:
                continue
            ms = sorted(reference.values)
            axis.plot(
                ms,
                [reference.values[m] for m in ms],
                linestyle="none",
                marker=PRINTED_MARKERS[printed.index(reference) % len(PRINTED_MARKERS)],
                markersize=5,
                markerfacecolor="none",
                color="black",  # printed, not scored here
                label=f"{reference.model} (printed, {protocol})",
            )
    finish_time_panels(
        figure,
        axes[0],
        board.protocols,
        "MPJPE (mm), average over actions",
        "The leaderboard against time (bands: 95% intervals)",
        legend_size=6.5,
    )
    return figure
