"""The oracle touch policy: touch where the current reconstruction is most wrong (an analysis ceiling).

This policy READS THE TRUE MESH (``state.ground_truth_mesh_m``, which only a simulated episode sets, and
only for a policy with ``uses_ground_truth = True``). It is no robot's policy: it bounds from above what
a touch choice can gain from the same completion, so a policy's gap to it says how much is left.

Each step:

1. ``n_samples`` points are sampled uniformly (by area) on the true surface with the step's ``rng``.
2. A point's *error* is its distance (metres) to the current reconstruction ``state.mesh_m``
   (:func:`distance_to_mesh`: the exact point-to-triangle distance to the reconstruction's faces near
   it). Without a reconstruction every true point is maximally wrong (the error is
   the true mesh's bounding-box diagonal everywhere).
3. The points at or above the ``error_quantile`` quantile of the error are clustered by MeanShift
   (:func:`actvh.shape.uncertainty.mean_shift`, bandwidth ``bandwidth_m``); a cluster's score is its summed
   error (mm), so large badly reconstructed regions come first.
4. A cluster's target is its true surface point of largest error (ties: the one nearest the cluster's
   mean); the approach is minus the area-weighted mean face normal of the true surface within
   ``normal_radius_m`` of the target (the mean of the sampled points' face normals there: the samples are
   uniform by area), normalised; where those cancel (a thin sheet), minus the target's own face normal.
5. Targets lower than ``min_height_m`` above the table top, closer than ``min_touch_distance_m`` to an
   earlier touch, on a free path of an earlier attempt (``state.on_free_path``) or unreachable
   (``state.is_reachable``) are skipped. With ``fallback`` (default), when nothing is left, every true
   point is a candidate (the quantile 0), then the spacing is halved while it stays at least
   ``min_touch_distance_floor_m``, as Act-VH does.

6. Greedy: the first ``greedy_candidates`` (default 4) of them and ``greedy_random`` (default 4) true
   surface points drawn uniformly by area (with the step's ``rng``, passing the same checks as in 5 at
   the spacing used) are each tried without touching anything: the cloud plus that touch's disc is
   completed as the next step would complete it (``state.trial_touch``: its seed, steps and settings)
   and scored against the true mesh; they are ranked by that Chamfer distance, lowest first, ahead of
   the rest. The uniform draws give the greedy choice the places a random touch would have: where a
   reconstruction is most wrong is not always where a touch helps the completion most (why the
   most-wrong order alone is not the ceiling: docs/studies/2026-12-21_fair_protocol_rep0.md).

Up to ``max_candidates`` candidates come back, best first; ``info`` holds the target's error and the
cluster's summed and mean error in mm (a uniform draw: ``uniform``), and ``trial_chamfer_mm`` for those
tried.
"""

from __future__ import annotations

import numpy as np
import trimesh
from scipy.spatial import cKDTree

from actvh.shape import uncertainty
from actvh.policies.base import PolicyBase, PolicyState, TouchCandidate, far_from_touches

DEFAULTS = {"greedy_candidates": 4, "greedy_random": 4, "n_samples": 5000, "reconstruction_samples": 20000,
            "error_quantile": 0.9, "bandwidth_m": 0.01,
            "normal_radius_m": 0.01, "min_touch_distance_m": 0.05, "min_touch_distance_floor_m": 0.0125,
            "fallback": True, "max_candidates": 10, "min_height_m": 0.01}


def distance_to_mesh(points_m: np.ndarray, mesh_m: trimesh.Trimesh, rng: np.random.Generator,
                     n_samples: int = 20000, k: int = 8) -> np.ndarray:
    """(n,) distance (metres) of points (n, 3) to the surface of ``mesh_m`` (metres).

    Each point's distance is the exact point-to-triangle distance to a few candidate faces: those of
    its ``k`` nearest dense samples of the mesh (``n_samples`` points drawn with ``rng``; they find large
    faces) and the ``k`` faces with the nearest centroids (they find small faces no sample fell on). It
    equals the true distance unless the nearest face is neither (an upper bound then; rare).
    """
    points_m = np.asarray(points_m, dtype=float).reshape(-1, 3)
    n = len(points_m)
    samples, face_index = trimesh.sample.sample_surface(mesh_m, int(n_samples), seed=rng)
    ks, kc = min(int(k), len(samples)), min(int(k), len(mesh_m.faces))
    _, by_sample = cKDTree(samples).query(points_m, k=ks)
    _, by_centroid = cKDTree(mesh_m.triangles_center).query(points_m, k=kc)
    faces = np.hstack([np.asarray(face_index)[np.reshape(by_sample, (n, ks))], np.reshape(by_centroid, (n, kc))])
    m = faces.shape[1]
    triangles = np.asarray(mesh_m.triangles, dtype=float)[faces.reshape(-1)]
    repeated = np.repeat(points_m, m, axis=0)
    closest = trimesh.triangles.closest_point(triangles, repeated)
    return np.linalg.norm(closest - repeated, axis=1).reshape(n, m).min(axis=1)


