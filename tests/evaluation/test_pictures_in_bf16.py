"""A validation under bf16 autocast draws its skeleton strip: the forecast's positions come
back in the truth's precision, whatever the model computed in (numpy, and so matplotlib,
cannot read bf16)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from motionlab.data import load_motion_data
from motionlab.drawing.poses import skeleton_strip
from motionlab.evaluation.forecast import window_positions
from motionlab.models.seq2seq import Seq2SeqGRU
from motionlab.models.stsgcn import STSGCN


@pytest.mark.parametrize("space", ["xyz", "normalized"])
def test_a_bf16_forecast_is_drawn(synthetic_folder: Path, space: str) -> None:
    data = load_motion_data(synthetic_folder, actions=["walking"], one_hot=False)
    windows = torch.from_numpy(data.test_windows("walking", 25, "srnn8"))
    model = STSGCN(66) if space == "xyz" else Seq2SeqGRU(data.width, hidden_size=8)
    with torch.autocast("cpu", dtype=torch.bfloat16), torch.no_grad():
        observed, truth, predicted = window_positions(model.eval(), windows, data.normalization)
    assert predicted.dtype == truth.dtype != torch.bfloat16
    assert predicted.shape == truth.shape == (25, 32, 3)
    figure = skeleton_strip(observed, truth, predicted, title="walking")
    assert figure.axes
