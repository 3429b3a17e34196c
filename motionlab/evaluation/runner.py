"""Run any forecaster through the protocol and collect the results the tools share."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from torch import nn

from motionlab.data.dataset import MotionData
from motionlab.data.h36m import FPS, FRAME_MS, TEST_SUBJECT
from motionlab.data.normalization import Normalization
from motionlab.data.windows import NUM_TEST_WINDOWS, SOURCE_FRAMES, SRNN_SEED
from motionlab.evaluation.protocol import (
    METRICS,
    MIN_GT_STD,
    PROTOCOL_NAME,
    REPORT_MS,
    EulerForecast,
    mean_over_windows,
    pick_ms,
    window_errors,
)
from motionlab.models.contract import model_name, space_of
from motionlab.spaces import euler_poses, to_model_space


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


def protocol_description(future_frames: int) -> dict[str, Any]:
    """What exactly was computed, stored beside every number."""
    return {
        "name": PROTOCOL_NAME,
        "subject": TEST_SUBJECT,
        "windows_per_action": NUM_TEST_WINDOWS,
        "seed": SRNN_SEED,
        "fps": FPS,
        "observed_frames": SOURCE_FRAMES,
        "predicted_frames": future_frames,
        "metric": "euler: sqrt of summed squared Euler-angle differences, global columns zeroed",
        "column_mask": f"ground-truth std > {MIN_GT_STD} over the {future_frames} predicted frames",
        "metric_mm": "mean per-joint position error in mm over the 22 moving joints, global "
        "translation and rotation removed",
    }


@torch.no_grad()
def evaluate_model(
    model: nn.Module,
    data: MotionData,
    horizon_ms: int = 1000,
    name: str | None = None,
    ms: Sequence[int] = REPORT_MS,
) -> dict[str, Any]:
    """Evaluate on every action of ``data`` with test recordings; list the others.

    Returns the ``results.json`` structure: per-action errors at the reported ms, the
    average over the evaluated actions, per-frame curves and the protocol used.
    """
    frames = horizon_ms // FRAME_MS
    model.eval()
    device = next(iter(model.parameters()), torch.empty(0)).device
    windows = {
        action: torch.from_numpy(data.test_windows(action, frames)).to(device)
        for action in data.evaluable_actions
    }
    per_window = window_errors(
        euler_forecaster(model, data.normalization), windows, data.normalization
    )
    curves = mean_over_windows(per_window)
    reported = [m for m in ms if m <= horizon_ms]
    results: dict[str, Any] = {
        "model": name or model_name(model),
        "protocol": protocol_description(frames),
        "source": data.source,
        "ms": reported,
    }
    for metric, suffix in METRICS.items():
        picked = {action: pick_ms(curve, reported) for action, curve in curves[metric].items()}
        results["actions" + suffix] = {
            a: {str(m): v for m, v in p.items()} for a, p in picked.items()
        }
        results["average" + suffix] = (
            {str(m): sum(p[m] for p in picked.values()) / len(picked) for m in reported}
            if picked
            else {}
        )
        results["per_frame" + suffix] = {a: c.tolist() for a, c in curves[metric].items()}
        # each window's curve, in the protocol's window order, for paired comparisons
        results["per_window" + suffix] = {
            a: [[round(float(v), 6) for v in row] for row in e.tolist()]
            for a, e in per_window[metric].items()
        }
    results["evaluated_actions"] = list(data.evaluable_actions)
    results["missing_actions"] = list(data.missing_actions)
    results["missing_recordings"] = [s.relpath for s in data.missing]
    return results
