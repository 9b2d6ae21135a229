"""Reconstruction metrics of the paper: Chamfer distance (mm) and Jaccard similarity of voxelised meshes.

Chamfer distance (exactly the authors' ``distance_utils.chamfer_distance`` on
``trimesh.sample.sample_surface(mesh, 100000)``): ``n_samples`` points sampled uniformly on each
surface, ``mean_i min_j |a_i - b_j| + mean_j min_i |b_j - a_i|`` (Euclidean, not squared), in
millimetres for meshes in metres.

Jaccard similarity: both meshes are voxelised at ``resolution``^3 and compared as
``|A and B| / |A or B|``. Two grids are offered:

* ``"common"`` (default): one world-aligned cubic grid for both meshes, centred on the union of
  their bounding boxes, its side the longest side of that union. A shifted or mis-scaled
  reconstruction is penalised.
* ``"per_mesh"``: the authors' variant (``binvox -d 40`` per mesh): each mesh in its own cubic grid
  anchored at its bounding-box minimum with its own longest side, grids compared index by index.
  Insensitive to a translation or a uniform scale of the reconstruction.

Voxelisation (both grids), in the spirit of binvox's carving: the surface is sampled densely and
marked on a fine grid ``supersample`` times finer; every fine voxel that can be reached from the
grid boundary along one of the six axis directions without crossing a surface voxel is outside,
everything else (surface and enclosed) is solid. An open mesh (BPA, cropped Poisson, GPIS) thus
becomes a shell plus whatever it encloses as seen along the axes, as with binvox. With
``fill_fraction = 0`` (default, binvox's rule) a coarse voxel is occupied when any of its fine voxels
is solid, i.e. it touches the surface or lies inside; with ``fill_fraction = 0.5`` when at least half
of it is inside (less biased for closed meshes: the analytic tests use it, but thin open shells
then vanish).
"""

from __future__ import annotations

import numpy as np
import trimesh

from actvh.core.sample import sample_points

#: Defaults of config ``metrics`` (protocol.md "Metrics").
DEFAULTS = {
    "chamfer_samples": 100000,
    "jaccard_resolution": 40,
    "jaccard_grid": "common",
    "jaccard_supersample": 4,
    "jaccard_fill_fraction": 0.0,
    "seed": 0,
}


class MetricError(ValueError):
    """Raised for meshes the metrics cannot use (empty, no area, non-finite)."""


def _check_mesh(mesh: trimesh.Trimesh, what: str) -> None:
    if mesh is None or len(mesh.faces) == 0 or len(mesh.vertices) == 0:
        raise MetricError(f"{what} mesh is empty")
    if not np.isfinite(mesh.vertices).all():
        raise MetricError(f"{what} mesh has non-finite vertices")
    if not mesh.area > 0:
        raise MetricError(f"{what} mesh has zero surface area")


