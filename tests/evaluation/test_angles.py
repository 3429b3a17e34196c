"""Rotation conversions against known rotations and a scalar port of the official code."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from motionlab.evaluation.angles import (
    expmap_to_euler,
    expmap_to_rotmat,
    poses_to_euler,
    rotmat_to_euler,
)


def rot_x(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def euler_convention(e1: float, e2: float, e3: float) -> np.ndarray:
    """The rotation whose RotMat2Euler angles are (e1, e2, e3): (Rz(e3) Ry(e2) Rx(e1))^T."""
    return (rot_z(e3) @ rot_y(e2) @ rot_x(e1)).T


def official_expmap2rotmat(r: np.ndarray) -> np.ndarray:
    """Scalar transcription of the SRNN/Martinez Rodrigues formula, for comparison."""
    theta = np.linalg.norm(r)
    r0 = r / (theta + np.finfo(np.float32).eps)
    k = np.array([[0, -r0[2], r0[1]], [r0[2], 0, -r0[0]], [-r0[1], r0[0], 0]])
    return np.eye(3) + np.sin(theta) * k + (1 - np.cos(theta)) * k @ k


def official_rotmat2euler(R: np.ndarray) -> np.ndarray:
    """Scalar transcription of RotMat2Euler (SRNN code), including the gimbal case."""
    if R[0, 2] == 1 or R[0, 2] == -1:
        e3 = 0.0
        delta = np.arctan2(R[0, 1], R[0, 2])
        if R[0, 2] == -1:
            e2, e1 = np.pi / 2, e3 + delta
        else:
            e2, e1 = -np.pi / 2, -e3 + delta
    else:
        e2 = -np.arcsin(R[0, 2])
        e1 = np.arctan2(R[1, 2] / np.cos(e2), R[2, 2] / np.cos(e2))
        e3 = np.arctan2(R[0, 1] / np.cos(e2), R[0, 0] / np.cos(e2))
    return np.array([e1, e2, e3])


def t(x) -> torch.Tensor:
    return torch.as_tensor(np.asarray(x, dtype=np.float64))


def test_identity() -> None:
    assert torch.allclose(expmap_to_rotmat(t([0, 0, 0])), torch.eye(3, dtype=torch.float64))
    assert torch.equal(expmap_to_euler(t([0, 0, 0])), t([0, 0, 0]))


@pytest.mark.parametrize(("axis", "rotation"), [(0, rot_x), (1, rot_y), (2, rot_z)])
def test_quarter_turn_about_each_axis(axis: int, rotation) -> None:
    expmap = np.zeros(3)
    expmap[axis] = math.pi / 2
    # the official float32 epsilon in the divisor shifts entries by ~1.5e-7
    assert np.allclose(expmap_to_rotmat(t(expmap)).numpy(), rotation(math.pi / 2), atol=1e-6)


def test_small_angle_is_nearly_identity() -> None:
    R = expmap_to_rotmat(t([1e-9, -2e-9, 3e-9])).numpy()
    assert np.allclose(R, np.eye(3), atol=1e-8)


def test_angle_near_pi() -> None:
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    angle = math.pi - 1e-6
    R = expmap_to_rotmat(t(axis * angle)).numpy()
    # a rotation by ~pi maps the axis to itself and is orthonormal
    assert np.allclose(R @ axis, axis, atol=1e-6)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-6)
    assert np.isclose(np.trace(R), 1 + 2 * math.cos(angle), atol=1e-6)
    assert np.isclose(np.trace(R), -1.0, atol=1e-5)


def test_euler_round_trip() -> None:
    rng = np.random.default_rng(0)
    angles = rng.uniform([-math.pi, -1.5, -math.pi], [math.pi, 1.5, math.pi], size=(200, 3))
    matrices = np.stack([euler_convention(*a) for a in angles])
    assert np.allclose(rotmat_to_euler(t(matrices)).numpy(), angles, atol=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_gimbal_branch(sign: float) -> None:
    # R[0, 2] exactly +-1: the third angle is set to 0 and the first takes the rest
    a = 0.3
    R = np.array([[0.0, math.sin(a), sign], [0.0, math.cos(a), 0.0], [-sign, 0.0, 0.0]])
    e = rotmat_to_euler(t(R)).numpy()
    assert e[2] == 0.0
    assert e[1] == pytest.approx(-sign * math.pi / 2)
    assert e[0] == pytest.approx(math.atan2(math.sin(a), sign))
    assert np.all(np.isfinite(e))


def test_batch_equals_one_by_one_official() -> None:
    rng = np.random.default_rng(1)
    expmaps = rng.normal(scale=1.5, size=(5, 7, 3))
    expmaps[0, 0] = 0.0
    batched = expmap_to_euler(t(expmaps)).numpy()
    for index in np.ndindex(expmaps.shape[:2]):
        one = official_rotmat2euler(official_expmap2rotmat(expmaps[index]))
        assert np.allclose(batched[index], one, atol=1e-12), index


def test_poses_keep_translation_and_convert_every_joint() -> None:
    rng = np.random.default_rng(2)
    poses = rng.normal(size=(4, 99))
    euler = poses_to_euler(t(poses)).numpy()
    assert np.array_equal(euler[:, :3], poses[:, :3])
    for j in range(32):
        cols = slice(3 + 3 * j, 6 + 3 * j)
        expected = official_rotmat2euler(official_expmap2rotmat(poses[1, cols]))
        assert np.allclose(euler[1, cols], expected, atol=1e-12)
