"""The Human3.6M skeleton of the exp-map release: parents and bone offsets (mm).

Facts of the release (the official code's kinematics module), not paper numbers.
"""

from __future__ import annotations

#: Parent of each of the 32 joints (-1: the root). Parents come before their children.
PARENTS: tuple[int, ...] = (
    -1,
    0,
    1,
    2,
    3,
    4,
    0,
    6,
    7,
    8,
    9,
    0,
    11,
    12,
    13,
    14,
    12,
    16,
    17,
    18,
    19,
    20,
    19,
    22,
    12,
    24,
    25,
    26,
    27,
    28,
    27,
    30,
)

#: Offset of each joint from its parent, in millimetres (x, y, z).
OFFSETS: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.0, 0.0),
    (-132.948591, 0.0, 0.0),
    (0.0, -442.894612, 0.0),
    (0.0, -454.206447, 0.0),
    (0.0, 0.0, 162.767078),
    (0.0, 0.0, 74.999437),
    (132.948826, 0.0, 0.0),
    (0.0, -442.894413, 0.0),
    (0.0, -454.20659, 0.0),
    (0.0, 0.0, 162.767426),
    (0.0, 0.0, 74.999948),
    (0.0, 0.1, 0.0),
    (0.0, 233.383263, 0.0),
    (0.0, 257.077681, 0.0),
    (0.0, 121.134938, 0.0),
    (0.0, 115.002227, 0.0),
    (0.0, 257.077681, 0.0),
    (0.0, 151.034226, 0.0),
    (0.0, 278.882773, 0.0),
    (0.0, 251.733451, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 99.999627),
    (0.0, 100.000188, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 257.077681, 0.0),
    (0.0, 151.031437, 0.0),
    (0.0, 278.892924, 0.0),
    (0.0, 251.72868, 0.0),
    (0.0, 0.0, 0.0),
    (0.0, 0.0, 99.999888),
    (0.0, 137.499922, 0.0),
    (0.0, 0.0, 0.0),
)

#: Joints that do not move once global motion is removed: root, hips, spine base.
FIXED_JOINTS: tuple[int, ...] = (0, 1, 6, 11)
#: Joints that sit exactly on another joint (zero offset, or the same offset from the same
#: parent), and the joint each sits on.
SITS_ON: dict[int, int] = {16: 13, 20: 19, 23: 22, 24: 13, 28: 27, 31: 30}
#: The 22 joints that move once global motion is removed: the ones 3D models predict.
MOVING_JOINTS: tuple[int, ...] = tuple(
    j for j in range(32) if j not in FIXED_JOINTS and j not in SITS_ON
)
