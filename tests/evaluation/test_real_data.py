"""The protocol on the real release reproduces the paper's baseline rows (Table 1).

Skipped, with the reason, when the release is not on this machine.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from field_kinematics import field_positions

from motionlab.data import load_motion_data
from motionlab.data.h36m import SequenceId
from motionlab.data.release import load_recordings
from motionlab.evaluation.kinematics import expmap_positions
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
    results = evaluate_model(RunningAverage(frames), data, horizon_ms=400).to_dict()
    ours = [round(results["actions"][action][str(ms)], 2) for ms in PAPER_MS]
    paper = [published()[(row, action)][ms] for ms in PAPER_MS]
    assert ours == paper


def test_one_real_frame_has_the_fields_joint_positions(real_data: Path) -> None:
    """Frames of S5 walking_1 through the project's kinematics and through the
    transcription of later work's: the same 32 joints to a micrometre."""
    sequence = SequenceId(5, "walking", 1)
    raw = load_recordings(real_data, [sequence]).sequences[sequence][[0, 500]].astype(np.float64)
    theirs = field_positions(raw)
    ours = expmap_positions(torch.from_numpy(raw)).numpy()  # global triplets zeroed
    np.testing.assert_allclose(ours, theirs, atol=1e-3)
    hips = np.linalg.norm(theirs[:, 1] - theirs[:, 6], axis=-1)  # the root's children, rigid
    np.testing.assert_allclose(hips, 132.948591 + 132.948826, atol=1e-6)


def field_zero_velocity_mpjpe(real_data: Path, action: str) -> np.ndarray:
    """Zero-velocity's MPJPE on ``random256``, transcribed from later work's test code on
    the raw release (no standardisation, no Euler angles): the global triplets zeroed,
    forward kinematics of the exp-maps (:func:`field_positions`, not the project's), 25 fps
    after it; the 22 predicted joints written
    into the truth's 32, the joints on others copied, the 32-joint mean per frame."""
    test = [SequenceId(5, action, k) for k in (1, 2)]
    raw = load_recordings(real_data, test).sequences
    joints = {}
    for sequence in test:
        poses = raw[sequence].astype(np.float64)
        poses[:, :6] = 0
        joints[sequence.subaction] = torch.from_numpy(field_positions(poses)[::2])
    rng = np.random.RandomState(1234567890)
    errors = []
    for _ in range(128):
        for subaction in (1, 2):
            track = joints[subaction]
            start = rng.randint(16, len(track) - 150)
            truth = track[start + 50 : start + 75]
            predicted = truth.clone()
            predicted[:, PREDICTED] = track[start + 49, PREDICTED]  # the last observed pose
            predicted[:, [16, 20, 23, 24, 28, 31]] = predicted[:, [13, 19, 22, 13, 27, 30]]
            errors.append((predicted - truth).norm(dim=-1).mean(dim=-1).numpy())
    return np.mean(errors, axis=0)


PREDICTED = [2, 3, 4, 5, 7, 8, 9, 10, 12, 13, 14, 15, 17, 18, 19, 21, 22, 25, 26, 27, 29, 30]


@pytest.mark.parametrize("action", ["walking", "phoning"])
def test_zero_velocity_mpjpe_is_the_fields_on_its_windows(data, real_data: Path, action):
    """The MPJPE the protocol reports equals the field's procedure run on the raw files."""
    results = evaluate_model(
        RunningAverage(1), data, horizon_ms=1000, protocols=["random256"]
    ).to_dict()
    ours = results["protocols"]["random256"]["actions_mpjpe"][action]
    theirs = field_zero_velocity_mpjpe(real_data, action)
    for ms, value in ours.items():
        assert value == pytest.approx(theirs[int(ms) // 40 - 1], abs=1e-3), ms
