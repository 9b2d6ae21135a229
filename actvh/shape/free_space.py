"""Free space from the finger's path: what a touch attempt tells besides its contact.

The finger ends in a hemisphere of radius ``r`` (``sim.robot.finger_radius_m``, 6 mm) whose apex is
the tip that a touch moves along a straight line, from its start pose ``target - start_offset_m *
approach`` towards ``target + beyond_m * approach`` (:mod:`actvh.sim.touch`). Until it stopped, the
finger swept empty space: the attempt with a contact from the start pose to the perceived contact, an
attempt without contact the whole line. The paper names this as future work; the authors' follow-up
(VISHAC, IROS 2023) uses it.

A *free path* is kept as the segment swept by the centre of the tip's sphere, ``apex - r * approach``
from the start to where the apex stopped: every point of that segment lies at least ``r`` from the
object's surface (up to the contact's perception error, 1-3 mm in the simulator). Two users:

* the completion (``igr.completion.free_space``): a hinge ``mean relu(r * scale - f(x))`` on points
  sampled uniformly along the free paths, normalised units (:func:`actvh.igr.complete`);
* the policies (``episodes.<policy>.exclude_free_space``): voxels whose centre lies within ``r`` of a
  free path are not surface (:func:`voxels_near_paths`).

Units: metres in the world frame; ``segments_m`` is ``(m, 2, 3)``, start and end of each segment.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from actvh.shape import uncertainty
from actvh.core.frame import to_metres


def unit(v) -> np.ndarray:
    """``v / ||v||`` for a non-zero finite 3-vector (the simulator's normalisation of an approach)."""
    v = np.asarray(v, dtype=float).reshape(-1)
    n = np.linalg.norm(v)
    if v.shape != (3,) or not np.isfinite(n) or n < 1e-9:
        raise ValueError(f"an approach direction must be a non-zero finite 3-vector, got {v!r}")
    return v / n


def free_segment(start_m, end_m, approach, radius_m: float) -> np.ndarray:
    """The free segment (2, 3) metres of one attempt: the tip sphere's centre from the start pose to
    where the finger stopped.

    start_m : (3,) the finger tip (apex) at the start pose; end_m : (3,) the tip where it stopped
    (the perceived contact, or the end of the path without contact); approach : (3,) the direction of
    motion (normalised here); radius_m : the tip's radius.
    """
    a = unit(approach)
    pts = np.stack([np.asarray(start_m, dtype=float).reshape(3), np.asarray(end_m, dtype=float).reshape(3)])
    if not np.isfinite(pts).all():
        raise ValueError(f"a free path needs finite start and end points, got {pts.tolist()}")
    return pts - float(radius_m) * a


@dataclass
class FreePaths:
    """The free paths of an episode (or of the touches given to ``next-touch``).

    segments_m : (m, 2, 3) float, metres -- tip-sphere centre segments (:func:`free_segment`).
    radius_m : float, metres -- the finger tip's radius: points of a segment are at least this far
        from the surface.
    k : (m,) int -- the step whose proposals the attempt executed (used by steps > k).
    attempt : (m,) int -- the attempt within the step.
    contact : (m,) bool -- the attempt ended in a contact (else it swept the whole line).
    """

    radius_m: float
    segments_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    k: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    attempt: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    contact: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))

    def __post_init__(self):
        self.radius_m = float(self.radius_m)
        self.segments_m = np.asarray(self.segments_m, dtype=float).reshape(-1, 2, 3)
        m = len(self.segments_m)
        self.k = np.asarray(self.k, dtype=int).reshape(m)
        self.attempt = np.asarray(self.attempt, dtype=int).reshape(m)
        self.contact = np.asarray(self.contact, dtype=bool).reshape(m)
        if not (np.isfinite(self.radius_m) and self.radius_m >= 0):
            raise ValueError(f"FreePaths: radius_m must be a finite value >= 0, got {self.radius_m}")

    def __len__(self) -> int:
        return len(self.segments_m)

    def add(self, segment_m: np.ndarray, k: int, attempt: int, contact: bool) -> "FreePaths":
        """A new :class:`FreePaths` with one more segment (2, 3)."""
        return FreePaths(self.radius_m, np.concatenate([self.segments_m, np.reshape(segment_m, (1, 2, 3))]),
                         np.append(self.k, int(k)), np.append(self.attempt, int(attempt)),
                         np.append(self.contact, bool(contact)))

    def before(self, k: int) -> "FreePaths":
        """The paths of the attempts of steps before ``k`` (what step k knows)."""
        keep = self.k < int(k)
        return FreePaths(self.radius_m, self.segments_m[keep], self.k[keep], self.attempt[keep], self.contact[keep])

    @property
    def lengths_m(self) -> np.ndarray:
        """(m,) length of each segment, metres."""
        return np.linalg.norm(self.segments_m[:, 1] - self.segments_m[:, 0], axis=1)

    def summary(self) -> dict:
        """Counts for episode.json: paths, of which with contact, total length (metres), radius."""
        return {"paths": len(self), "with_contact": int(self.contact.sum()),
                "length_m": float(self.lengths_m.sum()), "radius_m": self.radius_m}

    def save(self, path: str | Path) -> None:
        """``free_space.npz``: ``segments_m (m, 2, 3)``, ``radius_m``, ``k``, ``attempt``, ``contact``."""
        np.savez_compressed(path, segments_m=self.segments_m, radius_m=self.radius_m, k=self.k,
                            attempt=self.attempt, contact=self.contact)

    @classmethod
    def load(cls, path: str | Path) -> "FreePaths":
        with np.load(path) as z:
            return cls(float(z["radius_m"]), z["segments_m"], z["k"], z["attempt"], z["contact"])