class OraclePolicy(PolicyBase):
    """Touches where the reconstruction is farthest from the true surface (reads the true mesh)."""

    name = "oracle"

    defaults = DEFAULTS
    uses_ground_truth = True

    def __init__(self, **params):
        super().__init__(**params)
        q = self.params["error_quantile"]
        if not 0.0 <= float(q) <= 1.0:
            raise ValueError(f"episodes.{self.name}.error_quantile: {q!r} must lie in [0, 1]")
        for key in ("n_samples", "reconstruction_samples", "max_candidates"):
            if int(self.params[key]) < 1:
                raise ValueError(f"episodes.{self.name}.{key}: {self.params[key]!r} must be at least 1")
        for key in ("bandwidth_m", "normal_radius_m", "min_touch_distance_floor_m"):
            if not float(self.params[key]) > 0.0:
                raise ValueError(f"episodes.{self.name}.{key}: {self.params[key]!r} must be positive")

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        """Candidates (<= max_candidates) at the most wrong places of the reconstruction, best first."""
        p = self.params
        self.last_info = {}
        truth = state.ground_truth_mesh_m
        if truth is None:
            raise ValueError(f"policy {self.name} reads the true mesh; only a simulated episode gives it "
                             f"(PolicyState.ground_truth_mesh_m is None)")
        points, face_index = trimesh.sample.sample_surface(truth, int(p["n_samples"]), seed=rng)
        points = np.asarray(points, dtype=float)
        normals = np.asarray(truth.face_normals, dtype=float)[np.asarray(face_index)]
        if state.mesh_m is None or len(state.mesh_m.faces) == 0:
            error = np.full(len(points), float(np.linalg.norm(np.ptp(truth.bounds, axis=0))))
        else:
            error = distance_to_mesh(points, state.mesh_m, rng, p["reconstruction_samples"])
        tree = cKDTree(points)
        levels = [float(p["error_quantile"])] + ([0.0] if p["fallback"] and p["error_quantile"] > 0 else [])
        spacings = [float(p["min_touch_distance_m"])]
        while p["fallback"] and spacings[-1] / 2 >= float(p["min_touch_distance_floor_m"]):
            spacings.append(spacings[-1] / 2)
        ranked: dict[float, list] = {}
        out: list[TouchCandidate] = []
        near = unreachable = low = on_path = n_clusters = 0
        used_level = used_spacing = None
        for spacing in spacings:
            for level in levels:
                if level not in ranked:
                    ranked[level] = self._clusters(points, normals, error, tree, level)
                n_clusters += len(ranked[level])
                for target, approach, score, info in ranked[level]:
                    if target[2] < p["min_height_m"]:
                        low += 1
                        continue
                    if not far_from_touches(target, state.touches_m, spacing):
                        near += 1
                        continue
                    if state.on_free_path(target):
                        on_path += 1
                        continue
                    if not state.is_reachable(target, approach):
                        unreachable += 1
                        continue
                    out.append(TouchCandidate(target, approach, score, dict(info)))
                    if len(out) >= p["max_candidates"]:
                        break
                if out:
                    used_level, used_spacing = level, spacing
                    break
            if out:
                break
        extra = (self._uniform(state, points, normals, tree, used_spacing, rng)
                 if out and state.trial_touch is not None else [])
        tried = self._greedy(state, out, extra)
        del out[int(p["max_candidates"]):]
        self.last_info = {"greedy_tried": tried,
                          "clusters": n_clusters, "skipped_near_touch": near, "skipped_unreachable": unreachable,
                          "skipped_low": low, "skipped_on_free_path": on_path,
                          "error_mean_mm": float(error.mean() * 1e3), "error_max_mm": float(error.max() * 1e3),
                          "error_quantile_used": used_level, "touch_spacing_m": used_spacing}
        if not out:
            self.last_info["reason"] = (
                f"no usable cluster: {n_clusters} clusters over {len(levels)} error level(s) and "
                f"{len(spacings)} spacing(s) down to {spacings[-1]} m, {near} too near earlier touches, "
                f"{low} below {p['min_height_m']} m, {on_path} on free paths, {unreachable} unreachable")
        return out

    def _uniform(self, state: PolicyState, points: np.ndarray, normals: np.ndarray, tree: cKDTree,
                 spacing: float, rng: np.random.Generator) -> list[TouchCandidate]:
        """Up to ``greedy_random`` candidates at true surface points (n, 3) drawn uniformly (the samples
        are uniform by area; the order is ``rng``'s), each passing the checks of the most-wrong ones at
        touch spacing ``spacing`` (metres); approach as theirs. Their ``info["uniform"]`` is True."""
        p = self.params
        want = int(p["greedy_random"])
        out: list[TouchCandidate] = []
        for i in rng.permutation(len(points)):
            if len(out) >= want:
                break
            target = points[i]
            if (target[2] < p["min_height_m"] or not far_from_touches(target, state.touches_m, spacing)
                    or state.on_free_path(target)):
                continue
            approach = self._approach(points, normals, tree, i)
            if not state.is_reachable(target, approach):
                continue
            out.append(TouchCandidate(np.array(target), approach, 0.0, {"uniform": True}))
        return out

    def _greedy(self, state: PolicyState, out: list[TouchCandidate], extra: list[TouchCandidate]) -> int:
        """Try the first ``greedy_candidates`` of ``out`` and the ``extra`` (uniform) ones by the Chamfer
        distance of the completion each would give (``state.trial_touch``) and put them, lowest first,
        ahead of the rest of ``out`` (in place); their ``info["trial_chamfer_mm"]`` holds it and the score
        becomes its negative. Returns how many were tried (0 without ``trial_touch``, or with nothing to
        try: the most-wrong order stays)."""
        n = min(int(self.params["greedy_candidates"]), len(out))
        if n + len(extra) == 0 or state.trial_touch is None:
            return 0
        head = out[:n] + list(extra)
        for c in head:
            c.info["trial_chamfer_mm"] = float(state.trial_touch(c.target_m, c.approach))
            c.score = -c.info["trial_chamfer_mm"] if np.isfinite(c.info["trial_chamfer_mm"]) else -1e9
        head.sort(key=lambda c: c.info["trial_chamfer_mm"])
        out[:n] = head
        return len(head)

    def _approach(self, points: np.ndarray, normals: np.ndarray, tree: cKDTree, i: int) -> np.ndarray:
        """The unit approach (3,) into true surface point ``points[i]``: minus the mean of the sampled
        points' face normals within ``normal_radius_m`` of it (the samples are uniform by area); where
        those cancel (a thin sheet), minus its own face normal ``normals[i]``."""
        around = tree.query_ball_point(points[i], r=float(self.params["normal_radius_m"]))
        mean = normals[around].mean(axis=0) if around else normals[i]
        if np.linalg.norm(mean) < 1e-9:
            mean = normals[i]
        return -mean / np.linalg.norm(mean)

    def _clusters(self, points: np.ndarray, normals: np.ndarray, error: np.ndarray, tree: cKDTree,
                  quantile: float) -> list[tuple[np.ndarray, np.ndarray, float, dict]]:
        """(target (3,), approach (3,), score, info) of the clusters of the points (n, 3) at or above
        the ``quantile`` of ``error`` (n,) metres, by decreasing summed error."""
        p = self.params
        threshold = float(np.quantile(error, quantile))
        idx = np.flatnonzero(error >= threshold)
        if len(idx) == 0:
            return []
        labels = (uncertainty.mean_shift(points[idx], float(p["bandwidth_m"]))[0] if len(idx) > 1
                  else np.zeros(1, dtype=int))
        out = []
        for lab in np.unique(labels):
            members = idx[labels == lab]
            e = error[members]
            top = members[e >= e.max() - 1e-12]  # the largest error; ties: nearest the cluster's mean
            centre = points[members].mean(axis=0)
            best = top[np.argmin(np.linalg.norm(points[top] - centre, axis=1))]
            target = points[best]
            summed_mm = float(e.sum() * 1e3)
            out.append((target, self._approach(points, normals, tree, best), summed_mm,
                        {"error_mm": float(error[best] * 1e3), "cluster_error_mm": summed_mm,
                         "cluster_mean_error_mm": float(e.mean() * 1e3), "cluster_size": int(len(members)),
                         "error_threshold_mm": threshold * 1e3}))
        out.sort(key=lambda c: -c[2])
        return out
