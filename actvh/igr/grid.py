"""The SDF on a voxel grid of the normalised frame, its mesh and its occupancy.

:func:`grid_points` are the voxel centres of ``[-bounds, bounds]^3``; :func:`sdf_grid` evaluates a
latent there (``igr.grid``: every voxel, or :func:`band_sdf_grid`'s coarse grid and band);
:func:`mesh_from_sdf` / :func:`reconstruct_mesh` give the zero level set in metres; and
:func:`occupancy_grids` the shape samples' occupancy for the uncertainty.
"""

from __future__ import annotations

import math

import numpy as np

from actvh.core.frame import NormFrame

from .network import IGRModel
from .precision import bf16_is_fast


class NoSurfaceError(RuntimeError):
    """The SDF of a latent has no zero crossing on the grid: the completion has no surface."""


def grid_points(resolution: int = 40, bounds: float = 1.2) -> np.ndarray:
    """Voxel centres (R^3, 3) float32 of the grid over [-bounds, bounds]^3, ordered so that
    ``reshape(R, R, R)`` gives index (i, j, k) along (x, y, z); centre ``-bounds + (i + 0.5) * 2 * bounds / R``."""
    h = 2.0 * bounds / resolution
    c = -bounds + (np.arange(resolution) + 0.5) * h
    gx, gy, gz = np.meshgrid(c, c, c, indexing="ij")
    return np.stack([gx, gy, gz], axis=-1).reshape(-1, 3).astype(np.float32)


#: ``igr.grid: band``'s bound on the SDF's slope (normalised units per normalised unit). An SDF has slope
#: 1 and IGR's Eikonal term holds the network near it; on the 40^3 grids of 131 training latents of the
#: default checkpoint the steepest step between neighbouring voxel centres was 1.52 (benchmarks/speed.py grid).
GRID_LIPSCHITZ = 2.0


def sdf_grid(model: IGRModel, latent: np.ndarray, resolution: int = 40, bounds: float = 1.2) -> np.ndarray:
    """SDF (R, R, R) float32 of a latent (d,) at the voxel centres of :func:`grid_points`, by ``igr.grid``
    (``model.grid``; default ``band``: :func:`band_sdf_grid`)."""
    if model.grid == "band":
        return band_sdf_grid(model, latent, resolution, bounds)
    return model.sdf(latent, grid_points(resolution, bounds)).reshape(resolution, resolution, resolution)


def _coarse_index(resolution: int) -> np.ndarray:
    """Every second voxel index along an axis, and the last one: the corners of the coarse cells."""
    idx = list(range(0, resolution, 2))
    if idx[-1] != resolution - 1:
        idx.append(resolution - 1)
    return np.asarray(idx)


def band_sdf_grid(model: IGRModel, latent: np.ndarray, resolution: int = 40, bounds: float = 1.2,
                  lipschitz: float = GRID_LIPSCHITZ, offset_norm: np.ndarray | None = None) -> np.ndarray:
    """SDF (R, R, R) float32 like :func:`sdf_grid`'s, computed where the zero level set can be.

    The SDF is evaluated at every second voxel centre along each axis (and the last): the corners of
    cells two voxels wide. A cell is active when its corners' signs differ or one lies within
    ``lipschitz * sqrt(3) * h`` of zero (h the voxel size; every point of the cell is within sqrt(3) h of
    a corner), and every voxel centre in an active cell is evaluated. Where the SDF's slope stays below
    ``lipschitz`` no inactive cell holds a zero, so the signs (the occupancy) are the dense grid's, and
    every voxel of a cell that marching cubes cuts carries its own value: the same mesh. A voxel left out
    takes the value of a corner of its cell (the voxel's sign, farther than the band from the surface). On the
    default checkpoint's training shapes about half the voxels are evaluated (docs/igr.md). Values
    come from :meth:`IGRModel.sdf_split` (the same function as :meth:`IGRModel.sdf`, last bits aside).
    ``offset_norm`` (3,): the latent's frame centre relative to the grid's (:func:`occupancy_grids`).
    """
    r = int(resolution)
    pts = grid_points(r, bounds).reshape(r, r, r, 3)
    if offset_norm is not None:
        pts = (pts - np.asarray(offset_norm, dtype=np.float64).reshape(3)).astype(np.float32)
    return _banded(lambda p: model.sdf_split(latent, p), pts, bounds, lipschitz)


