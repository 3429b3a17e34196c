"""Each space a metric reads is computed once per batch: however many metrics are
registered, a forecast is denormalised once and goes through the kinematics once."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from motionlab.data import load_motion_data
from motionlab.data.normalization import Normalization
from motionlab.evaluation import metrics
from motionlab.evaluation.forecast import protocol_forecaster
from motionlab.evaluation.metrics import Metric
from motionlab.evaluation.scoring import window_errors
from motionlab.models import RunningAverage


def test_every_space_is_computed_once(synthetic_folder: Path, monkeypatch) -> None:
    data = load_motion_data(
        synthetic_folder, actions=["walking", "eating"], one_hot=False, allow_missing=True
    )
    windows = {
        a: torch.from_numpy(data.test_windows(a, 10, "srnn8")) for a in ("walking", "eating")
    }
    # a fourth metric reading the joint positions again
    again = Metric(
        "again", "_again", "again", 1, "the mm error again", metrics.METRIC_REGISTRY["mm"].compute
    )
    monkeypatch.setitem(metrics.METRIC_REGISTRY, again.name, again)
    calls = {"kinematics": 0, "denormalize": 0}
    kinematics, denormalize = metrics.euler_positions, Normalization.denormalize

    def counted_kinematics(*args, **kwargs):
        calls["kinematics"] += 1
        return kinematics(*args, **kwargs)

    def counted_denormalize(*args, **kwargs):
        calls["denormalize"] += 1
        return denormalize(*args, **kwargs)

    monkeypatch.setattr(metrics, "euler_positions", counted_kinematics)
    monkeypatch.setattr(Normalization, "denormalize", counted_denormalize)
    forecast = protocol_forecaster(RunningAverage(2), data.normalization)
    errors = window_errors(forecast, windows, data.normalization)
    assert set(errors) == {"euler", "mm", "mpjpe", "again"}
    assert torch.equal(errors["again"]["walking"], errors["mm"]["walking"])
    # per action: the truth's joints and the forecast's, once each, for three metrics
    assert calls["kinematics"] == 2 * len(windows)
    # the forecast (all actions' windows in one call) and the truth, once each
    assert calls["denormalize"] == 2
    assert errors["mm"]["walking"].shape == (8, 10)


@pytest.mark.parametrize("angles", [True, False])
def test_a_metric_that_needs_angles_applies_only_to_a_forecast_in_angles(angles: bool) -> None:
    euler = metrics.METRIC_REGISTRY["euler"]
    assert euler.applies_to(angles) is angles
    assert metrics.METRIC_REGISTRY["mpjpe"].applies_to(angles)
