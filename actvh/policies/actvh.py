"""The Act-VH touch policy: touch where the reconstruction is farthest from what was observed (the
default, ``candidates: evidence``) or where the IGR shape samples disagree most (the paper,
``candidates: variance``).

With ``candidates: variance`` the clusters of maximum-variance voxels come scored from
:func:`actvh.shape.uncertainty.rank_clusters`; this policy drops clusters closer than ``min_touch_distance_m``
(5 cm) to an earlier touch and those without an inverse-kinematics solution (``state.is_reachable``),
and returns the rest, best first, up to ``max_candidates``. Targets lower than ``min_height_m`` above the table top
(z = 0) are dropped too: the finger would hit the table.

When every cluster of the maximum variance is dropped (near earlier touches, too low, out of
reach), the paper's rule leaves the step without a touch. With ``fallback`` (default) the policy
goes down the variance levels instead -- the occupied voxels of at least the next lower variance
are clustered and ranked the same way, then finally the reconstruction's surface voxels -- so a
step touches the most uncertain place the robot can reach; when even the surface has no usable
cluster 5 cm from earlier touches (a small object after a few touches), the spacing is halved down to
``min_touch_distance_floor_m``. ``fallback: false`` is the paper's rule.

With ``exclude_free_space`` (beyond the paper; on by default) the voxels whose centre lies within the
finger radius of a free path of an earlier attempt (:mod:`actvh.shape.free_space`) are no candidates, and a
cluster whose target lies that close to a free path is skipped: the finger passed through there, so it
is not the object.

With ``candidates: evidence`` (beyond the paper; the default; see docs/episodes.md) the candidates are not the
maximum-variance voxels but the reconstruction's surface voxels farthest from the observed cloud
(camera points and touch discs; :func:`actvh.shape.uncertainty.evidence_distance`): those at or above the
``evidence_quantiles[0]`` quantile of that distance over the surface, then (fallback) the lower quantiles
and the whole surface. With ``evidence_table`` (default) the table top (z = 0) counts as observed: the
object stands on it, so its bottom is known, and a touch there would end on the table. A cluster's size
is the sum of its voxels' distances in voxels, so the score favours large regions far from any
observation; far side, flatness and the rest are as above.

``actvh_paper`` (:class:`ActVHPaperPolicy`) is the paper's rule on today's completion, pinned: always the
maximum-variance candidates (no ``candidates`` or ``evidence_*`` settings), ``exclude_free_space`` off,
the protocol's clustering and score (the defaults above). It keeps ``fallback: true`` by default, so a
step touches when every maximum-variance cluster is unusable; ``fallback: false`` is the strict paper
rule. A policy reads the shape samples' variance when :attr:`ActVHPolicy.needs_variance` is True
(``candidates: variance``; always for ``actvh_paper``): its episode must compute the variance.
"""

from __future__ import annotations

import numpy as np

from actvh.shape import uncertainty
from actvh.policies.base import (RETRY_GATHER_FACTOR, LazyCandidates, PolicyBase, PolicyState, TouchCandidate,
                                 far_from_touches)

DEFAULTS = {**uncertainty.DEFAULTS, "min_touch_distance_m": 0.05, "max_candidates": 10, "min_height_m": 0.01,
            "fallback": True, "min_touch_distance_floor_m": 0.0125, "exclude_free_space": True,
            "candidates": "evidence", "evidence_quantiles": [0.9, 0.75, 0.5], "evidence_table": True,
            "retry_distance_m": 0.05}
CANDIDATES = ("variance", "evidence")
#: the settings of ``actvh_paper``: Act-VH's without the candidate choice (always the maximum variance)
#: and without the free-space exclusion by default (the paper's rule)
EVIDENCE_KEYS = ("candidates", "evidence_quantiles", "evidence_table")
PAPER_DEFAULTS = {**{k: v for k, v in DEFAULTS.items() if k not in EVIDENCE_KEYS}, "exclude_free_space": False,
                  "retry_distance_m": 0.0}


