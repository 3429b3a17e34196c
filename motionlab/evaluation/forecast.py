"""A model seen through the protocol: standardised observed frames in, Euler poses (or
joint positions) out, whatever space the model works in."""

from __future__ import annotations

import torch
from torch import nn

from motionlab.data.dataset import MotionData
from motionlab.data.h36m import FRAME_MS
from motionlab.data.normalization import Normalization
from motionlab.data.protocols import ALL_STRIDE, OFFICIAL
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.errors import ConfigError
from motionlab.evaluation.kinematics import euler_positions
from motionlab.evaluation.protocol import EulerForecast, to_euler
from motionlab.evaluation.spaces import euler_poses, to_model_space
from motionlab.models.contract import device_of, space_of


def euler_forecaster(model: nn.Module, normalization: Normalization) -> EulerForecast:
    """Wrap a model so that it maps standardised observed frames to Euler poses, converting
    to and from the space the model declares (:mod:`motionlab.models.contract`)."""
    space = space_of(model)
    # models with weights get inputs in their dtype; parameter-free baselines keep the
    # conversion's float64, as the official baseline code computed
    weight = next(iter(model.parameters()), None)

    def forecast(observed: torch.Tensor, frames: int) -> torch.Tensor:
        inputs = to_model_space(observed, space, normalization)
        if weight is not None:
            inputs = inputs.to(weight.dtype)
        return euler_poses(model(inputs, frames), space, normalization)

    return forecast


@torch.no_grad()
def forecast_positions(
    model,
    data: MotionData,
    action: str,
    window: int,
    horizon_ms: int,
    protocol: str = OFFICIAL.name,
    stride: int = ALL_STRIDE,
):
    """(observed, ground truth, predicted) joint positions in mm of one test window of
    ``protocol``."""
    if action not in data.evaluable_actions:
        raise ConfigError(
            f"action={action}: no test recordings for it here; "
            f"choose one of {', '.join(data.evaluable_actions)}"
        )
    frames = horizon_ms // FRAME_MS
    count = len(data.test_window_starts(action, frames, protocol, stride))
    if not 0 <= window < count:
        raise ConfigError(f"window={window}: {protocol} has windows 0..{count - 1} of {action}")
    windows = torch.from_numpy(data.test_windows(action, frames, protocol, stride))
    windows = windows[window : window + 1].to(device_of(model))
    window = 0
    observed = windows[:, :SOURCE_FRAMES]
    predicted = euler_forecaster(model.eval(), data.normalization)(observed, frames)
    truth = to_euler(windows, data.normalization)
    positions = euler_positions(truth[window]).cpu()
    return (
        positions[:SOURCE_FRAMES],
        positions[SOURCE_FRAMES:],
        euler_positions(predicted[window]).cpu(),
    )
