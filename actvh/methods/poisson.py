"""Screened Poisson reconstruction (Open3D): depth 8, scale 1.1, cropped to the cloud's bounding box."""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.methods import MethodFailed, from_open3d, open3d_cloud

DEFAULTS = {"depth": 8, "width": 0, "scale": 1.1, "linear_fit": False, "crop": True}
CLOUD_ONLY = True  # deterministic on one thread (n_threads=1 below): a repeated cloud reuses its result


def reconstruct(points_m: np.ndarray, normals_m: np.ndarray, params: dict) -> trimesh.Trimesh:
    """points_m (n, 3) metres, normals_m (n, 3) unit outward -> mesh in metres."""
    import open3d as o3d

    if len(points_m) < 4:
        raise MethodFailed(f"Poisson needs at least 4 points, got {len(points_m)}")
    pcd = open3d_cloud(points_m, normals_m)
    mesh, _ = o3d.geometry.TriangleMesh.create_from_point_cloud_poisson(
        pcd, depth=int(params["depth"]), width=float(params["width"]), scale=float(params["scale"]),
        linear_fit=bool(params["linear_fit"]), n_threads=1)  # more threads: a different mesh on every run
    if params["crop"]:
        mesh = mesh.crop(pcd.get_axis_aligned_bounding_box())
    return from_open3d(mesh)
