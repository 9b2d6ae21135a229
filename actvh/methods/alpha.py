"""Alpha shape (Open3D). The protocol's alpha is 1.0 m, which for table-top objects is the convex hull
in effect; ``method_params: {alpha_3cm: {module: alpha, alpha: 0.03}}`` runs a tighter one as well."""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.methods import MethodFailed, from_open3d, open3d_cloud

DEFAULTS = {"alpha": 1.0}
CLOUD_ONLY = True  # Open3D's alpha shape is deterministic: a repeated cloud reuses its result


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict) -> trimesh.Trimesh:
    """points_m (n, 3) metres -> mesh in metres (normals unused)."""
    import open3d as o3d

    if len(points_m) < 4:
        raise MethodFailed(f"alpha shape needs at least 4 points, got {len(points_m)}")
    pcd = open3d_cloud(points_m)
    try:
        tetra, pt_map = o3d.geometry.TetraMesh.create_from_point_cloud(pcd)
        mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_alpha_shape(
            pcd, float(params["alpha"]), tetra, pt_map)
    except RuntimeError as err:
        raise MethodFailed(f"alpha shape failed: {err}") from err
    return from_open3d(mesh)
