"""A model's ``eval_batch`` sets how many windows each forward pass of its scoring takes,
and changes nothing but the speed."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from torch import nn

from motionlab.data import load_motion_data
from motionlab.errors import ConfigError
from motionlab.evaluation.forecast import protocol_forecaster
from motionlab.evaluation.scoring import window_errors

ACTIONS = ("walking", "eating", "smoking")


class HoldLast(nn.Module):
    """The last observed frame held, scaled by a weight; notes each pass's batch."""

    def __init__(self, eval_batch: int | None = None) -> None:
        super().__init__()
        self.scale = nn.Parameter(torch.tensor(0.9))
        self.batches: list[int] = []
        if eval_batch is not None:
            self.eval_batch = eval_batch

    def forward(self, observed: torch.Tensor, future_frames: int, targets=None) -> torch.Tensor:
        self.batches.append(len(observed))
        return self.scale * observed[:, -1:].expand(-1, future_frames, -1)


@pytest.fixture(scope="module")
def scored_windows(synthetic_folder: Path):
    data = load_motion_data(synthetic_folder, actions=list(ACTIONS), one_hot=False)
    windows = {a: torch.from_numpy(data.test_windows(a, 25, "srnn8")) for a in ACTIONS}
    return data, windows


def errors_of(model: HoldLast, scored_windows) -> dict:
    data, windows = scored_windows
    return window_errors(
        protocol_forecaster(model, data.normalization), windows, data.normalization
    )


def test_each_pass_takes_at_most_eval_batch_windows_and_the_errors_do_not_move(
    scored_windows,
) -> None:
    small, default = HoldLast(eval_batch=5), HoldLast()
    few, all_at_once = errors_of(small, scored_windows), errors_of(default, scored_windows)
    total = 8 * len(ACTIONS)  # srnn8: 8 windows an action
    assert small.batches == [5] * (total // 5) + [total % 5]
    assert default.batches == [total]
    for metric, per_action in all_at_once.items():
        for action, errors in per_action.items():
            torch.testing.assert_close(few[metric][action], errors, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("bad", [0, -3, 2.5, True])
def test_a_bad_eval_batch_is_one_line_naming_it(scored_windows, bad) -> None:
    with pytest.raises(ConfigError, match=r"HoldLast\.eval_batch is .*: a positive integer"):
        errors_of(HoldLast(eval_batch=bad), scored_windows)
