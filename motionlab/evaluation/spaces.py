"""Moving frames between the standardised data and the space a forecaster works in.

The data module serves standardised exp-map windows (plus label columns); a forecaster
declares the space it reads and writes (``normalized``, ``expmap``, ``euler`` or ``xyz``,
see :mod:`motionlab.models.contract`). Training and evaluation both convert with these
functions, so a model is never trained in one space and scored in another.
"""

from __future__ import annotations

import torch

from motionlab.data.normalization import Normalization
from motionlab.data.skeleton import MOVING_JOINTS
from motionlab.errors import ConfigError
from motionlab.evaluation.angles import poses_to_euler
from motionlab.evaluation.kinematics import expmap_positions
from motionlab.models.contract import Space


def to_model_space(
    normalized: torch.Tensor, space: Space, normalization: Normalization
) -> torch.Tensor:
    """Standardised frames (label columns last) -> frames in ``space``."""
    if space == "normalized":
        return normalized
    raw = normalization.denormalize(normalized[..., : normalization.width])
    if space == "xyz":
        joints = expmap_positions(raw)[..., list(MOVING_JOINTS), :]
        return joints.flatten(-2).to(normalized.dtype)
    return raw if space == "expmap" else poses_to_euler(raw)


def has_angles(space: Space) -> bool:
    """Whether frames in ``space`` give Euler angles (all but ``xyz``)."""
    return space != "xyz"


def euler_poses(frames: torch.Tensor, space: Space, normalization: Normalization) -> torch.Tensor:
    """Frames in ``space`` -> raw Euler poses (99 columns), what the protocol compares."""
    if space == "xyz":
        raise ConfigError("an xyz model gives joint positions, not the Euler angles asked for")
    if space == "euler":
        return frames
    if space == "normalized":
        frames = normalization.denormalize(frames[..., : normalization.width])
    return poses_to_euler(frames)
