"""Noticing that a touch moved the object, and keeping the observations in one frame (robot side).

With ``sim.object.free`` a touch may push or tip the object. The robot is not told; after a touch it
looks again with the camera (``episodes.object_motion.handling`` other than ``none``) and registers its
first camera cloud to the new look (:func:`register`, point-to-point ICP from the current estimate, or with
``icp: point_to_plane`` the plane steps checked against it: :func:`register_checked`). The
object counts as moved when the registration moves the first cloud's points by more than
``threshold_mm`` on average (:func:`displacement_mm`) from where the current estimate put them.

Every observation is kept in the frame of the first look ("frame 0", where the object stood when the
camera first saw it, and where it is scored). :class:`ObjectFrame` holds the estimate ``P``, world now
from frame 0. The handling says what the robot does once it sees a move:

- ``ignore``: nothing; the estimate stays the identity, so later touches land in the cloud where the
  moved object was met (what a robot that never checks would do; the look is only recorded).
- ``stop``: the episode stops touching and keeps what it had (its status ``object_moved``).
- ``reregister``: the estimate becomes the registration; the policy keeps choosing in frame 0, its
  targets and the robot's picture are moved by ``P`` to be planned and executed (:class:`PosedPlanner`),
  and each touch's contact, approach and free path are moved back by the estimate of the pose the touch
  was made in.

A look that finds the object lost (fewer than 3 points, an ICP that matches under ``min_fitness`` of the
first cloud's points, or one whose matched pairs lie farther apart than ``max_rmse_mm``: it rolled away,
fell or turned over, so the first cloud no longer fits it) counts as moved; ``reregister`` cannot follow
it then and stops like ``stop``.

Only the camera's clouds and the robot's own estimate enter: the simulator's object pose is for scoring
(the episode records it beside the estimate).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree
from trimesh import transform_points
from trimesh.registration import procrustes

from actvh.sim.planning import RobotPicture

HANDLINGS = ("none", "ignore", "stop", "reregister")
ICP_METHODS = ("point_to_point", "point_to_plane")

#: ``episodes.object_motion`` and its schema defaults.
DEFAULTS = {"handling": "none", "threshold_mm": 2.0, "icp_max_distance_m": 0.01, "icp_iterations": 40,
            "icp": "point_to_point", "min_fitness": 0.5, "max_rmse_mm": 2.5}
#: with ``icp: point_to_plane``, the plane result is kept when its pairs lie at most this many times as far
#: apart as point-to-point's (and it matches at least as many): chosen offline on the validation runs' looks
PLANE_RMSE_FACTOR = 1.25


def check_settings(block: dict) -> dict:
    """``episodes.object_motion`` over :data:`DEFAULTS`; an unknown key or handling raises ValueError naming it."""
    block = dict(block or {})
    unknown = sorted(set(block) - set(DEFAULTS))
    if unknown:
        raise ValueError(f"episodes.object_motion: unknown setting(s) {unknown}; known: {sorted(DEFAULTS)}")
    out = {**DEFAULTS, **block}
    if out["handling"] not in HANDLINGS:
        raise ValueError(f"episodes.object_motion.handling: {out['handling']!r} is not one of {list(HANDLINGS)}")
    if out["icp"] not in ICP_METHODS:
        raise ValueError(f"episodes.object_motion.icp: {out['icp']!r} is not one of {list(ICP_METHODS)}")
    return out


@dataclass
class Registration:
    """The result of :func:`register`: ``transform`` (4, 4) maps the reference onto the observation;
    ``rmse_m`` of the matched pairs, ``fitness`` the share of reference points matched within the
    distance, ``iterations`` run."""

    transform: np.ndarray
    rmse_m: float
    fitness: float
    iterations: int


def register(reference_m: np.ndarray, observed_m: np.ndarray, init: np.ndarray | None = None, *,
             max_distance_m: float = 0.01, iterations: int = 40, tolerance_m: float = 1e-6,
             method: str = "point_to_point") -> Registration:
    """ICP of ``reference_m`` (n, 3) onto ``observed_m`` (m, 3), metres, from ``init`` (4, 4; None: the
    identity): each reference point is paired with its nearest observed point, pairs farther apart than
    ``max_distance_m`` are left out, and the rigid transform of the rest is solved, until it changes by
    less than ``tolerance_m`` or after ``iterations``. ``method``: ``"point_to_point"`` solves it in closed
    form (trimesh's Procrustes without reflection or scale); ``"point_to_plane"`` minimises the distances
    along the observed cloud's normals (:func:`cloud_normals`), linearised in the rotation, so a pair may
    slide along the surface. ``rmse_m`` is of the point-to-point distances either way."""
    if method not in ICP_METHODS:
        raise ValueError(f"register: method {method!r} is not one of {list(ICP_METHODS)}")
    ref = np.asarray(reference_m, dtype=float).reshape(-1, 3)
    obs = np.asarray(observed_m, dtype=float).reshape(-1, 3)
    if len(ref) < 3 or len(obs) < 3:
        raise ValueError(f"register: needs at least 3 points in each cloud, got {len(ref)} and {len(obs)}")
    tree = cKDTree(obs)
    normals = cloud_normals(obs, tree) if method == "point_to_plane" else None
    T = np.eye(4) if init is None else np.asarray(init, dtype=float).copy()
    rmse, fitness, it = float("nan"), 0.0, 0
    for it in range(1, int(iterations) + 1):
        moved = transform_points(ref, T)
        dist, idx = tree.query(moved)
        keep = dist <= max_distance_m
        fitness = float(keep.mean())
        if keep.sum() < (3 if normals is None else 6):
            break
        rmse = float(np.sqrt(np.mean(dist[keep] ** 2)))
        if normals is None:
            step = procrustes(moved[keep], obs[idx[keep]], reflection=False, scale=False, return_cost=False)
        else:
            step = _plane_step(moved[keep], obs[idx[keep]], normals[idx[keep]])
        T = step @ T
        if np.linalg.norm(transform_points(moved[keep], step) - moved[keep], axis=1).max() < tolerance_m:
            break
    return Registration(T, rmse, fitness, it)


def register_checked(reference_m: np.ndarray, observed_m: np.ndarray, init: np.ndarray | None, *, method: str,
                     max_distance_m: float, iterations: int) -> Registration:
    """:func:`register` by ``method``; a point-to-plane result is kept only when it matches at least as many
    points as point-to-point and its pairs lie at most :data:`PLANE_RMSE_FACTOR` times as far apart (a
    linearised plane step can run off along a symmetric or flat surface), else point-to-point's."""
    kw = {"max_distance_m": max_distance_m, "iterations": iterations}
    point = register(reference_m, observed_m, init, method="point_to_point", **kw)
    if method == "point_to_point":
        return point
    plane = register(reference_m, observed_m, init, method="point_to_plane", **kw)
    if plane.fitness >= point.fitness and plane.rmse_m <= PLANE_RMSE_FACTOR * point.rmse_m:
        return plane
    return point


def cloud_normals(points_m: np.ndarray, tree: cKDTree | None = None, k: int = 12) -> np.ndarray:
    """Unit normals (n, 3) of a cloud (n, 3): the least-variance axis of each point's ``k`` nearest
    neighbours (the sign is arbitrary; point-to-plane distances do not depend on it)."""
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    tree = cKDTree(pts) if tree is None else tree
    _, nb = tree.query(pts, k=min(k, len(pts)))
    local = pts[nb] - pts[nb].mean(axis=1, keepdims=True)
    _, vecs = np.linalg.eigh(np.einsum("nki,nkj->nij", local, local))
    return vecs[:, :, 0]


def _plane_step(src: np.ndarray, dst: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The rigid step (4, 4) that minimises sum(((R src + t - dst) . n)^2) for small rotations (Rodrigues
    of the solved rotation vector)."""
    A = np.hstack([np.cross(src, n), n])  # (m, 6): d/d(omega, t) of the signed plane distance
    b = np.einsum("ij,ij->i", dst - src, n)
    x = np.linalg.lstsq(A, b, rcond=None)[0]
    w, t = x[:3], x[3:]
    angle = float(np.linalg.norm(w))
    R = np.eye(3)
    if angle > 1e-12:
        k = w / angle
        K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        R = np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)
    step = np.eye(4)
    step[:3, :3], step[:3, 3] = R, t
    return step


def displacement_mm(T_a: np.ndarray, T_b: np.ndarray, points_m: np.ndarray) -> float:
    """Mean distance, mm, between ``points_m`` (n, 3) moved by ``T_a`` and by ``T_b``."""
    p = np.asarray(points_m, dtype=float).reshape(-1, 3)
    return float(np.linalg.norm(transform_points(p, T_a) - transform_points(p, T_b), axis=1).mean() * 1000.0)


@dataclass
class ObjectFrame:
    """The robot's estimate of where the object is: ``pose`` (4, 4), world now from frame 0 (the first
    look), with the first look's cloud it registers against and the ``episodes.object_motion`` settings."""

    reference_m: np.ndarray
    settings: dict
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    stopped: bool = False

    @property
    def checks(self) -> bool:
        """Whether the robot looks again after each touch (``handling`` other than ``none``)."""
        return self.settings["handling"] != "none"

    @property
    def moved_estimate(self) -> bool:
        """Whether the estimate is other than the identity (observations need moving)."""
        return not np.allclose(self.pose, np.eye(4))

    def look(self, observed_m: np.ndarray) -> dict:
        """After a touch: register the first cloud to the new look ``observed_m`` and apply the handling.
        Returns the record: ``look_shift_mm`` (how far the registration moves the first cloud from the
        current estimate), ``moved`` (over ``threshold_mm``), the registration's ``rmse_mm`` and
        ``fitness``, and ``action`` (what the handling did)."""
        s = self.settings
        observed = np.asarray(observed_m, dtype=float).reshape(-1, 3)
        if len(observed) < 3:
            reg, shift = Registration(self.pose.copy(), float("nan"), 0.0, 0), float("nan")
        else:
            reg = register_checked(self.reference_m, observed, self.pose, method=s["icp"],
                                   max_distance_m=float(s["icp_max_distance_m"]), iterations=int(s["icp_iterations"]))
            shift = displacement_mm(reg.transform, self.pose, self.reference_m)
        lost = bool(reg.fitness < float(s["min_fitness"]) or not reg.rmse_m * 1000.0 <= float(s["max_rmse_mm"]))
        moved = bool(lost or shift > float(s["threshold_mm"]))
        action = "none"
        if moved and s["handling"] == "reregister" and not lost:
            self.pose, action = reg.transform, "reregistered"
        elif moved and s["handling"] in ("stop", "reregister"):
            self.stopped, action = True, "stopped"
        return {"look_shift_mm": shift, "moved": moved, "lost": lost, "rmse_mm": reg.rmse_m * 1000.0,
                "fitness": reg.fitness, "icp_iterations": reg.iterations, "action": action}


class PosedPlanner:
    """The robot's planner for an object it believes moved by ``pose`` (world now from frame 0): a
    request and a picture in frame 0 are moved into the world and planned there, so the policy's
    reachability and the touch's execution use the same plan (one moved picture per frame-0 picture);
    what the touch then met is moved back (:meth:`frame0_point`, :meth:`frame0_direction`). Everything
    else is the wrapped planner's."""

    def __init__(self, planner, pose: np.ndarray):
        self._planner, self.pose = planner, np.asarray(pose, dtype=float)
        self._pictures: dict[int, tuple[RobotPicture, RobotPicture]] = {}

    def __getattr__(self, name):
        return getattr(self._planner, name)

    def world_request(self, target_m, approach) -> tuple[np.ndarray, np.ndarray]:
        t = transform_points(np.asarray(target_m, dtype=float).reshape(1, 3), self.pose)[0]
        return t, self.pose[:3, :3] @ np.asarray(approach, dtype=float)

    def frame0_point(self, point_m) -> np.ndarray:
        """A world point (3,) met under this pose, in frame 0."""
        return transform_points(np.asarray(point_m, dtype=float).reshape(1, 3), np.linalg.inv(self.pose))[0]

    def frame0_direction(self, v) -> np.ndarray:
        """A world direction (3,) under this pose, in frame 0 (R^T v)."""
        return np.asarray(v, dtype=float) @ self.pose[:3, :3]

    def world_picture(self, picture: RobotPicture | None) -> RobotPicture | None:
        if picture is None:
            return None
        hit = self._pictures.get(id(picture))
        if hit is None or hit[0] is not picture:
            occupied = None if picture.occupied_m is None else transform_points(picture.occupied_m, self.pose)
            hit = (picture, RobotPicture(transform_points(picture.points_m, self.pose), occupied, picture.voxel_m))
            self._pictures[id(picture)] = hit
        return hit[1]

    def reachable(self, target_m, approach, picture: RobotPicture | None = None) -> bool:
        t, a = self.world_request(target_m, approach)
        return self._planner.reachable(t, a, self.world_picture(picture))

    def planned(self, target_m, approach, picture: RobotPicture | None = None):
        t, a = self.world_request(target_m, approach)
        return self._planner.planned(t, a, self.world_picture(picture))