def _evidence_levels(distance: np.ndarray, surface: np.ndarray, quantiles, fallback: bool) -> list[float]:
    """Distance thresholds (metres) of the evidence candidates, highest first: the ``quantiles`` of the
    surface voxels' distances (only the first without ``fallback``), then 0 (the whole surface)."""
    d = distance[surface]
    if len(d) == 0:
        return [0.0]
    qs = [float(q) for q in quantiles][: None if fallback else 1]
    levels = sorted({float(np.quantile(d, q)) for q in qs}, reverse=True)
    return levels + ([0.0] if fallback and levels[-1] > 0.0 else [])


class ActVHPolicy(PolicyBase):
    """Uncertainty-driven touches (protocol "Uncertainty and the next touch")."""

    name = "actvh"

    defaults = DEFAULTS

    def __init__(self, **params):
        super().__init__(**params)
        if self.params["candidates"] not in CANDIDATES:
            raise ValueError(f"episodes.{self.name}.candidates: {self.params['candidates']!r} is not one of "
                             f"{list(CANDIDATES)}")
        qs = self.params["evidence_quantiles"]
        if not isinstance(qs, (list, tuple)) or not qs or not all(0.0 <= float(q) <= 1.0 for q in qs):
            raise ValueError(f"episodes.{self.name}.evidence_quantiles: {qs!r} must be a non-empty list of "
                             f"numbers in [0, 1]")

    @property
    def needs_variance(self) -> bool:
        """True with ``candidates: variance`` (the paper's candidates read ``state.variance``)."""
        return self.params["candidates"] == "variance"

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        """Candidates (<= max_candidates) from the ranked clusters; ``rng`` is not used (deterministic)."""
        p = self.params
        self.last_info = {}
        evidence = p["candidates"] == "evidence"
        if state.mesh_m is None or state.occupied is None or (state.variance is None and not evidence):
            self.last_info = {"reason": "no reconstruction surface to choose a touch on"}
            return []
        occupied, excluded = state.occupied, 0
        if p["exclude_free_space"]:
            passed = state.free_voxels(occupied)
            excluded = int(passed.sum())
            occupied = occupied & ~passed
        grid, occupied, weights, levels = self._scores(state, occupied, evidence)
        # the spacing from earlier touches: the protocol's 5 cm, then (fallback) halved while it stays
        # at least min_touch_distance_floor_m, so a small object does not run out of places to touch
        spacings = [float(p["min_touch_distance_m"])]
        while p["fallback"] and spacings[-1] / 2 >= float(p["min_touch_distance_floor_m"]):
            spacings.append(spacings[-1] / 2)
        retry = float(p["retry_distance_m"])
        # with retry_distance_m, more candidates than returned are gathered (the same order, then the
        # lower levels and spacings) and spread: a retry goes elsewhere than the failed attempts. They are
        # read lazily: the reachability of a candidate is checked when the episode reaches it.
        wanted = int(p["max_candidates"]) * (RETRY_GATHER_FACTOR if retry > 0 else 1)
        failed = state.failed_paths_m(p["min_height_m"]) if retry > 0 else np.zeros((0, 2, 3))
        n = {"clusters": 0, "near": 0, "unreachable": 0, "low": 0, "on_path": 0, "gathered": 0,
             "level": None, "spacing": None}
        info: dict = {}

        def refresh() -> None:  # the counts so far, into the info the episode records
            info.update({"clusters": n["clusters"], "skipped_near_touch": n["near"],
                         "skipped_unreachable": n["unreachable"], "skipped_low": n["low"],
                         "levels_tried": levels.index(n["level"]) + 1 if n["gathered"] else len(levels),
                         "fallback_level": n["level"], "touch_spacing_m": n["spacing"],
                         **({"gathered": n["gathered"], "failed_paths": int(len(failed))} if retry > 0 else {}),
                         **({"candidates": "evidence"} if evidence else {})})
            if p["exclude_free_space"]:
                info.update(excluded_free_voxels=excluded, skipped_on_free_path=n["on_path"])

        stream = self._gather(state, grid, occupied, weights, levels, spacings, n, refresh, stop_at_first=retry <= 0)
        out = LazyCandidates(stream, failed, retry, int(p["max_candidates"]), wanted, info=info)
        if not out:
            info["reason"] = (
                f"no usable cluster: {n['clusters']} clusters over {len(levels)} variance level(s) and "
                f"{len(spacings)} spacing(s) down to {spacings[-1]} m, {n['near']} too near earlier touches, "
                f"{n['low']} below {p['min_height_m']} m, {n['unreachable']} unreachable"
                + (f", {n['on_path']} on free paths" if p["exclude_free_space"] else ""))
        refresh()
        self.last_info = info
        return out

    def _scores(self, state: PolicyState, occupied: np.ndarray, evidence: bool):
        """(score grid, surface voxels it scores, per-voxel cluster weights or None, the levels to try): the
        distance to the observed cloud over the surface voxels with thresholds by quantile (``evidence``),
        or the shape samples' variance with its lower levels (``fallback``)."""
        p = self.params
        if evidence:
            grid, occupied = uncertainty.evidence_distance(occupied, state.frame, state.bounds, state.points_m,
                                                           table_z_m=0.0 if p["evidence_table"] else None)
            levels = _evidence_levels(grid, occupied, p["evidence_quantiles"], p["fallback"])
            weights = grid / (uncertainty.voxel_size(grid.shape[0], state.bounds) / float(state.frame.scale))
            return grid, occupied, weights, levels
        levels = [None]
        if p["fallback"]:
            levels += uncertainty.variance_levels(state.variance, occupied)[1:] + [0.0]
        return state.variance, occupied, None, levels

    def _gather(self, state: PolicyState, grid, occupied, weights, levels: list, spacings: list[float], n: dict,
                refresh, stop_at_first: bool):
        """Yield the usable candidates from the clusters ranked at each level, spacing by spacing (with
        ``stop_at_first``, those of the first level and spacing that give any), counting the clusters seen
        and skipped, the candidates yielded and the level and spacing of the first in ``n``; ``refresh()``
        after each count. The reachability check comes last, so it runs only for a candidate that is read."""
        p = self.params
        faces = uncertainty.MeshFaces(state.mesh_m)
        out: list[TouchCandidate] = []
        ranked = {}
        for spacing in spacings:
            for level in levels:
                if level not in ranked:
                    ranked[level] = uncertainty.rank_clusters(
                        grid, occupied, state.frame, state.bounds, state.mesh_m,
                        state.view_direction, params={k: p[k] for k in uncertainty.DEFAULTS}, faces=faces,
                        level=level, weights=weights)
                clusters = ranked[level]
                n["clusters"] += len(clusters)
                for c in clusters:
                    why = self._skip(state, c, spacing)
                    if why:
                        n[why] += 1
                        continue
                    if any(np.array_equal(c.target_m, o.target_m) for o in out):
                        continue  # the same cluster again, at a lower level
                    out.append(TouchCandidate(c.target_m, c.approach, c.score, dict(c.info)))
                    if n["level"] is None:
                        n["level"], n["spacing"] = level, spacing
                    n["gathered"] = len(out)
                    refresh()
                    yield out[-1]
                refresh()
                if out and stop_at_first:
                    return

    def _skip(self, state: PolicyState, c, spacing: float) -> str:
        """Why cluster ``c`` is no candidate ('' when it is one): below ``min_height_m``, nearer than
        ``spacing`` to an earlier touch, on a free path (``exclude_free_space``), or unreachable."""
        p = self.params
        if c.target_m[2] < p["min_height_m"]:
            return "low"
        if not far_from_touches(c.target_m, state.touches_m, spacing):
            return "near"
        if p["exclude_free_space"] and state.on_free_path(c.target_m):
            return "on_path"
        if not state.is_reachable(c.target_m, c.approach):
            return "unreachable"
        return ""


class ActVHPaperPolicy(ActVHPolicy):
    """The paper's Act-VH rule: maximum-variance clusters, no free-space exclusion, the protocol's score.

    Settings: :data:`PAPER_DEFAULTS` (config ``episodes.actvh_paper``); the candidates are always the
    maximum-variance voxels of the shape samples. ``fallback: true`` (default) goes down the variance
    levels when every top cluster is unusable; ``fallback: false`` is the strict paper rule (such a
    step makes no touch).
    """

    name = "actvh_paper"

    defaults = PAPER_DEFAULTS
    needs_variance = True

    def __init__(self, **params):
        PolicyBase.__init__(self, **params)
        self.params = {**self.params, "candidates": "variance"}  # recorded with the episode's settings
