"""Every error the evaluation reports, each one object registered here.

A :class:`Metric` is its name, the unit and one-line definition the files and tables
show, and the function that computes it, per window and predicted frame, from a
:class:`ScoredFrames`: a batch's forecast and ground truth, each brought into every
space once (Euler poses, joint positions) and shared by all metrics. The evaluator
(:mod:`motionlab.evaluation.scoring`), the results layout
(:mod:`motionlab.evaluation.schema`), the report and ``motionlab.compare`` read
:data:`METRIC_REGISTRY`, so a metric added to it is computed, stored, tabled and
compared with no other change (``docs/metrics.md`` works an example).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import torch

from motionlab.data.h36m import GLOBAL_COLUMNS
from motionlab.data.skeleton import MOVING_JOINTS
from motionlab.evaluation.kinematics import euler_positions, field_mpjpe, moving_joint_error

#: A ground-truth column that moves less than this over the evaluated frames is skipped.
MIN_GT_STD = 1e-4


class ScoredFrames:
    """One batch of windows' forecast and truth in every space a metric reads.

    ``predicted`` is Euler poses (N, T, 99) for a forecast in angles, else the 22 moving
    joints' positions (N, T, 22, 3) in mm; ``target`` the true Euler poses (N, T, 99).
    Each other space is computed on first use and then kept: however many metrics read
    the joint positions, the kinematics run once per side.
    """

    def __init__(self, predicted: torch.Tensor, target: torch.Tensor, angles: bool) -> None:
        self.target_euler, self.angles = target, angles
        self.predicted_euler = predicted if angles else None
        self._predicted = predicted

    @cached_property
    def target_positions(self) -> torch.Tensor:
        """(N, T, 32, 3) true joint positions in mm, global motion removed."""
        return euler_positions(self.target_euler)

    @cached_property
    def predicted_moving(self) -> torch.Tensor:
        """(N, T, 22, 3) predicted positions of the 22 moving joints in mm."""
        if not self.angles:
            return self._predicted
        return euler_positions(self._predicted)[..., list(MOVING_JOINTS), :]


@dataclass(frozen=True)
class Metric:
    """An error the evaluation reports.

    ``suffix`` names its keys in ``results.json`` (``actions`` + suffix, ``average`` +
    suffix, ...); ``title`` and ``digits`` are how tables show it; ``description`` is the
    definition every results file stores beside the numbers; ``compute`` maps
    :class:`ScoredFrames` to the (N, T) error of each window at each predicted frame;
    ``needs_angles``: defined only for a forecast in angles (not for a model in 3D).
    """

    name: str
    suffix: str
    title: str
    digits: int
    description: str
    compute: Callable[[ScoredFrames], torch.Tensor]
    needs_angles: bool = False

    def applies_to(self, angles: bool) -> bool:
        """Whether a forecast in angles (or, ``angles`` false, in 3D) gets this metric."""
        return angles or not self.needs_angles


def euler_error(predicted: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Per-window, per-frame error between Euler poses: (B, T, 99) x2 -> (B, T).

    The global columns are zeroed in both; the columns kept are those whose ground truth
    varies (std > 1e-4) over the evaluated frames of that window - chosen from the ground
    truth, never from the prediction.
    """
    predicted = predicted.clone()
    target = target.clone()
    predicted[..., :GLOBAL_COLUMNS] = 0
    target[..., :GLOBAL_COLUMNS] = 0
    keep = target.std(dim=1, correction=0, keepdim=True) > MIN_GT_STD
    squared = torch.where(keep, (target - predicted) ** 2, torch.zeros_like(target))
    return squared.sum(dim=-1).sqrt()


#: Every metric, in the order files and tables show them.
METRIC_REGISTRY: dict[str, Metric] = {
    metric.name: metric
    for metric in (
        Metric(
            "euler",
            "",
            "Euler-angle error",
            2,
            "sqrt of summed squared Euler-angle differences, global columns zeroed",
            lambda frames: euler_error(frames.predicted_euler, frames.target_euler),
            needs_angles=True,
        ),
        Metric(
            "mm",
            "_mm",
            "mean position error of the 22 moving joints (mm)",
            1,
            "mean per-joint position error in mm over the 22 moving joints, global "
            "translation and rotation removed",
            lambda frames: moving_joint_error(frames.predicted_moving, frames.target_positions),
        ),
        Metric(
            "mpjpe",
            "_mpjpe",
            "MPJPE (mm)",
            1,
            "the field's MPJPE: mean over all 32 joints of the position error in mm at each "
            "frame, global translation and root rotation zeroed; the 22 predicted joints "
            "written into the ground truth's 32, the 6 joints that sit on others copied "
            "from them",
            lambda frames: field_mpjpe(frames.predicted_moving, frames.target_positions),
        ),
    )
}


def suffixes() -> dict[str, str]:
    """Metric name -> the suffix of its keys in results.json, in registry order."""
    return {name: metric.suffix for name, metric in METRIC_REGISTRY.items()}
