"""A model seen through the protocol: standardised observed frames in, Euler poses (or,
for a model in 3D, joint positions) out, whatever space the model works in."""

from __future__ import annotations

import torch
from torch import nn

from motionlab.data.dataset import MotionData
from motionlab.data.h36m import FRAME_MS
from motionlab.data.normalization import Normalization
from motionlab.data.skeleton import MOVING_JOINTS
from motionlab.data.window_draws import ALL_STRIDE, OFFICIAL
from motionlab.data.windows import SOURCE_FRAMES
from motionlab.errors import ConfigError
from motionlab.evaluation.kinematics import complete_skeleton, euler_positions
from motionlab.evaluation.scoring import Forecast, to_euler
from motionlab.evaluation.spaces import euler_poses, has_angles, to_model_space
from motionlab.models.contract import device_of, eval_batch_of, space_of


def protocol_forecaster(model: nn.Module, normalization: Normalization) -> Forecast:
    """Wrap a model so that it maps standardised observed frames to Euler poses (or, for
    an ``xyz`` model, to its 22 joints' positions in mm), converting to and from the space
    the model declares (:mod:`motionlab.models.contract`)."""
    space = space_of(model)
    angles = has_angles(space)
    # models with weights get inputs in their dtype; parameter-free baselines keep the
    # conversion's float64, as the official baseline code computed
    weight = next(iter(model.parameters()), None)

    def forecast(observed: torch.Tensor, frames: int) -> torch.Tensor:
        inputs = to_model_space(observed, space, normalization)
        if weight is not None:
            inputs = inputs.to(weight.dtype)
        predicted = model(inputs, frames)
        if not angles:
            return predicted.unflatten(-1, (len(MOVING_JOINTS), 3))
        return euler_poses(predicted, space, normalization)

    return Forecast(forecast, angles, eval_batch_of(model))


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
    return window_positions(model.eval(), windows, data.normalization)


def window_positions(
    model: nn.Module, windows: torch.Tensor, normalization: Normalization
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Observed, true and predicted (32, 3) joint positions in mm of the first of
    standardised ``windows``, for pictures; a 3D model's 22 joints are completed with the
    truth's fixed joints and the joints that sit on others, as the MPJPE completes them."""
    observed = windows[:1, :SOURCE_FRAMES]
    forecast = protocol_forecaster(model, normalization)
    positions = euler_positions(to_euler(windows[0], normalization))
    future = positions[SOURCE_FRAMES:]
    # in the truth's precision: under bf16 autocast (a validation) a model's output is
    # bf16, which numpy, and so matplotlib, cannot read
    predicted = forecast(observed, windows.shape[1] - SOURCE_FRAMES)[0].to(future.dtype)
    if forecast.angles:
        predicted = euler_positions(predicted)
    else:
        predicted = complete_skeleton(predicted, future)
    return positions[:SOURCE_FRAMES].cpu(), future.cpu(), predicted.cpu()
