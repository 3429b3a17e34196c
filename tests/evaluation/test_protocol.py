"""The error measure on hand-made poses whose answer is known."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from motionlab.data.normalization import Normalization
from motionlab.evaluation.metrics import euler_error
from motionlab.evaluation.scoring import frame_of_ms, pick_ms, to_euler


def moving_target(frames: int = 10) -> torch.Tensor:
    """(1, frames, 99) Euler poses where only columns 10 and 20 vary over time."""
    target = torch.zeros(1, frames, 99, dtype=torch.float64)
    target[0, :, 10] = torch.linspace(0, 1, frames)
    target[0, :, 20] = torch.linspace(1, -1, frames)
    return target


def test_perfect_prediction_has_zero_error() -> None:
    target = moving_target()
    assert torch.equal(euler_error(target, target), torch.zeros(1, 10, dtype=torch.float64))


def test_error_is_euclidean_over_varying_columns() -> None:
    target = moving_target()
    predicted = target.clone()
    predicted[..., 10] += 0.3
    predicted[..., 20] -= 0.4
    assert torch.allclose(
        euler_error(predicted, target), torch.full((1, 10), 0.5, dtype=torch.float64)
    )


def test_columns_constant_in_ground_truth_do_not_count() -> None:
    target = moving_target()
    predicted = target.clone()
    predicted[..., 30] = 5.0  # the ground truth never moves there
    assert torch.equal(euler_error(predicted, target), torch.zeros(1, 10, dtype=torch.float64))


def test_mask_comes_from_ground_truth_not_prediction() -> None:
    target = moving_target()
    predicted = target.clone()
    predicted[..., 30] = torch.linspace(0, 3, 10, dtype=torch.float64)  # moves, gt does not
    assert euler_error(predicted, target).abs().max() == 0


def test_global_columns_never_count() -> None:
    target = moving_target()
    target[..., :6] = torch.linspace(0, 9, 10, dtype=torch.float64)[:, None]
    predicted = target.clone()
    predicted[..., :6] = -7.0
    assert torch.equal(euler_error(predicted, target), torch.zeros(1, 10, dtype=torch.float64))


def test_mask_is_per_window() -> None:
    target = torch.cat([moving_target(), torch.zeros(1, 10, 99, dtype=torch.float64)])
    predicted = target + 1.0
    err = euler_error(predicted, target)
    assert torch.allclose(err[0], torch.full((10,), math.sqrt(2), dtype=torch.float64))
    assert torch.equal(err[1], torch.zeros(10, dtype=torch.float64))


@pytest.mark.parametrize(
    ("ms", "frame"), [(80, 1), (160, 3), (320, 7), (400, 9), (560, 13), (1000, 24)]
)
def test_reported_frames(ms: int, frame: int) -> None:
    assert frame_of_ms(ms) == frame


def test_pick_ms_only_what_was_predicted() -> None:
    assert set(pick_ms(torch.arange(10.0))) == {80, 160, 320, 400}
    assert pick_ms(torch.arange(25.0))[1000] == 24.0


def test_to_euler_fills_dropped_columns_with_the_mean() -> None:
    rng = np.random.default_rng(0)
    frames = rng.normal(size=(50, 99))
    frames[:, 40:43] = 0.25  # a still joint: dropped
    norm = Normalization.from_frames([frames])
    assert 40 not in norm.dims_to_use
    raw = norm.denormalize(torch.from_numpy(norm.normalize(frames)))
    assert torch.allclose(raw[:, 40:43], torch.full((50, 3), 0.25, dtype=torch.float64))
    assert torch.allclose(raw, torch.from_numpy(frames), atol=1e-5)
    euler = to_euler(torch.from_numpy(norm.normalize(frames)), norm)
    assert euler.shape == (50, 99)
