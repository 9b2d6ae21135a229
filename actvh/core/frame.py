"""The normalised frame: the one conversion between metres and the network's normalised coordinates.

``x_norm = (x_m - centre_m) * scale`` (``scale`` in 1/metres). The training meshes are normalised with
their bounding box's centre and 2 / its longest side (:meth:`NormFrame.from_mesh`), a camera cloud the
same way (:meth:`NormFrame.from_points`); GPIS uses the mean of its points as the centre. Every place
that converts -- the dataset, the completion, the uncertainty grids, the policies and the planner's
picture, GPIS -- goes through :func:`to_norm` and :func:`to_metres` here, with a :class:`NormFrame` or
any object with ``centre_m`` (3,) and ``scale``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


def to_norm(points_m: np.ndarray, frame) -> np.ndarray:
    """(n, 3) metres -> (n, 3) normalised, ``x_norm = (x_m - frame.centre_m) * frame.scale``."""
    return (np.asarray(points_m, dtype=float) - np.asarray(frame.centre_m, dtype=float)) * float(frame.scale)


def to_metres(points_norm: np.ndarray, frame) -> np.ndarray:
    """(n, 3) normalised -> (n, 3) metres, ``x_m = x_norm / frame.scale + frame.centre_m``."""
    return np.asarray(points_norm, dtype=float) / float(frame.scale) + np.asarray(frame.centre_m, dtype=float)


@dataclass
class NormFrame:
    """Map between metres and the network frame: ``x_norm = (x_m - centre_m) * scale``.

    centre_m : (3,) float, metres.  scale : float, 1/metres.
    """

    centre_m: np.ndarray
    scale: float

    def __post_init__(self) -> None:
        self.centre_m = np.asarray(self.centre_m, dtype=float).reshape(3)
        self.scale = float(self.scale)
        if not (np.isfinite(self.centre_m).all() and np.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"invalid NormFrame: centre_m {self.centre_m}, scale {self.scale}")

    @classmethod
    def from_points(cls, points_m: np.ndarray) -> "NormFrame":
        """Frame of a cloud (n, 3) metres: bounding-box centre, longest side spanning 2."""
        pts = np.asarray(points_m, dtype=float)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        extent = float((hi - lo).max())
        if extent <= 0:
            raise ValueError("cannot normalise a cloud whose points all coincide (zero extent)")
        return cls((lo + hi) / 2.0, 2.0 / extent)

    @classmethod
    def from_mesh(cls, mesh) -> "NormFrame":
        """Frame of a mesh (its ``bounds``, metres): bounding-box centre, longest side spanning 2."""
        return cls.from_points(np.asarray(mesh.bounds, dtype=float))

    def to_norm(self, points_m: np.ndarray) -> np.ndarray:
        """(n, 3) metres -> (n, 3) normalised."""
        return to_norm(points_m, self)

    def to_metres(self, points_norm: np.ndarray) -> np.ndarray:
        """(n, 3) normalised -> (n, 3) metres."""
        return to_metres(points_norm, self)

    def matrix(self) -> np.ndarray:
        """(4, 4) homogeneous transform metres -> normalised frame."""
        T = np.eye(4)
        T[:3, :3] *= self.scale
        T[:3, 3] = -self.scale * self.centre_m
        return T

    def to_dict(self) -> dict[str, Any]:
        return {"centre_m": self.centre_m.tolist(), "scale": self.scale}
