"""Convex hull of the cloud (Qhull through trimesh; the same hull as Open3D's compute_convex_hull)."""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.methods import MethodFailed

DEFAULTS: dict = {}
CLOUD_ONLY = True  # Qhull is deterministic: a repeated cloud reuses its result


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict) -> trimesh.Trimesh:
    """points_m (n, 3) metres -> closed convex mesh in metres (normals unused)."""
    pts = np.asarray(points_m, dtype=float)
    if len(pts) < 4:
        raise MethodFailed(f"convex hull needs at least 4 points, got {len(pts)}")
    try:
        return trimesh.convex.convex_hull(pts)
    except Exception as err:  # Qhull: coplanar or degenerate input
        raise MethodFailed(f"convex hull failed: {str(err).splitlines()[0]}") from err
