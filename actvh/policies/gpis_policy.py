"""The GPIS touch policy: touch where a Gaussian-process implicit surface is least certain.

Paper (after Yi et al. 2016): "a GPIS-driven policy, where the voxel with the largest standard
deviation was selected"; "GPIS ... does not assume a closed volume. Therefore, we needed to select
a reasonable first touch point heuristically."

Each step fits :func:`actvh.shape.gpis.fit_gpis` (exponential kernel, protocol settings) on the current
cloud, evaluates the predictive mean and std on a ``resolution``^3 grid over the GPIS's own box
(training points' bounding box grown by ``padding``), and takes the *surface* grid points -- inside
points (mean < 0) with an outside 6-neighbour, not on the grid border -- ranked by decreasing std.
A candidate's target is its grid point moved by one Newton step onto the zero level set, its
approach minus the unit gradient of the mean (finite differences). Candidates are kept at least
``spacing_m`` apart, so a missed touch is followed by a different place, must lie at least
``min_height_m`` above the table top (the GP surface often continues below the object) and must be
reachable. The mean's gradient is taken by central differences on the grid.

The heuristic first touch (used while the cloud holds no touch yet, and whenever the GP has no
surface point inside its grid or none of its candidates is reachable): with ``d`` the camera's viewing direction
projected on the table plane, ``c`` the cloud's centroid and ``u`` the horizontal axis perpendicular to ``d``, the
candidates are, in order, the far side ``c + d * max((p - c) . d)`` approached along ``-d`` (from
behind the object towards the camera), the two sides ``c +/- u * max(|(p - c) . u|)`` approached
along ``-/+u``, and the top ``(c_x, c_y, max p_z)`` approached straight down. The simulator's touch
starts 5 cm before the target and continues 10 cm beyond, which absorbs the guess's error.
"""

from __future__ import annotations

import numpy as np

from actvh.policies.base import LazyCandidates, PolicyBase, PolicyState, TouchCandidate

DEFAULTS = {
    "resolution": 40,
    "padding": 0.6,
    "max_candidates": 10,
    "spacing_m": 0.01,
    "max_checks": 200,
    "min_height_m": 0.01,
    "gpis": {},
}


def heuristic_candidates(points_m: np.ndarray, view_direction: np.ndarray) -> list[TouchCandidate]:
    """The documented first-touch heuristic (far side, two sides, top) for a cloud (n, 3) metres."""
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    d = np.asarray(view_direction, dtype=float).copy()
    d[2] = 0.0
    if np.linalg.norm(d) < 1e-6:  # camera straight above: any horizontal direction
        d = np.array([1.0, 0.0, 0.0])
    d /= np.linalg.norm(d)
    u = np.cross([0.0, 0.0, 1.0], d)
    c = pts.mean(axis=0)
    rel = pts - c
    far = c + d * max(float((rel @ d).max()), 0.0)
    side = max(float(np.abs(rel @ u).max()), 0.0)
    top = np.array([c[0], c[1], float(pts[:, 2].max())])
    return [
        TouchCandidate(far, -d, 3.0, {"heuristic": "far_side"}),
        TouchCandidate(c + u * side, -u, 2.0, {"heuristic": "side"}),
        TouchCandidate(c - u * side, u, 1.0, {"heuristic": "side"}),
        TouchCandidate(top, [0.0, 0.0, -1.0], 0.0, {"heuristic": "top"}),
    ]


def surface_grid_points(mean: np.ndarray) -> np.ndarray:
    """(R, R, R) bool: inside grid points (mean < 0) with an outside 6-neighbour, border excluded."""
    inside = mean < 0.0
    surf = np.zeros_like(inside)
    core = (slice(1, -1),) * 3
    for axis in range(3):
        for shift in (1, -1):
            surf |= inside & ~np.roll(inside, shift, axis=axis)
    out = np.zeros_like(surf)
    out[core] = surf[core]
    return out


