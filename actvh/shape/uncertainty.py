"""Uncertainty of the shape completion and the Act-VH choice of the next touch.

Protocol ("Uncertainty and the next touch"):

* every shape sample is voxelised at R^3 (R = 40) over [-bounds, bounds]^3 of the normalised
  frame; the uncertainty is the per-voxel variance of the samples' occupancy
  (:func:`occupancy_variance`);
* candidates are the voxels with the maximum variance that are occupied in the reconstruction
  (:func:`candidate_voxels`);
* candidates are clustered with MeanShift, bandwidth 2 voxels (:func:`cluster_voxels`, a
  vectorised flat-kernel MeanShift equal to scikit-learn's with bin seeding, 10x faster here);
* a cluster's score is ``(size + far-side bonus) / flatness``, where flatness is the sum of the
  pairwise angles (radians) between the normals of the 10 mesh faces nearest the cluster
  (:func:`flatness`); flat, large, far clusters come first;
* the touch goes to the reconstruction surface point nearest the cluster centre, approaching
  along minus the mean normal of those 10 faces (:func:`rank_clusters`).

Skipping clusters near earlier touches and unreachable ones is the policy's job
(:mod:`actvh.policies.actvh`).

Choices of this implementation, documented in docs/episodes.md:

* the flatness in the denominator gets ``flatness_floor`` (1 rad) added so that a perfectly flat
  cluster (all ten normals equal, flatness 0) does not divide by zero and size still matters;
* the far-side bonus is ``far_side_bonus`` voxels (default 10) added to the size of a cluster
  whose centre lies beyond the reconstruction's centre as seen from the camera;
* when the samples agree everywhere inside the reconstruction (maximum variance 0), the
  candidates are the reconstruction's surface voxels, so a step still proposes touches.

Voxel (i, j, k) has its centre at ``-bounds + (idx + 0.5) * 2 * bounds / R`` on axes x, y, z.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from actvh.core.frame import to_metres

#: Settings of the Act-VH choice (config ``episodes.actvh``), protocol values.
DEFAULTS = {
    "bandwidth_voxels": 2.0,
    "n_faces": 10,
    "far_side_bonus": 10.0,
    "flatness_floor": 1.0,
    "variance_rtol": 1e-6,
}


def voxel_size(resolution: int, bounds: float) -> float:
    """Edge length of a voxel, normalised units."""
    return 2.0 * bounds / resolution


def voxel_centres(indices: np.ndarray, resolution: int, bounds: float) -> np.ndarray:
    """(n, 3) int voxel indices -> (n, 3) float centres in the normalised frame."""
    indices = np.asarray(indices, dtype=float).reshape(-1, 3)
    return -bounds + (indices + 0.5) * voxel_size(resolution, bounds)


def occupancy_variance(grids: np.ndarray) -> np.ndarray:
    """Per-voxel variance of occupancy across shape samples.

    grids : (S, R, R, R) bool (or 0/1) occupancy of S shape samples, S >= 1.
    Returns (R, R, R) float64 in [0, 0.25]: ``p (1 - p)`` with ``p`` the fraction of samples that
    occupy the voxel (population variance).
    """
    grids = np.asarray(grids)
    if grids.ndim != 4 or grids.shape[0] < 1:
        raise ValueError(f"occupancy grids must be (S, R, R, R) with S >= 1, got shape {grids.shape}")
    p = grids.astype(np.float64).mean(axis=0)
    return p * (1.0 - p)


def surface_voxels(occupied: np.ndarray) -> np.ndarray:
    """(R, R, R) bool: occupied voxels with at least one empty 6-neighbour (or on the grid border)."""
    occupied = np.asarray(occupied, dtype=bool)
    inner = ndimage.binary_erosion(occupied, structure=ndimage.generate_binary_structure(3, 1),
                                   border_value=0)
    return occupied & ~inner


def variance_levels(variance: np.ndarray, occupied: np.ndarray) -> list[float]:
    """The distinct positive variances of the occupied voxels, largest first (with S samples at most
    ``S // 2`` levels: ``j (S - j) / S^2``)."""
    v = np.asarray(variance, dtype=float)[np.asarray(occupied, dtype=bool)]
    v = v[np.isfinite(v) & (v > 0)]
    return sorted({float(x) for x in np.round(v, 9)}, reverse=True)


def candidate_voxels(variance: np.ndarray, occupied: np.ndarray, rtol: float = 1e-6,
                     level: float | None = None) -> tuple[np.ndarray, float]:
    """Voxels of maximum variance that are occupied in the reconstruction.

    variance : (R, R, R) float; occupied : (R, R, R) bool (the reconstruction).
    level : None (the maximum variance over the occupied voxels) or a lower variance: the occupied
    voxels of at least that variance (:func:`variance_levels`; the policy's fallback).
    Returns ``(indices (n, 3) int, max_variance)``. When the maximum variance over the occupied
    voxels is 0 (or ``level`` is 0), the candidates are the reconstruction's surface voxels; with
    nothing occupied the result is empty.
    """
    variance = np.asarray(variance, dtype=float)
    occupied = np.asarray(occupied, dtype=bool)
    if variance.shape != occupied.shape:
        raise ValueError(f"variance {variance.shape} and occupancy {occupied.shape} grids differ in shape")
    if not occupied.any():
        return np.zeros((0, 3), dtype=int), 0.0
    vmax = float(variance[occupied].max())
    if vmax <= 0.0 or (level is not None and level <= 0.0):
        return np.argwhere(surface_voxels(occupied)), vmax
    threshold = vmax if level is None else min(float(level), vmax)
    mask = occupied & (variance >= threshold * (1.0 - rtol))
    return np.argwhere(mask), vmax


def evidence_distance(occupied: np.ndarray, frame, bounds: float, points_m: np.ndarray,
                      table_z_m: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """How far the reconstruction's surface lies from what was observed (beyond the paper).

    occupied : (R, R, R) bool, the reconstruction's occupancy (normalised frame); frame : ``centre_m``,
    ``scale``; bounds : grid half-side (normalised); points_m : (n, 3) metres, the observed cloud
    (camera points and touch discs); table_z_m : None, or the height of the table top (metres) the
    object stands on, which counts as observed too: a voxel's distance is at most its height above it.
    Returns ``(distance (R, R, R) float64, surface (R, R, R) bool)``: for each surface voxel
    (:func:`surface_voxels`) the distance in metres from its centre to the nearest observed point,
    0 elsewhere. On the default test runs this distance ranks the surface by the reconstruction's
    error far better than the shape samples' variance (docs/episodes.md).
    """
    occupied = np.asarray(occupied, dtype=bool)
    surface = surface_voxels(occupied)
    distance = np.zeros(occupied.shape, dtype=np.float64)
    points_m = np.asarray(points_m, dtype=float).reshape(-1, 3)
    idx = np.argwhere(surface)
    if len(idx) and len(points_m):
        centres_m = to_metres(voxel_centres(idx, occupied.shape[0], bounds), frame)
        d, _ = cKDTree(points_m).query(centres_m, k=1)
        if table_z_m is not None:
            d = np.minimum(d, np.maximum(centres_m[:, 2] - float(table_z_m), 0.0))
        distance[tuple(idx.T)] = d
    return distance, surface


def mean_shift(points: np.ndarray, bandwidth: float, max_iter: int = 300) -> tuple[np.ndarray, np.ndarray]:
    """Flat-kernel MeanShift with bin seeding (the algorithm of scikit-learn's ``MeanShift(bandwidth,
    bin_seeding=True, cluster_all=True)``, vectorised over the seeds with a KD-tree).

    points : (n, 3) float; bandwidth : kernel radius, same units.
    Seeds are the occupied cells of a grid of side ``bandwidth``; every seed moves to the mean of
    the points within ``bandwidth`` until it moves less than ``1e-3 * bandwidth``; modes are kept
    by decreasing support, dropping any within ``bandwidth`` of a kept one; each point joins its
    nearest mode. Returns ``labels (n,) int`` and ``modes (m, 3)``.
    """
    X = np.asarray(points, dtype=float).reshape(-1, 3)
    tree = cKDTree(X)
    seeds = np.unique(np.round(X / bandwidth), axis=0) * bandwidth
    means = seeds.copy()
    support = np.zeros(len(seeds), dtype=int)
    active = np.ones(len(seeds), dtype=bool)
    stop = 1e-3 * bandwidth
    for _ in range(max_iter):
        idx = np.flatnonzero(active)
        if len(idx) == 0:
            break
        neigh = tree.query_ball_point(means[idx], r=bandwidth)
        for j, nb in zip(idx, neigh):
            if not nb:  # no point within reach: the seed is dropped (as scikit-learn does)
                active[j] = False
                support[j] = 0
                continue
            new = X[nb].mean(axis=0)
            support[j] = len(nb)
            if np.linalg.norm(new - means[j]) <= stop:
                active[j] = False
            means[j] = new
    keep = support > 0
    means, support = means[keep], support[keep]
    order = np.lexsort((means[:, 2], means[:, 1], means[:, 0], support))[::-1]  # most support first
    means = means[order]
    unique = np.ones(len(means), dtype=bool)
    mtree = cKDTree(means)
    for i in range(len(means)):
        if unique[i]:
            near = mtree.query_ball_point(means[i], r=bandwidth)
            unique[near] = False
            unique[i] = True
    modes = means[unique]
    _, labels = cKDTree(modes).query(X, k=1)
    return np.asarray(labels, dtype=int), modes


def cluster_voxels(indices: np.ndarray, bandwidth_voxels: float = 2.0) -> np.ndarray:
    """MeanShift cluster labels (n,) int of voxel indices (n, 3), bandwidth in voxels
    (:func:`mean_shift`); fewer than two points form one cluster."""
    indices = np.asarray(indices, dtype=float).reshape(-1, 3)
    if len(indices) < 2:
        return np.zeros(len(indices), dtype=int)
    labels, _ = mean_shift(indices, float(bandwidth_voxels))
    return labels


def flatness(normals: np.ndarray) -> float:
    """Sum of pairwise angles (radians) between unit normals (m, 3); 0 for a flat patch."""
    n = np.asarray(normals, dtype=float).reshape(-1, 3)
    n = n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    cos = np.clip(n @ n.T, -1.0, 1.0)
    iu = np.triu_indices(len(n), k=1)
    return float(np.arccos(cos[iu]).sum())


@dataclass
class ClusterTouch:
    """A scored cluster of candidate voxels and the touch it suggests.

    target_m : (3,) metres, the reconstruction surface point nearest the cluster centre.
    approach : (3,) unit, minus the mean normal of the ``n_faces`` nearest mesh faces.
    centre_m : (3,) metres, mean of the cluster's voxel centres.
    size : int, voxels in the cluster.
    far_side : bool, the cluster lies beyond the reconstruction's centre as seen from the camera.
    flatness : float, radians (sum of pairwise face-normal angles).
    score : float, ``(size + far_side * far_side_bonus) / (flatness + flatness_floor)``.
    """

    target_m: np.ndarray
    approach: np.ndarray
    centre_m: np.ndarray
    size: int
    far_side: bool
    flatness: float
    score: float
    info: dict = field(default_factory=dict)


class MeshFaces:
    """Nearest-face queries on a mesh (metres): face centroids in a KD-tree, unit face normals."""

    def __init__(self, mesh_m):
        self.mesh = mesh_m
        self.centres = np.asarray(mesh_m.triangles_center, dtype=float)
        self.normals = np.asarray(mesh_m.face_normals, dtype=float)
        self.tree = cKDTree(self.centres)

    def nearest(self, point_m: np.ndarray, n: int) -> np.ndarray:
        """Indices (<= n,) of the faces whose centroids are nearest ``point_m`` (3,)."""
        n = min(int(n), len(self.centres))
        _, idx = self.tree.query(np.asarray(point_m, dtype=float).reshape(3), k=n)
        return np.atleast_1d(idx)

    def closest_point(self, points_m: np.ndarray) -> np.ndarray:
        """(n, 3) -> (n, 3) closest points on the mesh surface, metres."""
        import trimesh

        pts, _, _ = trimesh.proximity.closest_point(self.mesh, np.asarray(points_m, dtype=float).reshape(-1, 3))
        return np.asarray(pts, dtype=float)

    def approach_and_flatness(self, point_m: np.ndarray, n: int) -> tuple[np.ndarray, float]:
        """Minus the mean normal of the ``n`` faces nearest ``point_m`` (unit (3,)) and their flatness."""
        idx = self.nearest(point_m, n)
        normals = self.normals[idx]
        mean = normals.mean(axis=0)
        norm = np.linalg.norm(mean)
        if norm < 1e-9:  # opposite normals cancel (a thin sheet): use the nearest face
            mean, norm = normals[0], np.linalg.norm(normals[0])
        return -mean / norm, flatness(normals)


def rank_clusters(variance: np.ndarray, occupied: np.ndarray, frame, bounds: float, mesh_m,
                  view_direction: np.ndarray, params: dict | None = None,
                  faces: MeshFaces | None = None, level: float | None = None,
                  weights: np.ndarray | None = None) -> list[ClusterTouch]:
    """Act-VH: cluster the maximum-variance occupied voxels and score the clusters, best first.

    variance : (R, R, R) float; occupied : (R, R, R) bool (the reconstruction), normalised frame.
    frame : ``centre_m (3,)``, ``scale`` of the normalised frame; bounds : grid half-side (normalised).
    mesh_m : trimesh.Trimesh, the reconstruction in metres (world frame).
    view_direction : (3,) unit vector from the camera towards the object.
    params : overrides of :data:`DEFAULTS`.
    level : None (the maximum-variance voxels, the paper) or a lower variance level (:func:`candidate_voxels`).
    weights : None (a cluster's size is its voxel count, the paper) or (R, R, R) float: the size is the
        sum of its voxels' weights (the evidence candidates: distance to the observed cloud, in voxels).
    Returns a list of :class:`ClusterTouch` sorted by decreasing score (empty without candidates).
    """
    p = {**DEFAULTS, **(params or {})}
    resolution = variance.shape[0]
    idx, vmax = candidate_voxels(variance, occupied, p["variance_rtol"], level=level)
    if len(idx) == 0:
        return []
    labels = cluster_voxels(idx, p["bandwidth_voxels"])
    faces = faces or MeshFaces(mesh_m)
    view = np.asarray(view_direction, dtype=float)
    view = view / np.linalg.norm(view)
    object_centre_m = np.asarray(mesh_m.bounds, dtype=float).mean(axis=0)
    centres_m = to_metres(voxel_centres(idx, resolution, bounds), frame)
    clusters = []
    labs = np.unique(labels)
    w = np.ones(len(idx)) if weights is None else np.asarray(weights, dtype=float)[tuple(idx.T)]
    sizes = np.array([w[labels == lab].sum() for lab in labs])
    counts = np.array([(labels == lab).sum() for lab in labs])
    cluster_centres = np.array([centres_m[labels == lab].mean(axis=0) for lab in labs])
    targets = faces.closest_point(cluster_centres)
    for centre, size, count, target in zip(cluster_centres, sizes, counts, targets):
        approach, flat = faces.approach_and_flatness(target, p["n_faces"])
        far = bool(np.dot(centre - object_centre_m, view) > 0.0)
        size = int(size) if weights is None else float(size)
        score = (size + (p["far_side_bonus"] if far else 0.0)) / (flat + p["flatness_floor"])
        clusters.append(ClusterTouch(
            target_m=target, approach=approach, centre_m=centre, size=int(count), far_side=far,
            flatness=flat, score=float(score),
            info={"cluster_size": int(count), "far_side": far, "flatness_rad": flat,
                  "max_variance": vmax, "n_candidates": int(len(idx)),
                  "level": vmax if level is None else float(level),
                  **({} if weights is None else {"cluster_weight": size})}))
    clusters.sort(key=lambda c: -c.score)
    return clusters
