"""siMLPe's released weights score here as its authors' own test procedure scores them.

The reference values (``data/simlpe_released_random256.json``) come from running the
authors' test code on the same recordings (``benchmarks/reference/simlpe_authors_test.py``);
this test scores the same weights through motionlab's random256 protocol and MPJPE.
Skipped, with the reason, without the release or the weights; failed when the release is
configured (``MOTIONLAB_H36M``) or the weights' folder is (``MOTIONLAB_CHECKPOINTS``) and
the weights are not there.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from motionlab.data import load_motion_data
from motionlab.data.h36m import NUM_COLUMNS
from motionlab.data.normalization import Normalization
from motionlab.evaluation.runner import evaluate_model
from motionlab.models.contract import build_forecaster

pytestmark = pytest.mark.real_data

REFERENCE = json.loads(
    (Path(__file__).parent / "data" / "simlpe_released_random256.json").read_text()
)
#: Released weights: below MOTIONLAB_CHECKPOINTS, else the shared folder beside the checkout.
CHECKPOINTS = Path(
    os.environ.get("MOTIONLAB_CHECKPOINTS")
    or Path(__file__).parents[2].parent / "shared" / "checkpoints"
)
WEIGHTS = CHECKPOINTS / "simlpe" / "h36m_model_40000.pth"


@pytest.fixture(scope="module")
def scored(real_data: Path):
    if not WEIGHTS.exists():
        message = f"siMLPe's released weights not found at {WEIGHTS} (MOTIONLAB_CHECKPOINTS)"
        if os.environ.get("MOTIONLAB_H36M") or os.environ.get("MOTIONLAB_CHECKPOINTS"):
            pytest.fail(message)  # real data (or weights) configured: a missing file is an error
        pytest.skip(message)
    # the test subject only; positions need no statistics (the identity standardisation)
    identity = Normalization.from_state_dict(
        {"mean": [0.0] * NUM_COLUMNS, "std": [1.0] * NUM_COLUMNS, "dims_to_use": list(range(99))}
    )
    data = load_motion_data(
        real_data,
        actions="all",
        one_hot=False,
        allow_missing=True,
        normalization=identity,
        with_train=False,
    )
    model, _ = build_forecaster(
        {"_target_": "motionlab.models.simlpe.SiMLPe", "weights": str(WEIGHTS)}, data.width
    )
    return evaluate_model(model, data, horizon_ms=1000, protocols=("random256",))


def test_the_released_weights_match_the_authors_procedure_to_a_tenth_of_a_mm(scored) -> None:
    assert set(scored["evaluated_actions"]) == set(REFERENCE["actions"])
    for action, reference in REFERENCE["actions"].items():
        ours = np.asarray(scored["per_frame_mpjpe"][action])
        windows = scored["protocols"]["random256"]["per_window_mpjpe"][action]
        assert len(windows) == reference["windows"] == 256
        np.testing.assert_allclose(ours, reference["mpjpe"], atol=0.1, err_msg=action)


def test_a_model_in_3d_has_no_euler_angle_error(scored) -> None:
    assert "actions" not in scored and "per_frame" not in scored
    # the 11-action average at 1000 ms is the mean of the authors' own per-action numbers
    frame = 1000 // 40 - 1
    authors = np.mean([r["mpjpe"][frame] for r in REFERENCE["actions"].values()])
    assert scored["protocols"]["random256"]["average_mpjpe"]["1000"] == pytest.approx(
        authors, abs=0.1
    )
