"""The random touch policy: uniformly sampled surface voxels of the current reconstruction.

Protocol / paper: "a random policy that touched the first reachable voxel from the set of
uniformly sampled voxels on the surface of the reconstruction". The surface voxels of the
reconstruction's occupancy grid are shuffled with ``rng``; each is projected onto the
reconstruction mesh (the target) and approached along minus the mean normal of the ``n_faces``
nearest faces, like Act-VH. The first ``max_candidates`` reachable ones are returned in the
shuffled order, so the first is "the first reachable one" and the rest are fall-backs when a
touch misses. Targets lower than ``min_height_m`` above the table top are skipped. With
``exclude_free_space`` (beyond the paper; off by default) surface voxels within the finger radius of a
free path of an earlier attempt (:mod:`actvh.shape.free_space`) are left out, and so are targets that close to
one: the finger passed through there.

``random_free`` (:class:`RandomFreePolicy`) is the same policy with ``exclude_free_space`` on by default:
the random baseline that skips swept space exactly as Act-VH does in the default config, so the two
differ only in where they choose to touch. ``random`` stays the paper's.
"""

from __future__ import annotations

import numpy as np

from actvh.shape import uncertainty
from actvh.core.frame import to_metres
from actvh.policies.base import RETRY_GATHER_FACTOR, LazyCandidates, PolicyBase, PolicyState, TouchCandidate

DEFAULTS = {"n_faces": 10, "max_candidates": 10, "max_checks": 200, "min_height_m": 0.01,
            "exclude_free_space": False, "retry_distance_m": 0.0}
#: the settings of ``random_free``: the random policy's, with the free space excluded and the retries
#: spread as Act-VH's
FREE_DEFAULTS = {**DEFAULTS, "exclude_free_space": True, "retry_distance_m": 0.05}


class RandomPolicy(PolicyBase):
    """Random reachable points on the reconstruction's surface."""

    name = "random"

    defaults = DEFAULTS

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        """Up to ``max_candidates`` reachable surface points, checking at most ``max_checks`` voxels."""
        p = self.params
        self.last_info = {}
        if state.mesh_m is None or state.occupied is None or not np.any(state.occupied):
            self.last_info = {"reason": "no reconstruction surface to sample touches on"}
            return []
        surf_mask = uncertainty.surface_voxels(state.occupied)
        excluded = 0
        if p["exclude_free_space"]:
            passed = state.free_voxels(surf_mask)
            excluded = int(passed.sum())
            surf_mask = surf_mask & ~passed
        surf = np.argwhere(surf_mask)
        order = rng.permutation(len(surf))
        retry = float(p["retry_distance_m"])
        wanted = int(p["max_candidates"]) * (RETRY_GATHER_FACTOR if retry > 0 else 1)
        failed = state.failed_paths_m(p["min_height_m"]) if retry > 0 else np.zeros((0, 2, 3))
        n = {"checked": 0, "unreachable": 0, "on_path": 0, "gathered": 0}
        info: dict = {}

        def refresh() -> None:  # the counts so far, into the info the episode records
            info.update({"surface_voxels": int(len(surf)), "checked": n["checked"],
                         "skipped_unreachable": n["unreachable"],
                         **({"gathered": n["gathered"], "failed_paths": int(len(failed))} if retry > 0 else {})})
            if p["exclude_free_space"]:
                info.update(excluded_free_voxels=excluded, skipped_on_free_path=n["on_path"])

        out = LazyCandidates(self._sample(state, surf, order, n, refresh), failed, retry, int(p["max_candidates"]),
                             wanted, info=info)
        if not out:
            info["reason"] = f"none of {n['checked']} sampled surface voxels is reachable"
        refresh()
        self.last_info = info
        return out

    def _sample(self, state: PolicyState, surf: np.ndarray, order: np.ndarray, n: dict, refresh):
        """Yield the usable surface points of the voxels ``surf[order]`` (at most ``max_checks`` of them),
        counting the voxels checked and skipped and the points yielded in ``n``; ``refresh()`` after each."""
        p = self.params
        faces = uncertainty.MeshFaces(state.mesh_m)
        resolution = state.occupied.shape[0]
        for i in order[: p["max_checks"]]:
            n["checked"] += 1
            centre = to_metres(uncertainty.voxel_centres(surf[i], resolution, state.bounds), state.frame)[0]
            target = faces.closest_point(centre)[0]
            if target[2] < p["min_height_m"]:
                refresh()
                continue
            if p["exclude_free_space"] and state.on_free_path(target):
                n["on_path"] += 1
                refresh()
                continue
            approach, flat = faces.approach_and_flatness(target, p["n_faces"])
            if not state.is_reachable(target, approach):
                n["unreachable"] += 1
                refresh()
                continue
            n["gathered"] += 1
            refresh()
            yield TouchCandidate(target, approach, score=-float(n["gathered"] - 1),
                                 info={"voxel": surf[i].tolist(), "flatness_rad": flat})
        refresh()


class RandomFreePolicy(RandomPolicy):
    """Random reachable surface points off the finger's free paths (``exclude_free_space: true``)."""

    name = "random_free"

    defaults = FREE_DEFAULTS
