"""Later work's training windows: every window from frame 0 at stride 1, the short last
batch dropped, each window played backwards with a seeded probability."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from motionlab.data.sampling import EpochWindows, StridedWindows, TrainingWindows
from motionlab.errors import DataError


def ramps(*lengths: int) -> list[np.ndarray]:
    """Recordings whose frames hold their own index."""
    return [np.arange(n, dtype=np.float32)[:, None] for n in lengths]


def test_every_window_from_the_first_frame_at_stride_one() -> None:
    windows = StridedWindows(ramps(65, 61), window_frames=60, stride=1, first_frame=0)
    assert windows.starts == [(0, s) for s in range(6)] + [(1, 0), (1, 1)]


def test_drop_last_leaves_out_each_epochs_short_batch() -> None:
    kept = EpochWindows(ramps(65, 61), 60, 1, batch_size=3, seed=0, first_frame=0)
    dropped = EpochWindows(
        ramps(65, 61), 60, 1, batch_size=3, seed=0, first_frame=0, drop_last=True
    )
    assert kept.batches_per_epoch == 3 and dropped.batches_per_epoch == 2  # 8 windows
    assert [len(dropped.batch(k)) for k in range(4)] == [3, 3, 3, 3]
    with pytest.raises(DataError, match="do not fill one batch"):
        EpochWindows(ramps(61), 60, 1, batch_size=3, seed=0, first_frame=0, drop_last=True)


def reversed_share(batches: list[torch.Tensor]) -> float:
    """The share of windows whose frames run backwards."""
    windows = torch.cat(batches)
    return float((windows[:, 0, 0] > windows[:, -1, 0]).double().mean())


def test_time_reversal_plays_windows_backwards_with_its_probability_seeded() -> None:
    stream = EpochWindows(ramps(400, 300), 60, 1, batch_size=64, seed=2, time_reversal=0.5)
    batches = [stream.batch(k) for k in range(20)]
    assert 0.4 < reversed_share(batches) < 0.6
    backwards = batches[0][batches[0][:, 0, 0] > batches[0][:, -1, 0]]
    assert torch.equal(backwards[0].flip(0)[:, 0].diff(), torch.ones(59))  # a true reversal
    again = EpochWindows(ramps(400, 300), 60, 1, batch_size=64, seed=2, time_reversal=0.5)
    assert torch.equal(again.batch(13), batches[13])  # batch k still a function of (seed, k)
    plain = EpochWindows(ramps(400, 300), 60, 1, batch_size=64, seed=2)
    assert reversed_share([plain.batch(k) for k in range(5)]) == 0.0
    always = TrainingWindows(ramps(400, 300), 60, 32, seed=1, time_reversal=1.0)
    assert reversed_share([always.batch(0)]) == 1.0


def test_an_xyz_model_is_served_joint_positions_converted_once(synthetic_folder) -> None:
    from motionlab.data.skeleton import MOVING_JOINTS
    from motionlab.evaluation.kinematics import expmap_positions
    from motionlab.training.datamodule import MotionDataModule

    datamodule = MotionDataModule(
        path=str(synthetic_folder),
        actions=["walking"],
        one_hot=False,
        allow_missing=False,
        cache_dir=None,
        synthetic=False,
        windows="strided",
        window_frames=60,
        window_stride=50,
        first_frame=0,
        drop_last=False,
        time_reversal=0.0,
        both_phases=False,
        train_subjects=[1],
        batch_size=4,
        seed=0,
    )
    data = datamodule.load()
    datamodule.serve_space("xyz")
    [served, *_] = datamodule.training_sequences()
    raw = data.normalization.denormalize(torch.from_numpy(data.training_sequences()[0]))
    expected = expmap_positions(raw)[:, list(MOVING_JOINTS)].flatten(-2)
    assert served.shape == (len(raw), 66)
    torch.testing.assert_close(torch.from_numpy(served), expected.float(), rtol=0, atol=1e-3)
    assert datamodule.training_sequences() is datamodule.training_sequences()  # kept
