"""Rotation conversions of the official evaluation, batched over any leading shape.

These follow the SRNN/Martinez numpy code operation for operation (Rodrigues with the
float32 epsilon in the divisor; RotMat2Euler with its gimbal-lock branch), so errors
computed here equal theirs to float64 rounding.
"""

from __future__ import annotations

import math

import numpy as np
import torch

#: The epsilon the official Rodrigues formula adds to the angle before dividing by it.
_EPS32 = float(np.finfo(np.float32).eps)


def _skew(axis: torch.Tensor) -> torch.Tensor:
    """(..., 3) vectors -> (..., 3, 3) cross-product matrices."""
    x, y, z = axis.unbind(-1)
    zero = torch.zeros_like(x)
    return torch.stack(
        [
            torch.stack([zero, -z, y], -1),
            torch.stack([z, zero, -x], -1),
            torch.stack([-y, x, zero], -1),
        ],
        -2,
    )


def expmap_to_rotmat(expmap: torch.Tensor) -> torch.Tensor:
    """(..., 3) exponential maps -> (..., 3, 3) rotation matrices (Rodrigues' formula)."""
    theta = torch.linalg.vector_norm(expmap, dim=-1, keepdim=True)
    k = _skew(expmap / (theta + _EPS32))
    theta = theta.unsqueeze(-1)
    eye = torch.eye(3, dtype=expmap.dtype, device=expmap.device)
    return eye + torch.sin(theta) * k + (1 - torch.cos(theta)) * (k @ k)


def rotmat_to_euler(rotmat: torch.Tensor) -> torch.Tensor:
    """(..., 3, 3) rotation matrices -> (..., 3) Euler angles, RotMat2Euler convention.

    When R[0, 2] is exactly +-1 (gimbal lock) the third angle is set to 0 and the first
    absorbs the rotation, as the SRNN code does. The arcsine argument is clamped to
    [-1, 1] so that rounding cannot produce NaN (the official code would).
    """
    r00, r01, r02 = rotmat[..., 0, 0], rotmat[..., 0, 1], rotmat[..., 0, 2]
    r12, r22 = rotmat[..., 1, 2], rotmat[..., 2, 2]
    e2 = -torch.asin(r02.clamp(-1.0, 1.0))
    cos_e2 = torch.cos(e2)
    e1 = torch.atan2(r12 / cos_e2, r22 / cos_e2)
    e3 = torch.atan2(r01 / cos_e2, r00 / cos_e2)

    lock_plus, lock_minus = r02 == 1, r02 == -1
    locked = lock_plus | lock_minus
    delta = torch.atan2(r01, r02)
    e1 = torch.where(locked, delta, e1)
    e2 = torch.where(lock_minus, torch.full_like(e2, math.pi / 2), e2)
    e2 = torch.where(lock_plus, torch.full_like(e2, -math.pi / 2), e2)
    e3 = torch.where(locked, torch.zeros_like(e3), e3)
    return torch.stack([e1, e2, e3], -1)


def expmap_to_euler(expmap: torch.Tensor) -> torch.Tensor:
    """(..., 3) exponential maps -> (..., 3) Euler angles."""
    return rotmat_to_euler(expmap_to_rotmat(expmap))


def poses_to_euler(poses: torch.Tensor) -> torch.Tensor:
    """(..., 99) exp-map poses -> (..., 99) with all 32 joint triplets in Euler angles.

    Columns 0..2 (global translation) are kept as they are.
    """
    joints = poses[..., 3:].reshape(*poses.shape[:-1], -1, 3)
    euler = expmap_to_euler(joints).reshape(*poses.shape[:-1], -1)
    return torch.cat([poses[..., :3], euler], dim=-1)


def _axis_rotation(angle: torch.Tensor, axis: int) -> torch.Tensor:
    """(...,) angles -> (..., 3, 3) right-handed rotations about x (0), y (1) or z (2)."""
    c, s = torch.cos(angle), torch.sin(angle)
    one, zero = torch.ones_like(angle), torch.zeros_like(angle)
    rows = {
        0: [[one, zero, zero], [zero, c, -s], [zero, s, c]],
        1: [[c, zero, s], [zero, one, zero], [-s, zero, c]],
        2: [[c, -s, zero], [s, c, zero], [zero, zero, one]],
    }[axis]
    return torch.stack([torch.stack(r, -1) for r in rows], -2)


def euler_to_rotmat(euler: torch.Tensor) -> torch.Tensor:
    """(..., 3) Euler angles -> (..., 3, 3): the inverse of :func:`rotmat_to_euler`.

    RotMat2Euler's angles (e1, e2, e3) describe R = (Rz(e3) Ry(e2) Rx(e1))^T. Needed to
    place poses forecast in Euler space (the running averages) on the skeleton.
    """
    e1, e2, e3 = euler.unbind(-1)
    rotation = _axis_rotation(e3, 2) @ _axis_rotation(e2, 1) @ _axis_rotation(e1, 0)
    return rotation.transpose(-1, -2)
