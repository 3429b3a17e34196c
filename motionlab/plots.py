"""Figures: error-versus-time curves (the paper's Figure 3)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402

from motionlab.data.h36m import FRAME_MS  # noqa: E402


def plot_error_curves(
    curves: Mapping[str, Mapping[str, Sequence[float]]],
    actions: Sequence[str],
    path: str | Path,
    title: str = "Mean Euler-angle error",
) -> Path:
    """One panel per action, one line per row: ``curves[row][action]`` is per-frame error.

    Frame k of a forecast lies (k + 1) x 40 ms after the last observed frame.
    """
    figure, axes = plt.subplots(
        1, len(actions), figsize=(4 * len(actions), 3.4), sharey=True, squeeze=False
    )
    for axis, action in zip(axes[0], actions, strict=True):
        for row, per_action in curves.items():
            curve = per_action.get(action)
            if curve is None:
                continue
            ms = [(k + 1) * FRAME_MS for k in range(len(curve))]
            axis.plot(ms, curve, label=row, linewidth=1.6)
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
    plt.close(figure)
    return path
