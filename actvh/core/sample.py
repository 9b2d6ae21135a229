"""Area-uniform samples on a mesh surface: the one sampler of the dataset and the metrics.

:func:`sample_surface` draws with ``trimesh.sample.sample_surface`` from
``np.random.default_rng(seed)``, so an int seed gives the same points as passing it to trimesh
itself (the authors' ``distance_utils`` call). The dataset casts the samples to float32
(:func:`actvh.data.dataset.rotated_samples`); the Chamfer distance uses the float64 points alone
(:func:`sample_points`, :func:`actvh.core.metrics.chamfer_mm`).
"""

from __future__ import annotations

import numpy as np
import trimesh


def _draw(mesh: trimesh.Trimesh, count: int, seed) -> tuple[np.ndarray, np.ndarray]:
    """(points (count, 3) float64, face index (count,)) drawn from ``np.random.default_rng(seed)``."""
    points, face_index = trimesh.sample.sample_surface(mesh, int(count), seed=np.random.default_rng(seed))
    return np.asarray(points, dtype=float), face_index


def sample_points(mesh: trimesh.Trimesh, count: int, seed: int | np.random.Generator = 0) -> np.ndarray:
    """The points (count, 3) float64 of :func:`sample_surface` alone (the same draws), without
    computing the mesh's face normals: what the Chamfer distance needs."""
    return _draw(mesh, count, seed)[0]


def sample_surface(mesh: trimesh.Trimesh, count: int,
                   seed: int | np.random.Generator = 0) -> tuple[np.ndarray, np.ndarray]:
    """``count`` points uniformly on the surface (area-weighted) and the normals of their faces.

    Args:
        mesh: the mesh, any units (the points come in the same units).
        count: number of samples.
        seed: an int or a ``np.random.Generator`` (``np.random.default_rng(seed)`` draws).

    Returns:
        ``points (count, 3)`` float64 and unit outward ``normals (count, 3)`` float64 (the face
        normal of each sample's face).
    """
    points, face_index = _draw(mesh, count, seed)
    return points, mesh.face_normals[face_index]
