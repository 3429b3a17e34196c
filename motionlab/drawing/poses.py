"""Skeletons drawn from joint positions: a strip of poses and an animation (training logs
the strip to TensorBoard; visualize and predict write both as files).

Drawn on :class:`matplotlib.figure.Figure` objects, not pyplot: writing a file needs no
backend, so importing this module leaves the user's matplotlib backend as it was.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from motionlab.data.h36m import FRAME_MS
from motionlab.data.skeleton import PARENTS

GROUND_TRUTH_COLOUR = "#9a9a9a"
OBSERVED_COLOUR = "#303030"
PREDICTION_COLOUR = "#1f5fbf"


def _bones() -> list[tuple[int, int]]:
    return [(joint, parent) for joint, parent in enumerate(PARENTS) if parent >= 0]


def _display(points):
    """Official viewer convention: swap y and z so that 'up' is the plot's z axis."""
    return points[..., 0], points[..., 2], points[..., 1]


def _draw_skeleton(axis, joints, colour: str, width: float = 2.0) -> None:
    x, y, z = _display(joints)
    for joint, parent in _bones():
        axis.plot(
            [x[joint], x[parent]],
            [y[joint], y[parent]],
            [z[joint], z[parent]],
            color=colour,
            linewidth=width,
            solid_capstyle="round",
        )


def _frame_axis(axis, span: float = 850.0) -> None:
    axis.set_xlim(-span, span)
    axis.set_ylim(-span, span)
    axis.set_zlim(-span, span)
    axis.set_box_aspect((1, 1, 1))
    axis.view_init(elev=12, azim=-70)
    axis.set_axis_off()


def skeleton_strip(
    observed,
    truth,
    predicted,
    title: str = "",
    observed_shown: int = 3,
    predicted_shown: int = 8,
) -> Figure:
    """A matplotlib Figure: the last observed poses, then ground truth (grey) under the
    prediction (colour) at evenly spaced future frames. Arrays are (T, 32, 3) in mm."""
    future = len(predicted)
    picks = sorted(
        {
            round(i * (future - 1) / max(predicted_shown - 1, 1))
            for i in range(min(predicted_shown, future))
        }
    )
    seen = list(range(len(observed) - 1, -1, -5))[:observed_shown][::-1]
    panels = len(seen) + len(picks)
    figure = Figure(figsize=(1.9 * panels, 2.9))
    for k, frame in enumerate(seen):
        axis = figure.add_subplot(1, panels, k + 1, projection="3d")
        _draw_skeleton(axis, observed[frame], OBSERVED_COLOUR)
        _frame_axis(axis)
        axis.set_title(f"{(frame - len(observed) + 1) * FRAME_MS} ms", fontsize=8)
    for k, frame in enumerate(picks):
        axis = figure.add_subplot(1, panels, len(seen) + k + 1, projection="3d")
        _draw_skeleton(axis, truth[frame], GROUND_TRUTH_COLOUR, width=3.0)
        _draw_skeleton(axis, predicted[frame], PREDICTION_COLOUR)
        _frame_axis(axis)
        axis.set_title(f"+{(frame + 1) * FRAME_MS} ms", fontsize=8)
    figure.suptitle(
        title + "   (observed: black; ground truth: grey; prediction: blue)", fontsize=9
    )
    figure.subplots_adjust(left=0, right=1, bottom=0, top=0.85, wspace=0)
    return figure


def save_strip(path: str | Path, *args, **kwargs) -> Path:
    figure = skeleton_strip(*args, **kwargs)
    path = Path(path)
    figure.savefig(path, dpi=110)
    return path


def save_animation(path: str | Path, observed, truth, predicted, title: str = "") -> Path:
    """A GIF (Pillow writer, no ffmpeg): observed frames, then prediction over ground truth.

    One GIF frame per 25 fps pose: len(observed) + len(predicted) frames in all.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter

    figure = Figure(figsize=(3.6, 3.8))
    axis = figure.add_subplot(1, 1, 1, projection="3d")
    frames = len(observed) + len(predicted)

    def draw(k: int):
        axis.cla()
        _frame_axis(axis)
        if k < len(observed):
            _draw_skeleton(axis, observed[k], OBSERVED_COLOUR)
            axis.set_title(f"{title}\nobserved {(k - len(observed) + 1) * FRAME_MS} ms", fontsize=8)
        else:
            f = k - len(observed)
            _draw_skeleton(axis, truth[f], GROUND_TRUTH_COLOUR, width=3.0)
            _draw_skeleton(axis, predicted[f], PREDICTION_COLOUR)
            axis.set_title(f"{title}\npredicted +{(f + 1) * FRAME_MS} ms", fontsize=8)
        return []

    animation = FuncAnimation(figure, draw, frames=frames, interval=1000 / 25, blit=False)
    path = Path(path)
    animation.save(path, writer=PillowWriter(fps=25))
    return path