def nearest_distances(queries: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Distance (n,) from each query (n, 3) to its nearest point of ``points`` (m, 3), same units."""
    import open3d as o3d

    q = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(queries, dtype=float)))
    p = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=float)))
    return np.asarray(q.compute_point_cloud_distance(p))


def chamfer_points(a: np.ndarray, b: np.ndarray) -> float:
    """Sum of the two directional mean nearest-neighbour distances of point sets (n, 3), (m, 3).

    Same units as the input (not squared)."""
    # Open3D's nanoflann KD-tree: 0.3 s for 100,000 + 100,000 points on one core, against 1-2 s for
    # scikit-learn's and up to a minute for scipy's cKDTree when the queries lie far from a thin open
    # set (the unseen back of an object) or the points lie on axis-aligned planes (a box).
    return float(nearest_distances(a, b).mean() + nearest_distances(b, a).mean())


def chamfer_mm(rec: trimesh.Trimesh, gt: trimesh.Trimesh, n_samples: int = 100000, seed: int = 0,
               gt_points: np.ndarray | None = None) -> float:
    """Chamfer distance in millimetres between two meshes in metres (protocol: 100,000 samples each).

    The two meshes are sampled with seeds ``seed`` and ``seed + 1``; pass ``gt_points`` (m, 3)
    (e.g. ``actvh.core.sample.sample_points(gt, n_samples, seed + 1)``) to reuse the ground truth's samples.
    """
    _check_mesh(rec, "reconstructed")
    if gt_points is None:
        _check_mesh(gt, "ground-truth")
        gt_points = sample_points(gt, n_samples, seed + 1)
    a = sample_points(rec, n_samples, seed)
    return 1000.0 * chamfer_points(a, gt_points)


# --------------------------------------------------------------------------- voxels
#: points marked on the fine grid at a time (a few MB of temporaries, in cache)
_CHUNK_POINTS = 1 << 16


def _face_lattices(mesh: trimesh.Trimesh, spacing: float):
    """The barycentric lattices of the faces, at most ``spacing`` apart: yields ``(faces (f, 3, 3),
    u (b, 1), v (b, 1), w (b, 1))`` per group of faces with the same number of steps per edge (the
    longest edge over ``spacing``, rounded up). Faces of one step are left out: their lattice is their
    three vertices, marked with all the vertices."""
    tri = mesh.triangles  # (F, 3, 3)
    edge = np.max(np.linalg.norm(tri[:, [1, 2, 0]] - tri, axis=2), axis=1)  # (F,)
    steps = np.maximum(1, np.ceil(edge / spacing).astype(int))
    for s in np.unique(steps):
        if s == 1:
            continue
        i, j = np.meshgrid(np.arange(s + 1), np.arange(s + 1), indexing="ij")
        keep = (i + j) <= s
        u = (i[keep] / s)[:, None]
        v = (j[keep] / s)[:, None]
        yield tri[steps == s], u, v, 1.0 - u - v


def _lattice_points(faces: np.ndarray, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(f * b, 3) the lattice points of ``faces`` (f, 3, 3)."""
    return (w[None] * faces[:, None, 0] + u[None] * faces[:, None, 1] + v[None] * faces[:, None, 2]).reshape(-1, 3)


def _surface_points(mesh: trimesh.Trimesh, spacing: float) -> np.ndarray:
    """Points on every face at most ``spacing`` apart (vertices, barycentric lattice per face)."""
    return np.concatenate([mesh.vertices] + [_lattice_points(*lattice) for lattice in _face_lattices(mesh, spacing)])


def _surface_grid(mesh: trimesh.Trimesh, origin: np.ndarray, h: float, fine: int) -> np.ndarray:
    """(fine, fine, fine) bool: the fine voxels (side ``h``, from ``origin``) holding a point of
    :func:`_surface_points` at spacing ``h / 2``, marked a chunk of points at a time (the same voxels as
    marking them all at once, without the whole set's temporaries)."""
    surf = np.zeros(fine ** 3, dtype=bool)

    def mark(pts: np.ndarray) -> None:
        idx = np.floor((pts - origin) / h).astype(np.int64)
        # points on the grid's far faces (or a rounding error outside) belong to the edge voxels
        inside = np.all((idx >= -1) & (idx <= fine), axis=1)
        idx = np.clip(idx[inside], 0, fine - 1)
        surf[(idx[:, 0] * fine + idx[:, 1]) * fine + idx[:, 2]] = True

    mark(np.asarray(mesh.vertices))
    for faces, u, v, w in _face_lattices(mesh, 0.5 * h):
        per = max(1, _CHUNK_POINTS // len(u))
        for c in range(0, len(faces), per):
            mark(_lattice_points(faces[c:c + per], u, v, w))
    return surf.reshape(fine, fine, fine)


def voxelize(mesh: trimesh.Trimesh, origin: np.ndarray, side: float, resolution: int = 40,
             supersample: int = 4, fill_fraction: float = 0.0) -> np.ndarray:
    """Solid occupancy (R, R, R) bool of ``mesh`` on the cubic grid ``[origin, origin + side]^3``.

    origin : (3,) metres, the grid's minimum corner; side : metres. Voxel (i, j, k) spans
    ``origin + side / R * [i, i + 1]`` etc. See the module docstring for the carving rule.
    """
    _check_mesh(mesh, "voxelised")
    if not side > 0:
        raise MetricError(f"voxel grid side must be > 0, got {side}")
    fine = int(resolution) * int(supersample)
    surf = _surface_grid(mesh, np.asarray(origin, dtype=float), side / fine, fine)
    solid = ~_carve_outside(surf)
    r, s = int(resolution), int(supersample)
    frac = solid.reshape(r, s, r, s, r, s).mean(axis=(1, 3, 5))
    if fill_fraction <= 0:
        return frac > 0  # binvox's rule: any voxel touching the surface or inside it
    return frac >= fill_fraction


def _carve_outside(surf: np.ndarray) -> np.ndarray:
    """Voxels of the cubic bool grid ``surf`` reachable from its boundary along an axis line
    without crossing a surface voxel: those before the line's first or after its last surface voxel."""
    n = surf.shape[0]
    outside = np.zeros_like(surf)
    for axis in range(3):
        has = surf.any(axis=axis)
        first = np.where(has, np.argmax(surf, axis=axis), n)
        last = np.where(has, n - 1 - np.argmax(np.flip(surf, axis), axis=axis), -1)
        shape = [1, 1, 1]
        shape[axis] = n
        idx = np.arange(n).reshape(shape)
        outside |= (idx < np.expand_dims(first, axis)) | (idx > np.expand_dims(last, axis))
    return outside


def common_grid(a: trimesh.Trimesh, b: trimesh.Trimesh) -> tuple[np.ndarray, float]:
    """(origin (3,), side) of the cube centred on the union of both bounding boxes, side = its longest side."""
    lo = np.minimum(a.bounds[0], b.bounds[0])
    hi = np.maximum(a.bounds[1], b.bounds[1])
    side = float((hi - lo).max())
    centre = 0.5 * (lo + hi)
    return centre - 0.5 * side, side


def own_grid(mesh: trimesh.Trimesh) -> tuple[np.ndarray, float]:
    """(origin, side) of binvox's per-mesh cube: anchored at the bounding-box minimum, longest side."""
    lo, hi = mesh.bounds
    return lo.copy(), float((hi - lo).max())


def jaccard_voxels(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean arrays of the same shape (0 when both are empty)."""
    union = np.count_nonzero(a | b)
    return float(np.count_nonzero(a & b) / union) if union else 0.0


def jaccard(rec: trimesh.Trimesh, gt: trimesh.Trimesh, resolution: int = 40, grid: str = "common",
            supersample: int = 4, fill_fraction: float = 0.0, gt_voxels: dict | None = None) -> float:
    """Jaccard similarity in [0, 1] of two meshes in metres, voxelised at ``resolution``^3.

    grid : ``"common"`` (one world-aligned grid spanning both) or ``"per_mesh"`` (the authors').
    gt_voxels : optional dict kept by the caller for one ``gt``: its voxels per grid, so a grid met
        again (reconstructions inside the true mesh's box share its box as the common grid; the
        per-mesh grid is always the same) is not voxelised again. The same value either way.
    """
    _check_mesh(rec, "reconstructed")
    _check_mesh(gt, "ground-truth")
    kw = dict(resolution=resolution, supersample=supersample, fill_fraction=fill_fraction)
    if grid == "common":
        origin, side = common_grid(rec, gt)
        va = voxelize(rec, origin, side, **kw)
    elif grid == "per_mesh":
        va = voxelize(rec, *own_grid(rec), **kw)
        origin, side = own_grid(gt)
    else:
        raise MetricError(f"metrics.jaccard_grid must be 'common' or 'per_mesh', got {grid!r}")
    key = (np.asarray(origin, dtype=float).tobytes(), float(side), int(resolution), int(supersample),
           float(fill_fraction))
    vb = None if gt_voxels is None else gt_voxels.get(key)
    if vb is None:
        vb = voxelize(gt, origin, side, **kw)
        if gt_voxels is not None:
            gt_voxels[key] = vb
    return jaccard_voxels(va, vb)


def metric_params(params: dict | None = None) -> dict:
    """:data:`DEFAULTS` updated by config ``metrics``; unknown keys are a :class:`MetricError`."""
    unknown = set(params or {}) - set(DEFAULTS)
    if unknown:
        raise MetricError(f"unknown metrics setting(s) {sorted(unknown)} in config 'metrics'; "
                          f"known: {sorted(DEFAULTS)}")
    return {**DEFAULTS, **(params or {})}


def evaluate(rec: trimesh.Trimesh, gt: trimesh.Trimesh, params: dict | None = None,
             gt_points: np.ndarray | None = None, gt_voxels: dict | None = None) -> dict:
    """``{"chamfer_mm": float, "jaccard": float}`` with config ``metrics`` settings ``params``.

    gt_points : optional cached ``actvh.core.sample.sample_points(gt, chamfer_samples, seed + 1)``;
    gt_voxels : optional dict caching ``gt``'s voxels per grid (:func:`jaccard`).
    """
    p = metric_params(params)
    out = {
        "chamfer_mm": chamfer_mm(rec, gt, p["chamfer_samples"], p["seed"], gt_points),
        "jaccard": jaccard(rec, gt, p["jaccard_resolution"], p["jaccard_grid"],
                           p["jaccard_supersample"], p["jaccard_fill_fraction"], gt_voxels),
    }
    bad = {k: v for k, v in out.items() if not np.isfinite(v)}
    if bad:  # a score that is not a number is no score (the row becomes metric_failed)
        raise MetricError(f"non-finite score(s) {bad}")
    return out
