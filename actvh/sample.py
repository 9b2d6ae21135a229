"""Area-uniform samples on a mesh surface: the one sampler of the dataset and the metrics.

:func:`sample_surface` draws with ``trimesh.sample.sample_surface`` from
``np.random.default_rng(seed)``, so an int seed gives the same points as passing it to trimesh
itself (the authors' ``distance_utils`` call). The dataset casts the samples to float32
(:func:`actvh.dataset.rotated_samples`); the Chamfer distance uses the float64 points
(:func:`actvh.metrics.chamfer_mm`).
"""

from __future__ import annotations

import numpy as np
import trimesh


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
    rng = np.random.default_rng(seed)
    points, face_index = trimesh.sample.sample_surface(mesh, int(count), seed=rng)
    return np.asarray(points, dtype=float), mesh.face_normals[face_index]
