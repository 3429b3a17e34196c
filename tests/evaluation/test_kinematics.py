"""Forward kinematics, the 3D errors (the field's MPJPE, the 22-joint mean), the pictures."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from motionlab.data.skeleton import MOVING_JOINTS, OFFSETS, PARENTS
from motionlab.drawing.poses import save_animation, save_strip
from motionlab.evaluation.angles import euler_to_rotmat, expmap_to_rotmat, poses_to_euler
from motionlab.evaluation.kinematics import (
    euler_positions,
    expmap_positions,
    field_mpjpe,
    position_error,
)


def rest_positions() -> np.ndarray:
    """Each joint at the sum of the offsets along its chain to the root."""
    positions = np.zeros((32, 3))
    for joint, parent in enumerate(PARENTS):
        positions[joint] = np.array(OFFSETS[joint]) + (positions[parent] if parent >= 0 else 0)
    return positions


def descendants(joint: int) -> set[int]:
    found = {joint}
    for child, parent in enumerate(PARENTS):
        if parent in found:
            found.add(child)
    return found


def test_zero_pose_gives_rest_positions() -> None:
    positions = expmap_positions(torch.zeros(99, dtype=torch.float64)).numpy()
    assert np.allclose(positions, rest_positions())
    assert positions[3, 1] == pytest.approx(-442.894612 - 454.206447)  # right knee to ankle


def test_bone_lengths_stay_constant() -> None:
    poses = torch.randn(2, 25, 99, dtype=torch.float64)
    positions = expmap_positions(poses)
    lengths = np.linalg.norm(np.array(OFFSETS), axis=1)
    for joint, parent in enumerate(PARENTS):
        if parent >= 0:
            bone = torch.linalg.vector_norm(
                positions[..., joint, :] - positions[..., parent, :], dim=-1
            )
            assert torch.allclose(bone, torch.full_like(bone, lengths[joint]), atol=1e-3), joint


@pytest.mark.parametrize("joint", [2, 13, 17, 25])
def test_rotating_a_joint_moves_only_its_descendants(joint: int) -> None:
    rest = expmap_positions(torch.zeros(99, dtype=torch.float64))
    pose = torch.zeros(99, dtype=torch.float64)
    pose[3 + 3 * joint : 6 + 3 * joint] = torch.tensor([0.4, -0.3, 0.5])
    moved = (expmap_positions(pose) - rest).norm(dim=-1) > 1e-9
    children = descendants(joint) - {joint}
    assert set(np.flatnonzero(moved.numpy())) <= children
    assert any(moved[c] for c in children if np.linalg.norm(OFFSETS[c]) > 0)


def test_global_motion_is_removed() -> None:
    pose = torch.zeros(99, dtype=torch.float64)
    pose[:3] = torch.tensor([100.0, 50.0, -20.0])
    pose[3:6] = torch.tensor([0.0, math.pi / 3, 0.0])
    assert torch.allclose(
        expmap_positions(pose), expmap_positions(torch.zeros(99, dtype=torch.float64))
    )
    assert not torch.allclose(expmap_positions(pose, zero_global=False), expmap_positions(pose))


def test_euler_to_rotmat_inverts_the_protocol_conversion() -> None:
    # seeded: an unseeded draw depends on the tests before it, and one near gimbal lock
    # (where the official conversion's arcsine loses digits) misses the tolerance
    expmaps = torch.randn(50, 3, dtype=torch.float64, generator=torch.Generator().manual_seed(1))
    euler = poses_to_euler(torch.cat([torch.zeros(50, 3, dtype=torch.float64), expmaps], 1))[:, 3:]
    assert torch.allclose(euler_to_rotmat(euler), expmap_to_rotmat(expmaps), atol=1e-6)


def test_position_error_counts_the_22_moving_joints() -> None:
    assert len(MOVING_JOINTS) == 22
    truth = poses_to_euler(torch.randn(1, 5, 99, dtype=torch.float64))
    assert torch.allclose(position_error(truth, truth), torch.zeros(1, 5, dtype=torch.float64))
    wrong = truth.clone()
    wrong[..., 3 + 3 * 1 : 6 + 3 * 1] += 0.5  # rotate the right hip: the leg moves
    error = position_error(wrong, truth)
    assert torch.all(error > 0)
    direct = (euler_positions(wrong) - euler_positions(truth)).norm(dim=-1)[
        ..., list(MOVING_JOINTS)
    ]
    assert torch.allclose(error, direct.mean(-1))


def test_joints_said_to_sit_on_others_do_in_the_skeleton() -> None:
    """Forward kinematics puts 16, 24 on 13, 20 on 19, 23 on 22, 28 on 27, 31 on 30,
    whatever the pose: which is why copying a prediction onto them is exact."""
    positions = expmap_positions(torch.randn(20, 99, dtype=torch.float64))
    for sitting, under in ((16, 13), (24, 13), (20, 19), (23, 22), (28, 27), (31, 30)):
        assert torch.allclose(positions[:, sitting], positions[:, under], atol=1e-9)


def test_mpjpe_of_one_joint_off_counts_it_and_the_joints_on_it_over_32() -> None:
    """The field's procedure by hand: joint 13 off by (3, 4, 0) mm moves 16 and 24 with
    it (they sit on 13): 3 of 32 joints at 5 mm."""
    truth = expmap_positions(torch.randn(2, 7, 99, dtype=torch.float64))
    predicted = truth[..., list(MOVING_JOINTS), :].clone()
    predicted[..., MOVING_JOINTS.index(13), :] += torch.tensor([3.0, 4.0, 0.0], dtype=torch.float64)
    assert torch.allclose(
        field_mpjpe(predicted, truth), torch.full((2, 7), 15 / 32, dtype=torch.float64)
    )


def test_mpjpe_of_a_pose_forecast_is_the_mean_over_all_32_joints() -> None:
    """For forecasts made by forward kinematics (every exp-map or Euler model), the field's
    copy of predicted joints equals the forecast's own 32 joints."""
    generator = torch.Generator().manual_seed(0)
    truth = expmap_positions(torch.randn(3, 5, 99, dtype=torch.float64, generator=generator))
    forecast = expmap_positions(torch.randn(3, 5, 99, dtype=torch.float64, generator=generator))
    every_joint = (forecast - truth).norm(dim=-1).mean(-1)
    assert torch.allclose(field_mpjpe(forecast[..., list(MOVING_JOINTS), :], truth), every_joint)


def test_pictures_are_written_with_every_frame(tmp_path: Path) -> None:
    poses = expmap_positions(0.2 * torch.randn(60, 99, dtype=torch.float64)).numpy()
    strip = save_strip(tmp_path / "strip.png", poses[:50], poses[50:], poses[50:] + 5.0)
    gif = save_animation(tmp_path / "anim.gif", poses[:50], poses[50:], poses[50:] + 5.0)
    assert strip.stat().st_size > 1000 and gif.stat().st_size > 1000
    with Image.open(strip) as image:
        assert image.width > 3 * image.height  # a strip, not a single panel
    with Image.open(gif) as image:
        assert image.n_frames == 60
