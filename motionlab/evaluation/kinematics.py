"""Forward kinematics of the Human3.6M skeleton, batched over windows and frames.

Row-vector convention of the official code: a joint's global rotation is R_j G_parent,
its position offset_j G_parent + position_parent; the root adds the global translation.
The loop runs over the 32 joints (parents first), never over frames.
"""

from __future__ import annotations

import torch

from motionlab.data.h36m import GLOBAL_COLUMNS
from motionlab.data.skeleton import MOVING_JOINTS, OFFSETS, PARENTS, SITS_ON
from motionlab.evaluation.angles import euler_to_rotmat, expmap_to_rotmat


def positions_from_rotations(rotations: torch.Tensor, translation: torch.Tensor) -> torch.Tensor:
    """(..., 32, 3, 3) local rotations and (..., 3) root translation -> (..., 32, 3) mm."""
    offsets = torch.tensor(OFFSETS, dtype=rotations.dtype, device=rotations.device)
    global_rotations: list[torch.Tensor] = []
    positions: list[torch.Tensor] = []
    for joint, parent in enumerate(PARENTS):
        local = rotations[..., joint, :, :]
        if parent < 0:
            global_rotations.append(local)
            positions.append(offsets[joint] + translation)
            continue
        parent_rotation = global_rotations[parent]
        positions.append((offsets[joint] @ parent_rotation) + positions[parent])
        global_rotations.append(local @ parent_rotation)
    return torch.stack(positions, dim=-2)


def _without_global_motion(poses: torch.Tensor) -> torch.Tensor:
    poses = poses.clone()
    poses[..., :GLOBAL_COLUMNS] = 0
    return poses


def expmap_positions(poses: torch.Tensor, zero_global: bool = True) -> torch.Tensor:
    """(..., 99) exp-map poses -> (..., 32, 3) joint positions in mm."""
    if zero_global:
        poses = _without_global_motion(poses)
    joints = poses[..., 3:].reshape(*poses.shape[:-1], 32, 3)
    return positions_from_rotations(expmap_to_rotmat(joints), poses[..., :3])


def euler_positions(poses: torch.Tensor, zero_global: bool = True) -> torch.Tensor:
    """(..., 99) Euler-angle poses (as the protocol compares them) -> (..., 32, 3) mm."""
    if zero_global:
        poses = _without_global_motion(poses)
    joints = poses[..., 3:].reshape(*poses.shape[:-1], 32, 3)
    return positions_from_rotations(euler_to_rotmat(joints), poses[..., :3])


def moving_joint_error(predicted_moving: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean position error (mm) over the 22 moving joints: (..., 22, 3) predicted moving
    joints and (..., 32, 3) true joints -> (...)."""
    difference = predicted_moving - target[..., list(MOVING_JOINTS), :].to(predicted_moving.dtype)
    return torch.linalg.vector_norm(difference, dim=-1).mean(dim=-1)


def field_mpjpe(predicted_moving: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """The field's MPJPE (mm) at each frame, as later work's test code computes it:
    (..., 22, 3) predicted moving joints and (..., 32, 3) true joints -> (...).

    The 22 predictions are written into a copy of the truth's 32 joints, each joint that
    sits on another takes that joint's prediction, the 4 fixed joints keep the truth, and
    the distance is averaged over all 32 joints (so it is the 22-joint error x 22/32 plus
    the copied joints' share).
    """
    dtype = torch.promote_types(predicted_moving.dtype, target.dtype)
    target = target.to(dtype)
    completed = complete_skeleton(predicted_moving.to(dtype), target)
    return torch.linalg.vector_norm(completed - target, dim=-1).mean(dim=-1)


def complete_skeleton(predicted_moving: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """(..., 22, 3) predicted moving joints -> (..., 32, 3): written into a copy of the
    truth's 32 joints, each joint that sits on another given that joint's prediction."""
    completed = target.clone().to(predicted_moving.dtype)
    completed[..., list(MOVING_JOINTS), :] = predicted_moving
    sitting, under = zip(*SITS_ON.items(), strict=True)
    completed[..., list(sitting), :] = completed[..., list(under), :]
    return completed


def position_error(predicted: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean position error (mm) over the 22 moving joints of two Euler pose sequences,
    global translation and rotation removed first: (B, T, 99) x2 -> (B, T)."""
    moving = euler_positions(predicted)[..., list(MOVING_JOINTS), :]
    return moving_joint_error(moving, euler_positions(target))
