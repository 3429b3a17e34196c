"""Zero-velocity and running-average baselines."""

from __future__ import annotations

import pytest
import torch

from motionlab.models import RunningAverage, ZeroVelocity


def test_zero_velocity_repeats_last_frame() -> None:
    observed = torch.randn(3, 50, 99)
    predicted = ZeroVelocity()(observed, 7)
    assert predicted.shape == (3, 7, 99)
    assert torch.equal(predicted, observed[:, -1:].expand(3, 7, 99))


def test_running_average_of_last_frames() -> None:
    observed = torch.zeros(2, 50, 99)
    observed[:, -4:] = torch.tensor([1.0, 2.0, 3.0, 6.0])[None, :, None]
    assert torch.allclose(RunningAverage(2)(observed, 5), torch.full((2, 5, 99), 4.5))
    assert torch.allclose(RunningAverage(4)(observed, 5), torch.full((2, 5, 99), 3.0))


def test_names_and_bad_frames() -> None:
    assert ZeroVelocity().name == "zero_velocity"
    assert RunningAverage(4).name == "running_average_4"
    with pytest.raises(ValueError, match="at least 1"):
        RunningAverage(0)
