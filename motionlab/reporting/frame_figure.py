"""Each 3D run's error at every predicted frame, one line per run (each seed its own).

The board reads six horizons, each a single frame. A model that predicts every frame
through its own output channel (STS-GCN) can have one frame far worse than its
neighbours, in every action alike; a horizon that falls on such a frame moves the row,
and the mean over frames that STS-GCN's paper prints hides it. Drawn per run, not per
row, so that one seed's bad frame is not averaged away.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from motionlab.data.h36m import FRAME_MS
from motionlab.evaluation.results import paper_row
from motionlab.reporting.board import Board, leaderboard_only
from motionlab.reporting.figures import finish_time_panels, save_figure

#: The protocol drawn: the 256 seeded windows per action of siMLPe's, STS-GCN's and TCL's
#: own test code.
FRAME_PROTOCOL = "random256"


def run_curves(board: Board, protocol: str = FRAME_PROTOCOL) -> dict[str, np.ndarray]:
    """label -> per-frame MPJPE averaged over the run's actions, for every released model
    and every trained run under its headline checkpoint rule that kept per-frame errors
    (the label names a trained run's seed)."""
    curves = {}
    for results in board.runs:
        scores = results.protocols.get(protocol)
        per_frame = scores.per_frame_of("mpjpe") if scores else None
        if not per_frame or leaderboard_only(results):
            continue
        row = paper_row(results)
        # released weights and baselines have no seed of ours
        label = row if not results.step else f"{row}, seed {results.seed}"
        curves[label] = np.mean([per_frame[a] for a in sorted(per_frame)], axis=0)
    return curves


def frame_figure(board: Board, protocol: str = FRAME_PROTOCOL) -> Figure | None:
    """:func:`run_curves` against time in one panel; None without any."""
    curves = run_curves(board, protocol)
    if not curves:
        return None
    palette = colormaps["tab20" if len(curves) > 10 else "tab10"]
    figure = Figure(figsize=(7.0 + 3.0, 4.2))  # the legend's 3 in
    axis = figure.subplots()
    for k, (label, curve) in enumerate(sorted(curves.items())):
        ms = [(i + 1) * FRAME_MS for i in range(len(curve))]
        axis.plot(ms, curve, marker="o", markersize=2.5, label=label, color=palette(k % palette.N))
    finish_time_panels(
        figure,
        [axis],
        [protocol],
        "MPJPE (mm), average over actions",
        "Each run's error at every predicted frame",
        legend_size=6.5,
    )
    return figure


def plot_frames(board: Board, path: Path) -> Path | None:
    """:func:`frame_figure` written to ``path``; None, and no file, without curves."""
    return save_figure(frame_figure(board), path)