class GPISPolicy(PolicyBase):
    """Maximum predictive std on the GPIS surface; heuristic first touch."""

    name = "gpis"

    defaults = DEFAULTS

    def _filter(self, cands, state, n: dict):
        """Yield the reachable candidates of an iterable, checking <= ``max_checks``; counts into ``n``."""
        checked = 0
        for c in cands:
            checked += 1
            n["checked"] += 1
            if not state.is_reachable(c.target_m, c.approach):
                n["unreachable"] += 1
            else:
                yield c
            if checked >= self.params["max_checks"]:
                return

    def propose(self, state: PolicyState, rng: np.random.Generator) -> list[TouchCandidate]:
        """Candidates ranked by GPIS std on its surface (heuristic ones before the first touch), checked for
        reachability as they are read (:class:`actvh.policies.base.LazyCandidates`)."""
        p = self.params
        info = {"mode": "heuristic", "checked": 0, "skipped_unreachable": 0}
        n = {"checked": 0, "unreachable": 0}

        def stream():
            from actvh.shape.gpis import fit_gpis  # scipy's GP parts only when GPIS runs

            read = 0
            if np.any(state.touch_mask):
                gp = fit_gpis(state.points_m, state.normals_m, seed=int(rng.integers(2**31)), **p["gpis"])
                gen = self._gp_candidates(gp)
                first = next(gen, None)
                if first is not None:
                    info["mode"] = "gpis"
                    for c in self._filter(_chain(first, gen), state, n):
                        read += 1
                        info.update(checked=n["checked"], skipped_unreachable=n["unreachable"])
                        yield c
            if not read:  # no touch yet, no GP surface, or none of its points reachable
                info["mode"] = "heuristic" if info["mode"] == "heuristic" else "gpis, then heuristic"
                for c in self._filter(heuristic_candidates(state.points_m, state.view_direction), state, n):
                    info.update(checked=n["checked"], skipped_unreachable=n["unreachable"])
                    yield c
            info.update(checked=n["checked"], skipped_unreachable=n["unreachable"])

        max_n = int(p["max_candidates"])
        out = LazyCandidates(stream(), np.zeros((0, 2, 3)), 0.0, max_n, max_n, info=info)
        if not out:
            info["reason"] = f"none of {n['checked']} {info['mode']} candidates is reachable"
        self.last_info = info
        return out

    def _gp_candidates(self, gp):
        """Yield candidates on the GP surface by decreasing std, ``spacing_m`` apart."""
        p = self.params
        axes = gp.grid(p["resolution"], p["padding"])
        g = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        # the mean everywhere, the std (its costly part: a triangular solve per point) only on the
        # surface points that are ranked: 2.3x faster per step, the same values (bits, on one thread)
        mean = gp.predict_frame(g, return_std=False, exact=True)
        shape = (len(axes[0]), len(axes[1]), len(axes[2]))
        surf = surface_grid_points(mean.reshape(shape)).ravel()
        if not surf.any():
            return
        idx = np.flatnonzero(surf)
        std = np.full(len(g), np.nan)
        std[idx] = gp.predict_frame(g[idx])[1]
        idx = idx[np.argsort(-std[idx], kind="stable")]
        spacing = [float(a[1] - a[0]) for a in axes]
        grads = np.stack(np.gradient(mean.reshape(shape), *spacing), axis=-1).reshape(-1, 3)
        h = min(spacing)
        spacing_g = p["spacing_m"] * gp.scale
        kept = []
        for i in idx:
            x = g[i]
            if kept and np.linalg.norm(np.asarray(kept) - x, axis=1).min() < spacing_g:
                continue
            grad = grads[i]
            gn = float(np.linalg.norm(grad))
            if gn < 1e-9:
                continue
            target = x - mean[i] * grad / gn**2
            if np.linalg.norm(target - x) > h:  # a Newton step that runs off: keep the grid point
                target = x
            target_m = gp.to_metres(target[None])[0]
            if target_m[2] < p["min_height_m"]:
                continue
            kept.append(x)
            yield TouchCandidate(target_m, -grad / gn, float(std[i]) / gp.scale,
                                 {"std_m": float(std[i]) / gp.scale, "mean_m": float(mean[i]) / gp.scale})


def _chain(first, rest):
    yield first
    yield from rest