def mean_sdf_grid(model: IGRModel, latents: np.ndarray, offsets_norm: np.ndarray, resolution: int = 40,
                  bounds: float = 1.2) -> tuple[np.ndarray, np.ndarray | None]:
    """(the mean SDF (R, R, R) float32 of latents (C, d), latent c evaluated at ``x - offsets_norm[c]`` (C, 3),
    the latents' own grids (C, R, R, R) or None) at the voxel centres of :func:`grid_points`.

    ``igr.grid: dense``: every latent at every voxel (:meth:`IGRModel.sdf`), and their grids. ``band``: the
    mean where its zero level set can be, as :func:`band_sdf_grid` does for one latent (a mean of functions
    of slope under ``lipschitz`` has a slope under it too: the same signs, the same values in every cut
    cell, last bits aside), no per-latent grids."""
    r = int(resolution)
    pts = grid_points(r, bounds)
    offs = np.asarray(offsets_norm, dtype=np.float64).reshape(-1, 3)
    if model.grid != "band":
        grids = np.stack([model.sdf(z, (pts - o).astype(np.float32)).reshape(r, r, r) for z, o in zip(latents, offs)])
        return grids.mean(axis=0).astype(np.float32), grids

    def mean(p: np.ndarray) -> np.ndarray:
        return np.mean([model.sdf_split(z, (p - o).astype(np.float32)) for z, o in zip(latents, offs)],
                       axis=0).astype(np.float32)

    return _banded(mean, pts.reshape(r, r, r, 3), bounds), None


def _banded(evaluate, pts: np.ndarray, bounds: float, lipschitz: float = GRID_LIPSCHITZ) -> np.ndarray:
    """:func:`band_sdf_grid`'s grid of the function ``evaluate`` ((n, 3) float32 -> (n,)) at the voxel centres
    ``pts`` (R, R, R, 3)."""
    r = pts.shape[0]
    ci = _coarse_index(r)
    if len(ci) < 3:  # too small a grid to coarsen
        return evaluate(pts.reshape(-1, 3)).reshape(r, r, r)
    n = len(ci)
    coarse = evaluate(pts[np.ix_(ci, ci, ci)].reshape(-1, 3)).reshape(n, n, n)
    corners = np.stack([coarse[a:n - 1 + a, b:n - 1 + b, c:n - 1 + c]
                        for a in (0, 1) for b in (0, 1) for c in (0, 1)])
    margin = float(lipschitz) * math.sqrt(3.0) * (2.0 * bounds / r)
    active = (np.abs(corners).min(axis=0) <= margin) | ((corners.min(axis=0) < 0) & (corners.max(axis=0) >= 0))
    i = np.arange(r)
    # the cells holding voxel index i along an axis: the one starting at or below it, and the one before
    # where i is a corner between two (indexing only: no BLAS call outside the network's threads)
    cell = np.clip(np.searchsorted(ci, i, side="right") - 1, 0, n - 2)
    other = np.where((ci[cell] == i) & (cell > 0), cell - 1, cell)
    need = np.zeros((r, r, r), dtype=bool)
    for a in (cell, other):
        for b in (cell, other):
            for c in (cell, other):
                need |= active[np.ix_(a, b, c)]
    # each voxel's own coarse sample where it is one, else its cell's first corner (its sign, when inactive)
    corner = np.where(i == ci[-1], n - 1, cell)
    vol = coarse[np.ix_(corner, corner, corner)].astype(np.float32)
    is_corner = np.zeros(r, dtype=bool)
    is_corner[ci] = True
    todo = need & ~(is_corner[:, None, None] & is_corner[None, :, None] & is_corner[None, None, :])
    if todo.any():
        vol[todo] = evaluate(pts[todo])
    return vol


