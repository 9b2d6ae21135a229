"""The 16 axis-aligned rotations of the training data (protocol: multiples of 90
degrees about x, y, z, and pairs of them).

A rotation is named by a label such as ``"y90"`` or ``"x90z90"`` (applied left to
right: first about x, then about z, both about the fixed world axes). ``"r0"`` is the
identity.
"""

from __future__ import annotations

import re

import numpy as np

# identity, the nine single-axis rotations, then six ordered pairs of turns that differ from
# those and from each other (of the 24 rotations of a cube, 14 are not single-axis turns).
TRAINING_ROTATIONS: tuple[str, ...] = (
    "r0",
    "x90", "x180", "x270",
    "y90", "y180", "y270",
    "z90", "z180", "z270",
    "x90y90", "x90y270", "x270y90", "x270y270", "x90z90", "x270z90",
)

_TOKEN = re.compile(r"([xyz])(90|180|270)")


def axis_rotation(axis: str, degrees: int) -> np.ndarray:
    """(3, 3) exact rotation matrix for a multiple of 90 degrees about a world axis."""
    if degrees % 90:
        raise ValueError(f"rotation of {degrees} degrees is not a multiple of 90")
    k = (degrees // 90) % 4
    c, s = [1, 0, -1, 0][k], [0, 1, 0, -1][k]
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=float)
    if axis == "z":
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=float)
    raise ValueError(f"unknown rotation axis {axis!r}; expected x, y or z")


def rotation_matrix(label: str) -> np.ndarray:
    """(3, 3) matrix of a rotation label (``"r0"``, ``"y90"``, ``"x90z90"``, ...)."""
    if label in ("r0", ""):
        return np.eye(3)
    tokens = _TOKEN.findall(label)
    if not tokens or "".join(a + d for a, d in tokens) != label:
        raise ValueError(
            f"rotation label {label!r} is not valid: expected 'r0' or axis/angle pairs such as 'y90' or 'x90z180'"
        )
    R = np.eye(3)
    for axis, deg in tokens:
        R = axis_rotation(axis, int(deg)) @ R
    return R
