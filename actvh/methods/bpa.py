"""Ball pivoting (Open3D), as the authors ran it.

Radius ``r = radius_factor * mean nearest-neighbour distance`` of the full cloud; the cloud is then
halved (every 2nd point) until at most ``max_points`` remain; radii ``r * radii`` (r and 2r).
"""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.methods import MethodFailed, from_open3d, open3d_cloud

DEFAULTS = {"radius_factor": 3.0, "radii": [1.0, 2.0], "max_points": 7000}
CLOUD_ONLY = True  # Open3D's ball pivoting is deterministic: a repeated cloud reuses its result


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict) -> trimesh.Trimesh:
    """points_m (n, 3) metres, normals_m (n, 3) unit -> mesh in metres."""
    import open3d as o3d

    pcd = open3d_cloud(points_m, normals_m)
    if len(points_m) < 3:
        raise MethodFailed(f"ball pivoting needs at least 3 points, got {len(points_m)}")
    r = float(params["radius_factor"]) * float(np.mean(pcd.compute_nearest_neighbor_distance()))
    if not r > 0:
        raise MethodFailed("mean nearest-neighbour distance is zero")
    while len(pcd.points) > int(params["max_points"]):
        pcd = pcd.uniform_down_sample(2)
    radii = o3d.utility.DoubleVector([r * float(f) for f in params["radii"]])
    mesh = o3d.geometry.TriangleMesh.create_from_point_cloud_ball_pivoting(pcd, radii)
    return from_open3d(mesh)
