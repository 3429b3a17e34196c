"""The protocol on the real release reproduces the paper's baseline rows (Table 1).

Skipped, with the reason, when the release is not on this machine.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from motionlab.data import load_motion_data
from motionlab.evaluation.runner import evaluate_model
from motionlab.models import RunningAverage
from motionlab.reference import PAPER_MS, published

pytestmark = pytest.mark.real_data

EVALUABLE_IN_SHARED_COPY = (
    "walking",
    "eating",
    "smoking",
    "greeting",
    "phoning",
    "posing",
    "purchases",
    "sitting",
    "takingphoto",
    "walkingdog",
    "walkingtogether",
)


@pytest.fixture(scope="module")
def data(real_data: Path):
    return load_motion_data(real_data, actions="all", one_hot=False, allow_missing=True)


def test_the_shared_copy_has_exactly_eleven_evaluable_actions(data, real_data: Path) -> None:
    if data.missing:
        assert data.evaluable_actions == EVALUABLE_IN_SHARED_COPY
        assert set(data.missing_actions) == {"directions", "discussion", "sittingdown", "waiting"}
    else:  # the full release
        assert len(data.evaluable_actions) == 15
    assert data.normalization.width == 54


@pytest.mark.parametrize(
    ("frames", "row"), [(1, "Zero-velocity"), (2, "Running avg. 2"), (4, "Running avg. 4")]
)
@pytest.mark.parametrize("action", ["walking", "eating", "smoking"])
def test_baselines_reproduce_table1(data, frames: int, row: str, action: str) -> None:
    results = evaluate_model(RunningAverage(frames), data, horizon_ms=400)
    ours = [round(results["actions"][action][str(ms)], 2) for ms in PAPER_MS]
    paper = [published()[(row, action)][ms] for ms in PAPER_MS]
    assert ours == paper
