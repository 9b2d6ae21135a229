"""The episode's point cloud: camera points with estimated normals plus touch discs.

Protocol: "A touch adds a disc of points of radius 6 mm (25 rings, about 7.5 % as many points as
the cloud), +-0.5 mm noise, normals = minus the approach direction." and "Cloud normals for the
input: estimated from the cloud and oriented consistently."

* :func:`touch_disc` -- the disc, perpendicular to the approach, centred on the contact;
  the point count is ``fraction`` times the *camera* cloud's size, so every touch adds the same
  number; the noise is uniform in [-noise, +noise] on each coordinate;
* the camera points' normals come from :func:`actvh.igr.estimate_normals` (Open3D, oriented
  towards the camera: a single view sees only surfaces that face it);
* :func:`write_cloud` / :func:`read_cloud` -- PLY with normals (world frame, metres); read completely
  (:mod:`actvh.core.files`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from actvh.core.files import read_cloud as read_whole_cloud

DEFAULTS = {"radius_m": 0.006, "rings": 25, "fraction": 0.075, "noise_m": 0.0005, "min_points": 26}


def touch_disc(contact_m: np.ndarray, approach: np.ndarray, n_points: int, rng: np.random.Generator,
               radius_m: float = 0.006, rings: int = 25, noise_m: float = 0.0005):
    """Points of a touch: a disc of ``rings`` concentric rings around the contact.

    contact_m : (3,) metres, the perceived contact; approach : (3,) direction of the finger's
    motion (normalised here). n_points : total points (>= rings + 1); one at the centre, the
    rest spread over the rings in proportion to their radius (ring i has radius
    ``radius_m * i / rings``), each ring starting at a random angle.
    Returns ``points (n_points, 3)`` metres (plus uniform noise of +-``noise_m`` per coordinate)
    and ``normals (n_points, 3)``, all equal to minus the unit approach.
    """
    contact_m = np.asarray(contact_m, dtype=float).reshape(3)
    a = np.asarray(approach, dtype=float).reshape(3)
    a = a / np.linalg.norm(a)
    n_points = int(n_points)
    if n_points < rings + 1:
        raise ValueError(f"a touch disc of {rings} rings needs at least {rings + 1} points, got {n_points}")
    # orthonormal basis (e1, e2) of the disc plane
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(a, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    radii = radius_m * np.arange(1, rings + 1) / rings
    rest = n_points - 1
    counts = np.maximum(1, np.floor(rest * radii / radii.sum())).astype(int)
    while counts.sum() < rest:  # hand out the remainder to the outer rings
        counts[-1 - (counts.sum() % rings)] += 1
    while counts.sum() > rest:
        counts[np.argmax(counts)] -= 1
    pts = [np.zeros((1, 2))]
    for r, c in zip(radii, counts):
        phi = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(c) / c
        pts.append(np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1))
    uv = np.concatenate(pts)
    points = contact_m + uv[:, :1] * e1 + uv[:, 1:] * e2
    points = points + rng.uniform(-noise_m, noise_m, size=points.shape)
    normals = np.tile(-a, (len(points), 1))
    return points, normals


def disc_size(n_camera_points: int, fraction: float = 0.075, min_points: int = 26) -> int:
    """Points per touch disc: ``round(fraction * n_camera_points)``, at least ``min_points``."""
    return max(int(min_points), int(round(fraction * n_camera_points)))


def write_cloud(path: str | Path, points_m: np.ndarray, normals_m: np.ndarray) -> None:
    """Write a PLY (binary) with ``x y z nx ny nz`` as float64 (metres, world frame)."""
    import open3d as o3d

    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points_m, dtype=float)))
    pcd.normals = o3d.utility.Vector3dVector(np.asarray(normals_m, dtype=float))
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    if not o3d.io.write_point_cloud(str(path), pcd, write_ascii=False):
        raise OSError(f"could not write point cloud {path}")


def read_cloud(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a PLY written by :func:`write_cloud`: ``points (n, 3)``, ``normals (n, 3)``, completely
    (:func:`actvh.core.files.read_cloud`: a truncated file or one without normals raises
    :class:`actvh.core.files.DamagedFile` naming it)."""
    if not Path(path).is_file():
        raise FileNotFoundError(f"point cloud {path} does not exist")
    return read_whole_cloud(path)
