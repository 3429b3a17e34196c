"""What the released-weights tests share: where the weights are, the test subject read
as positions need it, and the released model scored on random256.

Weights are found below ``MOTIONLAB_CHECKPOINTS``, else the shared folder beside the
checkout. Without them a test skips, with the reason; when the release
(``MOTIONLAB_H36M``) or the weights' folder (``MOTIONLAB_CHECKPOINTS``) is configured, a
missing file is a failure.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest

from motionlab.data import load_motion_data
from motionlab.data.dataset import MotionData
from motionlab.data.h36m import NUM_COLUMNS
from motionlab.data.normalization import Normalization
from motionlab.evaluation.runner import evaluate_model
from motionlab.training.forecaster_config import build_forecaster

REPO = Path(__file__).resolve().parents[1]
CHECKPOINTS = Path(
    os.environ.get("MOTIONLAB_CHECKPOINTS") or REPO.parent / "shared" / "checkpoints"
)


def released_weights(relative: str, what: str) -> Path:
    """``CHECKPOINTS/relative``; skips (or fails, see the module) when it is absent."""
    weights = CHECKPOINTS / relative
    if not weights.exists():
        message = f"{what} not found at {weights} (MOTIONLAB_CHECKPOINTS)"
        if os.environ.get("MOTIONLAB_H36M") or os.environ.get("MOTIONLAB_CHECKPOINTS"):
            pytest.fail(message)  # real data (or weights) configured: a missing file is an error
        pytest.skip(message)
    return weights


def s5_positions(real_data: Path) -> MotionData:
    """Subject 5's recordings, every action; positions need no statistics (the identity
    standardisation)."""
    identity = Normalization.from_state_dict(
        {"mean": [0.0] * NUM_COLUMNS, "std": [1.0] * NUM_COLUMNS, "dims_to_use": list(range(99))}
    )
    return load_motion_data(
        real_data,
        actions="all",
        one_hot=False,
        allow_missing=True,
        normalization=identity,
        with_train=False,
    )


def score_random256(config: dict[str, Any], weights: Path, data: MotionData) -> dict[str, Any]:
    """The model ``config`` describes, with ``weights`` loaded, scored on random256 (1 s),
    as its results.json holds it."""
    model, _ = build_forecaster({**config, "weights": str(weights)}, data.width)
    return evaluate_model(model, data, horizon_ms=1000, protocols=("random256",)).to_dict()