def segment_distances(points: np.ndarray, segments: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Distance (n,) of each point (n, 3) to the nearest segment (m, 2, 3), same units; inf without segments."""
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    seg = np.asarray(segments, dtype=float).reshape(-1, 2, 3)
    out = np.full(len(pts), np.inf)
    if len(seg) == 0 or len(pts) == 0:
        return out
    a, d = seg[:, 0], seg[:, 1] - seg[:, 0]  # (m, 3)
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-24)
    for s in range(0, len(pts), chunk):
        p = pts[s:s + chunk, None, :] - a[None]  # (c, m, 3)
        t = np.clip(np.einsum("cmj,mj->cm", p, d) / dd, 0.0, 1.0)
        diff = p - t[..., None] * d[None]
        out[s:s + chunk] = np.sqrt(np.einsum("cmj,cmj->cm", diff, diff).min(axis=1))
    return out


def voxels_near_paths(mask: np.ndarray, frame, bounds: float, paths: FreePaths | None) -> np.ndarray:
    """(R, R, R) bool: the voxels of ``mask`` whose centre lies within the finger radius of a free path.

    mask : (R, R, R) bool, the voxels to test (e.g. the reconstruction's occupied voxels); frame : the
    grid's normalised frame (``centre_m``, ``scale``); bounds : the grid's half-side, normalised.
    """
    mask = np.asarray(mask, dtype=bool)
    out = np.zeros(mask.shape, dtype=bool)
    if paths is None or len(paths) == 0 or not mask.any():
        return out
    idx = np.argwhere(mask)
    centres_m = to_metres(uncertainty.voxel_centres(idx, mask.shape[0], bounds), frame)
    near = segment_distances(centres_m, paths.segments_m) <= paths.radius_m
    out[tuple(idx[near].T)] = True
    return out


def outside_hull(segments_m: np.ndarray, points_m: np.ndarray, tol_m: float = 1e-9) -> np.ndarray:
    """The parts (m', 2, 3) metres of the segments (m, 2, 3) that lie outside the convex hull of
    ``points_m`` (n, 3) metres (a segment meets a convex hull in one interval, so each gives 0, 1 or 2
    parts; parts shorter than ``tol_m`` are dropped). Fewer than 4 points, or points without a 3-D hull
    (all on a plane): the segments unchanged.

    The completion's ``free_space_region: outside_camera_hull`` (beyond the paper; docs/episodes.md)
    keeps the free-space hinge off the region the camera's own points span: a path into an open
    cavity (a cup's inside, which the network fills) then does not push the completion to cut the object
    elsewhere.
    """
    from scipy.spatial import ConvexHull, QhullError

    seg = np.asarray(segments_m, dtype=float).reshape(-1, 2, 3)
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if len(seg) == 0 or len(pts) < 4:
        return seg
    try:
        eq = ConvexHull(pts).equations  # (f, 4): normal . x + offset <= 0 inside
    except QhullError:
        return seg
    a, b = seg[:, 0], seg[:, 1]
    d = b - a
    num = -(a @ eq[:, :3].T + eq[:, 3])  # inside where t * (d . n) <= num for every facet
    den = d @ eq[:, :3].T
    with np.errstate(divide="ignore", invalid="ignore"):
        t = num / den
    lo = np.where(den < 0, t, -np.inf).max(axis=1)
    hi = np.where(den > 0, t, np.inf).min(axis=1)
    parallel_out = ((den == 0) & (num < 0)).any(axis=1)  # parallel to a facet and outside it
    lo, hi = np.clip(lo, 0.0, 1.0), np.clip(hi, 0.0, 1.0)
    meets = (lo < hi) & ~parallel_out
    out = []
    length = np.linalg.norm(d, axis=1)
    for i in range(len(seg)):
        if not meets[i]:
            out.append(seg[i])
            continue
        for t0, t1 in ((0.0, lo[i]), (hi[i], 1.0)):
            if (t1 - t0) * length[i] > tol_m:
                out.append(np.stack([a[i] + t0 * d[i], a[i] + t1 * d[i]]))
    return np.asarray(out, dtype=float).reshape(-1, 2, 3)
