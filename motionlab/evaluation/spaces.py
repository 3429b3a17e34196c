"""Moving frames between the standardised data and the space a forecaster works in.

The data module serves standardised exp-map windows (plus label columns); a forecaster
declares the space it reads and writes (``normalized``, ``expmap`` or ``euler``, see
:mod:`motionlab.models.contract`). Training and evaluation both convert with these two
functions, so a model is never trained in one space and scored in another.
"""

from __future__ import annotations

import torch

from motionlab.data.normalization import Normalization
from motionlab.evaluation.angles import poses_to_euler
from motionlab.models.contract import Space


def to_model_space(
    normalized: torch.Tensor, space: Space, normalization: Normalization
) -> torch.Tensor:
    """Standardised frames (label columns last) -> frames in ``space``."""
    if space == "normalized":
        return normalized
    raw = normalization.denormalize(normalized[..., : normalization.width])
    return raw if space == "expmap" else poses_to_euler(raw)


def euler_poses(frames: torch.Tensor, space: Space, normalization: Normalization) -> torch.Tensor:
    """Frames in ``space`` -> raw Euler poses (99 columns), what the protocol compares."""
    if space == "euler":
        return frames
    if space == "normalized":
        frames = normalization.denormalize(frames[..., : normalization.width])
    return poses_to_euler(frames)