def reconstruct_mesh(model: IGRModel, latent: np.ndarray, frame: NormFrame, resolution: int = 40,
                     bounds: float = 1.2):
    """Mesh (trimesh.Trimesh, metres, the cloud's frame) of a latent's zero level set.

    SDF at the voxel centres of a ``resolution^3`` grid over ``[-bounds, bounds]^3`` (normalised),
    marching cubes, the largest connected component, holes filled, outward faces, mapped to metres
    with ``frame``. Raises :class:`NoSurfaceError` when the SDF has no zero crossing on the grid.
    """
    return mesh_from_sdf(sdf_grid(model, latent, resolution, bounds), frame, bounds)


def mesh_from_sdf(vol: np.ndarray, frame: NormFrame, bounds: float = 1.2):
    """Mesh (metres) of the zero level set of an SDF grid (R, R, R) of :func:`grid_points` (see
    :func:`reconstruct_mesh`); raises :class:`NoSurfaceError` when it has no zero crossing."""
    import trimesh
    from skimage import measure

    resolution = vol.shape[0]
    if not np.isfinite(vol).all():
        raise NoSurfaceError("the SDF has NaN/inf values on the grid")
    if vol.min() >= 0 or vol.max() <= 0:
        raise NoSurfaceError(f"the SDF has no zero crossing on the {resolution}^3 grid over [-{bounds}, {bounds}]^3 "
                             f"(min {vol.min():.4f}, max {vol.max():.4f})")
    h = 2.0 * bounds / resolution
    verts, faces, _, _ = measure.marching_cubes(vol, level=0.0, spacing=(h, h, h))
    verts = verts + (-bounds + 0.5 * h)
    mesh = trimesh.Trimesh(verts, faces, process=True)
    parts = mesh.split(only_watertight=False)
    if len(parts) > 1:
        mesh = max(parts, key=lambda m: len(m.faces))
    trimesh.repair.fill_holes(mesh)
    trimesh.repair.fix_normals(mesh)
    if mesh.is_volume and mesh.volume < 0:
        mesh.invert()
    mesh.vertices = frame.to_metres(mesh.vertices)
    return mesh


def occupancy_grids(model: IGRModel, latents: np.ndarray, resolution: int = 40, bounds: float = 1.2,
                    offsets_norm: np.ndarray | None = None) -> np.ndarray:
    """Occupancy (S, R, R, R) bool of latents (S, d) in the normalised frame: SDF < 0 at the voxel
    centres of :func:`grid_points` (voxel (i, j, k) centred at ``-bounds + (i + 0.5) * 2 * bounds / R``, ...).

    offsets_norm : (S, 3) or None, the frame centre of each latent relative to the grid's frame
    (:attr:`Completion.sample_offsets_norm`): latent s is evaluated at ``centre - offsets_norm[s]``.
    With ``igr.grid: band`` on a CPU without fast bf16, each grid is :func:`band_sdf_grid`'s (the same signs);
    elsewhere :meth:`IGRModel.sign_sdf` at every voxel."""
    lat = np.asarray(latents, dtype=np.float32)
    if lat.ndim == 1:
        lat = lat[None]
    pts = grid_points(resolution, bounds)
    offs = np.zeros((len(lat), 3)) if offsets_norm is None else np.asarray(offsets_norm, dtype=float).reshape(-1, 3)
    if len(offs) != len(lat):
        raise ValueError(f"occupancy_grids: {len(offs)} offsets for {len(lat)} latents")
    if model.grid == "band" and not bf16_is_fast(str(model.device))[0]:
        return np.stack([band_sdf_grid(model, z, resolution, bounds, offset_norm=o) < 0 for z, o in zip(lat, offs)])
    return np.stack([model.sign_sdf(z, (pts - o).astype(np.float32)).reshape(resolution, resolution, resolution) < 0
                     for z, o in zip(lat, offs)])
