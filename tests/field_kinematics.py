"""Later work's forward kinematics, transcribed for the tests from its authors' code
(HisRepItself's and siMLPe's ``fkl_torch`` and ``expmap2rotmat_torch``, with their
``_some_variables`` skeleton), in numpy: an anchor outside ``motionlab.evaluation``."""

from __future__ import annotations

import numpy as np

#: The release's skeleton as later work's forward kinematics has it (HisRepItself's and
#: siMLPe's ``_some_variables``): each joint's parent (-1: the root) and bone offset (mm).
FIELD_PARENTS = [-1, 0, 1, 2, 3, 4, 0, 6, 7, 8, 9, 0, 11, 12, 13, 14, 12, 16, 17, 18, 19, 20,
                 19, 22, 12, 24, 25, 26, 27, 28, 27, 30]  # fmt: skip
FIELD_OFFSETS = {  # the joints not listed sit on their parent (offset 0)
    1: (-132.948591, 0, 0), 2: (0, -442.894612, 0), 3: (0, -454.206447, 0),
    4: (0, 0, 162.767078), 5: (0, 0, 74.999437), 6: (132.948826, 0, 0),
    7: (0, -442.894413, 0), 8: (0, -454.20659, 0), 9: (0, 0, 162.767426),
    10: (0, 0, 74.999948), 11: (0, 0.1, 0), 12: (0, 233.383263, 0), 13: (0, 257.077681, 0),
    14: (0, 121.134938, 0), 15: (0, 115.002227, 0), 16: (0, 257.077681, 0),
    17: (0, 151.034226, 0), 18: (0, 278.882773, 0), 19: (0, 251.733451, 0),
    21: (0, 0, 99.999627), 22: (0, 100.000188, 0), 24: (0, 257.077681, 0),
    25: (0, 151.031437, 0), 26: (0, 278.892924, 0), 27: (0, 251.72868, 0),
    29: (0, 0, 99.999888), 30: (0, 137.499922, 0),
}  # fmt: skip


def field_rotation(r: np.ndarray) -> np.ndarray:
    """(n, 3) exp-maps -> (n, 3, 3), as later work's ``expmap2rotmat_torch`` writes
    Rodrigues' formula: unit axis over (theta + 1e-7), skew matrix K, I + sin K + (1-cos) K^2."""
    theta = np.linalg.norm(r, axis=1)
    x, y, z = (r / (theta + 1e-7)[:, None]).T
    k = np.zeros((len(r), 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -z, y, -x
    k = k - k.transpose(0, 2, 1)
    s, c = np.sin(theta)[:, None, None], np.cos(theta)[:, None, None]
    return np.eye(3) + s * k + (1 - c) * k @ k


def field_positions(poses: np.ndarray) -> np.ndarray:
    """(n, 99) raw exp-map frames -> (n, 32, 3) joint positions in mm, as later work's
    ``fkl_torch`` computes them: the root's rotation and translation unused; a joint whose
    parent is not the root gets rotation R_local R_parent and position offset R_parent +
    position_parent (row vectors); the root's children stay at their offsets."""
    rotations = field_rotation(poses[:, 3:].reshape(-1, 3)).reshape(len(poses), 32, 3, 3)
    positions = np.zeros((len(poses), 32, 3))
    for joint, offset in FIELD_OFFSETS.items():
        positions[:, joint] = offset
    for joint in range(1, 32):
        parent = FIELD_PARENTS[joint]
        if parent > 0:
            rotations[:, joint] = rotations[:, joint] @ rotations[:, parent]
            positions[:, joint] = positions[0, joint] @ rotations[:, parent] + positions[:, parent]
    return positions
