"""Convex decomposition of an object mesh for MuJoCo collisions, cached on disk.

MuJoCo collides mesh geoms through their convex hulls, so a concave object (a mug, a drill)
needs a decomposition into convex parts to be touched where it really is. The parts are
computed once per object, in the mesh's own frame (metres), and stored under
``results/sim/<object>/`` as ``collision.npz`` (arrays ``vertices_<i>`` (n_i, 3) float64 m,
``faces_<i>`` (f_i, 3) int32) and ``collision.json`` (method, parameters, a hash of the mesh,
number of parts, seconds). A rotation of a test run is applied to the parts when the scene is
built, so every rotation of one object shares one cache.

Methods: ``coacd`` (Wei et al. 2022, collision-aware, default), ``vhacd`` (``vhacdx``), or
``hull`` (the mesh's convex hull: instant, for tests and convex objects).
"""

from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import numpy as np
import trimesh

#: Defaults of the ``sim.collision`` config block.
DEFAULT_COLLISION = {
    "method": "coacd",
    "threshold": 0.05,
    "max_hulls": 16,
    "max_hull_vertices": 64,
    "mcts_iterations": 150,
    "resolution": 2000,
    "preprocess_resolution": 50,
    "seed": 0,
}


def mesh_hash(mesh: trimesh.Trimesh) -> str:
    """Hex digest of the vertices and faces (rounded to 0.1 um), to tell a stale cache."""
    h = hashlib.sha1()
    h.update(np.round(np.asarray(mesh.vertices, dtype=float), 7).tobytes())
    h.update(np.asarray(mesh.faces, dtype=np.int64).tobytes())
    return h.hexdigest()


def convex_decomposition(mesh: trimesh.Trimesh, params: dict | None = None) -> list[trimesh.Trimesh]:
    """Split ``mesh`` (metres) into convex parts.

    Args:
        mesh: the object mesh, metres.
        params: ``sim.collision`` block (see :data:`DEFAULT_COLLISION`): ``method`` coacd|vhacd|hull,
            ``threshold`` (coacd concavity, in units of the mesh's bounding-box diagonal),
            ``max_hulls``, ``max_hull_vertices``, ``mcts_iterations``, ``resolution`` and
            ``preprocess_resolution`` (coacd's search and sampling effort), ``seed``.

    Returns:
        list of convex ``trimesh.Trimesh`` parts in the mesh's frame, metres.
    """
    p = {**DEFAULT_COLLISION, **(params or {})}
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int32)
    if len(faces) == 0:
        raise ValueError("convex_decomposition: the mesh has no faces")
    parts: list[trimesh.Trimesh] = []
    if p["method"] == "coacd":
        import coacd

        coacd.set_log_level("error")
        result = coacd.run_coacd(
            coacd.Mesh(vertices, faces), threshold=float(p["threshold"]),
            max_convex_hull=int(p["max_hulls"]), preprocess_mode="auto",
            max_ch_vertex=int(p["max_hull_vertices"]), seed=int(p["seed"]),
            mcts_iterations=int(p["mcts_iterations"]), resolution=int(p["resolution"]),
            preprocess_resolution=int(p["preprocess_resolution"]),
        )
        for v, f in result:
            parts.append(trimesh.Trimesh(np.asarray(v), np.asarray(f), process=False))
    elif p["method"] == "vhacd":
        import vhacdx

        result = vhacdx.compute_vhacd(
            vertices, faces.astype(np.uint32), maxConvexHulls=int(p["max_hulls"]),
            maxNumVerticesPerCH=int(p["max_hull_vertices"]),
        )
        for v, f in result:
            parts.append(trimesh.Trimesh(np.asarray(v), np.asarray(f), process=False))
    elif p["method"] == "hull":  # one convex hull: instant, exact only for convex objects
        parts.append(mesh.convex_hull)
    else:
        raise ValueError(f"sim.collision.method must be 'coacd', 'vhacd' or 'hull', got {p['method']!r}")
    parts = [part.convex_hull for part in parts if len(part.vertices) >= 4]
    parts = [part for part in parts if part.volume > 1e-12]
    if not parts:  # degenerate decomposition: fall back to the hull of the whole mesh
        parts = [mesh.convex_hull]
    return parts


def _fresh_info(cache_dir: str | Path | None, digest: str, params: dict) -> dict | None:
    """The ``collision.json`` content of a fresh cache in ``cache_dir``, else None."""
    if cache_dir is None:
        return None
    cache_dir = Path(cache_dir)
    npz, meta = cache_dir / "collision.npz", cache_dir / "collision.json"
    if not (npz.is_file() and meta.is_file()):
        return None
    info = json.loads(meta.read_text())
    if info.get("mesh_sha1") == digest and info.get("params") == params:
        return info
    return None


def cache_is_fresh(mesh: trimesh.Trimesh, cache_dir: str | Path | None, params: dict | None = None) -> bool:
    """Whether ``cache_dir`` holds a decomposition of ``mesh`` made with ``params``.

    Fresh means both files exist and ``collision.json`` has the mesh's :func:`mesh_hash` and the
    same method and parameters (``params`` completed with :data:`DEFAULT_COLLISION`);
    :func:`load_or_compute` reads exactly such a cache and recomputes any other. Reads nothing
    but ``collision.json``; ``cache_dir=None`` is never fresh.
    """
    p = {**DEFAULT_COLLISION, **(params or {})}
    return _fresh_info(cache_dir, mesh_hash(mesh), p) is not None


def load_or_compute(mesh: trimesh.Trimesh, cache_dir: str | Path | None,
                    params: dict | None = None) -> tuple[list[trimesh.Trimesh], dict]:
    """The convex parts of ``mesh``, from ``cache_dir`` if fresh, else computed and stored.

    The cache is fresh when its mesh hash, method and parameters match (:func:`cache_is_fresh`).
    ``cache_dir=None`` computes without caching.

    Returns:
        (parts, info): the parts (mesh frame, metres) and the ``collision.json`` content
        plus ``cached`` (bool).
    """
    p = {**DEFAULT_COLLISION, **(params or {})}
    digest = mesh_hash(mesh)
    info = _fresh_info(cache_dir, digest, p)
    if info is not None:
        with np.load(Path(cache_dir) / "collision.npz") as z:
            parts = [trimesh.Trimesh(z[f"vertices_{i}"], z[f"faces_{i}"], process=False)
                     for i in range(info["parts"])]
        return parts, {**info, "cached": True}
    t0 = time.perf_counter()
    parts = convex_decomposition(mesh, p)
    info = {"mesh_sha1": digest, "params": p, "parts": len(parts),
            "seconds": round(time.perf_counter() - t0, 3)}
    if cache_dir is not None:
        write_cache(parts, info, cache_dir)
    return parts, {**info, "cached": False}


def write_cache(parts: list[trimesh.Trimesh], info: dict, cache_dir: str | Path) -> None:
    """Write ``collision.npz`` and ``collision.json`` into ``cache_dir`` (created)."""
    cache_dir = Path(cache_dir)
    cache_dir.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for i, part in enumerate(parts):
        arrays[f"vertices_{i}"] = np.asarray(part.vertices, dtype=np.float64)
        arrays[f"faces_{i}"] = np.asarray(part.faces, dtype=np.int32)
    tmp = cache_dir / "collision.tmp.npz"
    np.savez_compressed(tmp, **arrays)
    tmp.replace(cache_dir / "collision.npz")
    (cache_dir / "collision.json").write_text(json.dumps(info, indent=2) + "\n")
